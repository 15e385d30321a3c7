# Shared build helpers. Every target gets the same warnings; tests are GoogleTest executables
# registered with ctest through gtest_discover_tests.
include(GoogleTest)

set(TONUS_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wconversion
    -Wno-sign-conversion)

# tonus_library(NAME <name> SOURCES ... [DEPS ...])
# A static library under common/<dir>; its headers are included as "<dir>/x.hpp" (include root:
# common/), so a header's path says which library it belongs to.
function(tonus_library)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;DEPS" ${ARGN})
  add_library(${ARG_NAME} STATIC ${ARG_SOURCES})
  target_include_directories(${ARG_NAME} PUBLIC ${PROJECT_SOURCE_DIR}/common)
  target_compile_options(${ARG_NAME} PRIVATE ${TONUS_WARNINGS})
  target_link_libraries(${ARG_NAME} PUBLIC ${ARG_DEPS})
  set_target_properties(${ARG_NAME} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

# tonus_test(NAME <name> SOURCES ... [DEPS ...])
function(tonus_test)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;DEPS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_compile_options(${ARG_NAME} PRIVATE ${TONUS_WARNINGS})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${ARG_NAME} PRIVATE
    TONUS_DATA_DIR="${PROJECT_SOURCE_DIR}/deploy/data"
    TONUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    TONUS_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  set_target_properties(${ARG_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(${ARG_NAME} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
endfunction()

# tonus_add_subdirectories([FIRST dir...] [EXCEPT dir...]): every subdirectory of the current one
# that has a CMakeLists.txt, sorted, the FIRST ones before the rest (they define what the others
# use). Target links between them resolve by name, so the order matters only for functions.
function(tonus_add_subdirectories)
  cmake_parse_arguments(ARG "" "" "FIRST;EXCEPT" ${ARGN})
  foreach(_dir ${ARG_FIRST})
    add_subdirectory(${_dir})
  endforeach()
  file(GLOB _cmakes RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
  list(SORT _cmakes)
  foreach(_cmake ${_cmakes})
    get_filename_component(_dir ${_cmake} DIRECTORY)
    if(NOT _dir IN_LIST ARG_FIRST AND NOT _dir IN_LIST ARG_EXCEPT)
      add_subdirectory(${_dir})
    endif()
  endforeach()
endfunction()
