# tonus-coactivation: myo/emg -> arm/coactivation over emg::CoactivationProcessor (spec §2.5).
add_library(tonus_coactivation_node STATIC coactivation_node.cpp)
target_include_directories(tonus_coactivation_node PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(tonus_coactivation_node PRIVATE ${TONUS_WARNINGS})
target_link_libraries(tonus_coactivation_node PUBLIC tonus_emg tonus_dds tonus_service
  spdlog::spdlog)

tonus_service_executable(NAME coactivation SOURCES main.cpp DEPS tonus_coactivation_node
  tonus_calibration)

tonus_test(NAME coactivation_node_test SOURCES coactivation_node_test.cpp
  DEPS tonus_coactivation_node tonus_dds)
tonus_test(NAME coactivation_session_test SOURCES session_levels_test.cpp
  DEPS tonus_coactivation_node tonus_dds tonus_recording tonus_config tonus_core)
tonus_test(NAME coactivation_synth_levels_test SOURCES synth_levels_test.cpp
  DEPS tonus_coactivation_node tonus_dds tonus_recording tonus_config tonus_core)
# Issue 14: tonus mvc's session calibration = the service's window mode; channels from the file.
tonus_test(NAME coactivation_subject_emg_test SOURCES subject_emg_test.cpp
  DEPS tonus_coactivation_node tonus_dds tonus_recording tonus_config tonus_core)
