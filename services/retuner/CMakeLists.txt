# tonus-retuner: arm/impedance -> controller/admittance at 1 kHz (spec §2.10).
add_library(tonus_retuner_node STATIC retuner_node.cpp)
target_include_directories(tonus_retuner_node PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/common)
target_compile_options(tonus_retuner_node PRIVATE ${TONUS_WARNINGS})
target_link_libraries(tonus_retuner_node PUBLIC tonus_dds tonus_admittance tonus_service spdlog::spdlog)
tonus_service_executable(NAME retuner SOURCES main.cpp DEPS tonus_retuner_node)
tonus_test(NAME retuner_node_test SOURCES retuner_node_test.cpp DEPS tonus_retuner_node tonus_dds)

# Multi-process test on real DDS (a leased domain): tonus-retuner + a publisher that is killed.
add_executable(retuner_test_impedance_pub test_impedance_pub.cpp)
target_compile_options(retuner_test_impedance_pub PRIVATE ${TONUS_WARNINGS})
target_link_libraries(retuner_test_impedance_pub PRIVATE tonus_service)
set_target_properties(retuner_test_impedance_pub PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
add_executable(retuner_dds_test retuner_dds_test.cpp)
target_compile_options(retuner_dds_test PRIVATE ${TONUS_WARNINGS})
target_link_libraries(retuner_dds_test PRIVATE tonus_dds GTest::gtest GTest::gtest_main)
target_compile_definitions(retuner_dds_test PRIVATE TONUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           TONUS_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
set_target_properties(retuner_dds_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
add_dependencies(retuner_dds_test tonus-retuner retuner_test_impedance_pub)
add_test(NAME retuner_dds_fallback_and_resume COMMAND retuner_dds_test)
set_tests_properties(retuner_dds_fallback_and_resume PROPERTIES TIMEOUT 30 LABELS multiprocess)

# The bundled session through the estimation chain in one process (no DDS), then the retuner:
# chatter figures (issue 12).
add_library(tonus_session_stream STATIC session_stream.cpp)
target_include_directories(tonus_session_stream PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/common)
target_compile_options(tonus_session_stream PRIVATE ${TONUS_WARNINGS})
target_link_libraries(tonus_session_stream PUBLIC tonus_posture_node tonus_coactivation_node
  tonus_stiffness_node tonus_damping_node tonus_recording tonus_config tonus_dds)
tonus_test(NAME retuner_session_test SOURCES retuner_session_test.cpp
  DEPS tonus_session_stream tonus_admittance)
