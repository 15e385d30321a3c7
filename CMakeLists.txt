cmake_minimum_required(VERSION 3.22)
project(tonus VERSION 0.1.0 DESCRIPTION "Online human-arm impedance estimation and admittance retuning"
        LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

# Everything the build, tests and tools read is in this tree (docs/spec.md §6).
include(tools/cmake/TonusVersion.cmake)
include(tools/cmake/TonusPrograms.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Threads REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark QUIET)
find_package(orocos_kdl QUIET)

# -DTONUS_SANITIZE=ON: the whole tree (libraries, services, tests) under AddressSanitizer +
# UndefinedBehaviorSanitizer, in its own build directory (docs/fuzzing.md). CI instead runs the
# pure libraries' tests sanitized inside the normal build (tests/sanitize).
option(TONUS_SANITIZE "Build everything with -fsanitize=address,undefined" OFF)
if(TONUS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

include(tools/cmake/TonusHelpers.cmake)
enable_testing()

add_subdirectory(common)
add_subdirectory(idl)
add_subdirectory(services)
add_subdirectory(replay)
add_subdirectory(tools)
add_subdirectory(tests)

# Installation and the Debian package (README "Install"; after every target is defined).
include(tools/cmake/TonusInstall.cmake)
