# Multi-process integration tests: real service processes on DDS domains leased for the run
# (dds::TestDomain), files under $TMPDIR removed on success.
add_library(tonus_pipeline_fixture STATIC pipeline_fixture.cpp)
target_include_directories(tonus_pipeline_fixture PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tonus_pipeline_fixture PUBLIC tonus_launch tonus_core tonus_dds GTest::gtest)
target_compile_definitions(tonus_pipeline_fixture PUBLIC
  TONUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}" TONUS_SOURCE_DIR_BUILD_TESTS="${CMAKE_BINARY_DIR}/tests")

function(tonus_integration_test NAME)
  add_executable(${NAME} ${ARGN})
  target_compile_options(${NAME} PRIVATE ${TONUS_WARNINGS})
  target_link_libraries(${NAME} PRIVATE tonus_pipeline_fixture tonus_recording yaml-cpp
    GTest::gtest GTest::gtest_main)
  set_target_properties(${NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  # One ctest per executable: its tests share one pipeline run (SetUpTestSuite).
  add_test(NAME ${NAME} COMMAND ${NAME})
  set_tests_properties(${NAME} PROPERTIES LABELS integration TIMEOUT 300 RUN_SERIAL TRUE
    ENVIRONMENT "CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/common/dds/cyclone_localhost.xml")
  foreach(_exe tonus tonus-monitor tonus-replay tonus-calibration tonus-posture tonus-coactivation
          tonus-stiffness tonus-damping tonus-retuner tonus-robotsim)
    if(TARGET ${_exe})
      add_dependencies(${NAME} ${_exe})
    endif()
  endforeach()
endfunction()

tonus_integration_test(integration_pipeline_test pipeline_test.cpp)

if(TARGET tonus_idl_cyclone)
  add_executable(cyclone_tap cyclone_tap.c)
  target_link_libraries(cyclone_tap PRIVATE tonus_idl_cyclone)
  set_target_properties(cyclone_tap PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  tonus_integration_test(integration_cyclone_test cyclone_test.cpp)
  add_dependencies(integration_cyclone_test cyclone_tap)
endif()
tonus_integration_test(integration_failover_test failover_test.cpp)
tonus_integration_test(integration_bad_input_test bad_input_test.cpp)
tonus_integration_test(integration_stall_test stall_test.cpp)
tonus_integration_test(integration_live_burst_test live_burst_test.cpp)
target_link_libraries(integration_live_burst_test PRIVATE tonus_emg)
tonus_integration_test(integration_security_test security_test.cpp)
tonus_integration_test(integration_cells_test cells_test.cpp)
