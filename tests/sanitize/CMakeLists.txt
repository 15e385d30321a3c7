# The pure libraries' unit tests again under AddressSanitizer + UndefinedBehaviorSanitizer, inside
# the normal build: their sources and tests compiled once more with -fsanitize=address,undefined
# into one executable, one ctest entry (`unit_sanitized`; docs/fuzzing.md). Chosen: the readers
# of outside data and the per-sample EMG/Myo code with their unit tests (core, config, recording,
# emg, myo, messages, calibration file; stiffness and arm only as the calibration's dependencies).
# emg/coactivation_test.cpp is out: it replaces the global operator new/delete (allocation
# counting), which in one executable with ASan's allocator mismatches every other test's. Next
# candidates: damping, identification, stiffness and arm tests (left out for build time
# on the shared CI machine, issue 8 session 8). The whole
# tree under the sanitizers: -DTONUS_SANITIZE=ON (top-level CMakeLists.txt), not run in CI.
include(CheckCXXSourceCompiles)
set(CMAKE_REQUIRED_FLAGS "-fsanitize=address,undefined")
set(CMAKE_REQUIRED_LINK_OPTIONS "-fsanitize=address,undefined")
check_cxx_source_compiles("int main() { return 0; }" TONUS_HAS_ASAN_UBSAN)
unset(CMAKE_REQUIRED_FLAGS)
unset(CMAKE_REQUIRED_LINK_OPTIONS)
if(NOT TONUS_HAS_ASAN_UBSAN OR TONUS_SANITIZE)
  return()  # no sanitizer runtime, or everything is sanitized already
endif()

set(_c ${PROJECT_SOURCE_DIR}/common)
set(_libs
  core/csv.cpp core/text_file.cpp core/layout.cpp core/version.cpp config/yaml_config.cpp
  recording/row_reader.cpp recording/myo_csv.cpp recording/robot_state_csv.cpp recording/bag.cpp
  recording/synthesis.cpp
  emg/biquad.cpp emg/envelope.cpp emg/coactivation.cpp emg/calibration.cpp emg/myo_readings.cpp
  myo/gatt.cpp myo/bgapi.cpp myo/stamps.cpp messages/messages.cpp
  calibration/calibration_file.cpp
  stiffness/size_index.cpp stiffness/proposed_model.cpp stiffness/previous_method.cpp
  stiffness/estimator.cpp
  arm/arm_parameters.cpp arm/kinematics.cpp arm/gravity.cpp arm/triangle.cpp arm/planar_ik.cpp
  arm/armband_model.cpp)
set(_tests
  core/csv_test.cpp core/text_file_test.cpp core/layout_test.cpp config/yaml_config_test.cpp
  recording/myo_csv_test.cpp recording/bag_test.cpp
  emg/biquad_test.cpp emg/myo_readings_test.cpp
  myo/gatt_test.cpp myo/bgapi_test.cpp myo/stamps_test.cpp messages/messages_test.cpp
  calibration/calibration_file_test.cpp)
list(TRANSFORM _libs PREPEND ${_c}/)
list(TRANSFORM _tests PREPEND ${_c}/)
add_executable(unit_sanitized ${_libs} ${_tests})
target_include_directories(unit_sanitized PRIVATE ${_c})
target_compile_options(unit_sanitized PRIVATE ${TONUS_WARNINGS} -fsanitize=address,undefined
                       -fno-sanitize-recover=undefined -fno-omit-frame-pointer -O1 -g)
target_link_options(unit_sanitized PRIVATE -fsanitize=address,undefined)
target_link_libraries(unit_sanitized PRIVATE Eigen3::Eigen SQLite::SQLite3 yaml-cpp
                      GTest::gtest GTest::gtest_main)
target_compile_definitions(unit_sanitized PRIVATE
  TONUS_DATA_DIR="${PROJECT_SOURCE_DIR}/deploy/data" TONUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TONUS_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}" TONUS_PROJECT_VERSION="${PROJECT_VERSION}"
  TONUS_GIT_REVISION="sanitized")
set_target_properties(unit_sanitized PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
add_test(NAME unit_sanitized COMMAND unit_sanitized)
# Any report fails the run (exit 99); leaks included.
set_tests_properties(unit_sanitized PROPERTIES LABELS unit TIMEOUT 300 ENVIRONMENT
  "ASAN_OPTIONS=halt_on_error=1:exitcode=99:detect_leaks=1;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
