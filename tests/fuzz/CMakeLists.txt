# libFuzzer targets over every reader of outside data (docs/fuzzing.md). Built with Debian's clang
# (-fsanitize=fuzzer,address,undefined) outside the main compiler, each from the library sources
# it exercises (instrumented) plus the system libraries (yaml-cpp, SQLite, fastcdr: not
# instrumented). Each runs under ctest for a few seconds from its seed corpus (corpus/<name>:
# small files cut from the bundled data); longer runs: docs/fuzzing.md.
option(TONUS_FUZZ "Build the libFuzzer targets (needs clang++) and run them briefly under ctest" ON)
find_program(TONUS_FUZZ_CLANGXX NAMES clang++-14 clang++)
if(NOT TONUS_FUZZ OR NOT TONUS_FUZZ_CLANGXX)
  message(STATUS "fuzz targets off (TONUS_FUZZ=${TONUS_FUZZ}, clang++: ${TONUS_FUZZ_CLANGXX})")
  return()
endif()
set(TONUS_FUZZ_SECONDS 8 CACHE STRING "seconds each fuzz target runs under ctest")

set(_c ${PROJECT_SOURCE_DIR}/common)
get_target_property(_eigen Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
# tonus_fuzz_target(NAME n SOURCES files... [LIBS -l... | paths] [DEPENDS targets] [MAX_LEN n])
function(tonus_fuzz_target)
  cmake_parse_arguments(ARG "" "NAME;MAX_LEN" "SOURCES;LIBS;DEPENDS;INCLUDES" ${ARGN})
  set(_bin ${CMAKE_BINARY_DIR}/tests/fuzz_${ARG_NAME})
  set(_inc -I${PROJECT_SOURCE_DIR}/common -I${CMAKE_CURRENT_SOURCE_DIR} -isystem
           ${_eigen})
  foreach(_i ${ARG_INCLUDES})
    list(APPEND _inc -isystem ${_i})
  endforeach()
  file(GLOB_RECURSE _headers ${PROJECT_SOURCE_DIR}/common/*.hpp)
  add_custom_command(
    OUTPUT ${_bin}
    COMMAND ${TONUS_FUZZ_CLANGXX} -std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined
            -fno-sanitize-recover=undefined ${_inc} fuzz_${ARG_NAME}.cpp ${ARG_SOURCES}
            ${ARG_LIBS} -o ${_bin}
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    DEPENDS fuzz_${ARG_NAME}.cpp fuzz_files.hpp ${ARG_SOURCES} ${_headers} ${ARG_DEPENDS}
    COMMENT "libFuzzer target fuzz_${ARG_NAME} (clang)"
    VERBATIM)
  add_custom_target(fuzz_${ARG_NAME} ALL DEPENDS ${_bin})
  if(NOT ARG_MAX_LEN)
    set(ARG_MAX_LEN 4096)
  endif()
  add_test(NAME fuzz_${ARG_NAME}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh ${_bin}
            ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${ARG_NAME} ${TONUS_FUZZ_SECONDS} ${ARG_MAX_LEN})
  # UBSan: every report is fatal (-fno-sanitize-recover); ASan: leaks too (libFuzzer's default).
  set_tests_properties(fuzz_${ARG_NAME} PROPERTIES LABELS unit TIMEOUT 120
    ENVIRONMENT "UBSAN_OPTIONS=print_stacktrace=1")
endfunction()

# What the listed sources call beyond themselves (kinematics for the calibration's checks, ...)
# comes from the main build's static libraries, uninstrumented: an archive member is linked only
# for a symbol the instrumented objects lack, so a listed source is never linked twice.
set(_fallback_targets tonus_stiffness tonus_arm tonus_identification tonus_core)
set(_fallback)
foreach(_t ${_fallback_targets})
  list(APPEND _fallback $<TARGET_FILE:${_t}>)
endforeach()

# Myo CSV sets, robot-state CSV, Myo readings, trial and position CSVs (tonus calibrate), PERT
# CSVs (tonus identify), plain numeric CSV.
tonus_fuzz_target(NAME csv
  SOURCES ${_c}/core/csv.cpp ${_c}/core/text_file.cpp ${_c}/recording/row_reader.cpp
          ${_c}/recording/myo_csv.cpp ${_c}/recording/robot_state_csv.cpp
          ${_c}/emg/myo_readings.cpp ${_c}/fitting/trials.cpp
          ${_c}/identification/perturbation.cpp
  LIBS ${_fallback} -lyaml-cpp
  DEPENDS ${_fallback_targets})
# Configs, calibration file, damping table, identified impedance, bag metadata.yaml, offered QoS.
tonus_fuzz_target(NAME yaml
  SOURCES ${_c}/config/yaml_config.cpp ${_c}/calibration/calibration_file.cpp
          ${_c}/damping/table.cpp ${_c}/identification/imp_yaml.cpp ${_c}/recording/bag.cpp
          ${_c}/core/csv.cpp ${_c}/core/text_file.cpp ${_c}/arm/arm_parameters.cpp
          ${_c}/stiffness/proposed_model.cpp ${_c}/identification/identify.cpp
          ${_c}/identification/frf.cpp ${_c}/identification/perturbation.cpp
  LIBS ${_fallback} -lyaml-cpp -lsqlite3
  DEPENDS ${_fallback_targets})
# CDR of every message type; rosbag2 storage rows.
tonus_fuzz_target(NAME cdr
  SOURCES ${_c}/dds/cdr.cpp ${_c}/dds/convert.cpp ${_c}/messages/messages.cpp
          ${_c}/recording/bag.cpp ${_c}/core/csv.cpp ${_c}/core/text_file.cpp
  INCLUDES ${CMAKE_BINARY_DIR}/idl/fastdds
  LIBS $<TARGET_FILE:tonus_idl_fastdds> -lfastcdr -lfastrtps -lyaml-cpp -lsqlite3
  DEPENDS tonus_idl_fastdds)
