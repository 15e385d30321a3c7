# tonus-posture: myo/imu + robot/state -> arm/posture over posture::PostureEstimator (spec §2.4).
add_library(tonus_posture_node STATIC posture_node.cpp)
target_include_directories(tonus_posture_node PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(tonus_posture_node PRIVATE ${TONUS_WARNINGS})
target_link_libraries(tonus_posture_node PUBLIC tonus_posture tonus_dds tonus_service
  spdlog::spdlog)

tonus_service_executable(NAME posture SOURCES main.cpp DEPS tonus_posture_node tonus_calibration)

tonus_test(NAME posture_node_test SOURCES posture_node_test.cpp DEPS tonus_posture_node tonus_dds)

# Measurement peer for replayed sessions (docs/services-sensing.md); not a service.
add_executable(sensing_probe sensing_probe.cpp)
target_compile_options(sensing_probe PRIVATE ${TONUS_WARNINGS})
target_link_libraries(sensing_probe PRIVATE tonus_dds CLI11::CLI11)
set_target_properties(sensing_probe PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
tonus_test(NAME posture_check_session_test SOURCES check_session_test.cpp
  DEPS tonus_posture_node tonus_dds tonus_recording tonus_config tonus_core)
# Issue 14: the posture's arm is the calibration file's.
tonus_test(NAME posture_arm_from_calibration_test SOURCES arm_from_calibration_test.cpp
  DEPS tonus_posture_node tonus_dds tonus_recording tonus_config tonus_core tonus_calibration)
