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

# What a secured pipeline puts on the wire (raw capture on lo) and what a Cyclone DDS participant
# without credentials gets from it, against the same pipeline unsecured (docs/security.md).
add_library(tonus_wire_capture STATIC loopback_capture.cpp emg_wire_pattern.cpp)
target_compile_options(tonus_wire_capture PRIVATE ${TONUS_WARNINGS})
target_include_directories(tonus_wire_capture PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tonus_wire_capture PUBLIC Threads::Threads)
tonus_test(NAME integration_emg_wire_pattern_test SOURCES emg_wire_pattern_test.cpp
  DEPS tonus_wire_capture)
if(TARGET tonus_idl_cyclone)
  add_executable(cyclone_intruder cyclone_intruder.c)
  target_link_libraries(cyclone_intruder PRIVATE tonus_idl_cyclone)
  set_target_properties(cyclone_intruder PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  tonus_integration_test(integration_security_wire_test security_wire_test.cpp)
  target_link_libraries(integration_security_wire_test PRIVATE tonus_wire_capture)
  add_dependencies(integration_security_wire_test cyclone_intruder)
  # Two whole pipeline runs over UDP (plain, then secured) on a 2-core machine.
  set_tests_properties(integration_security_wire_test PROPERTIES TIMEOUT 900)
endif()
tonus_integration_test(integration_failover_test failover_test.cpp)
tonus_integration_test(integration_bad_input_test bad_input_test.cpp)
tonus_integration_test(integration_stall_test stall_test.cpp)
tonus_integration_test(integration_replay_speed_test replay_speed_test.cpp)
tonus_integration_test(integration_live_burst_test live_burst_test.cpp)
target_link_libraries(integration_live_burst_test PRIVATE tonus_emg)
tonus_integration_test(integration_security_test security_test.cpp)
tonus_integration_test(integration_cells_test cells_test.cpp)

# The soak tool's short version (tools/soak; docs/security.md "Soak"): 2 minutes of the bundled
# recording looped in real time through the lossless pipeline; fails when a count in differs from
# the count out or a process does not exit 0. RSS growth is printed, not asserted.
add_test(NAME soak_pipeline_2min
  COMMAND $<TARGET_FILE:dds_with_domain> 1 ${PROJECT_SOURCE_DIR}/tools/soak --minutes 2
    --warmup-s 40 --sample-s 2 --bin ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(soak_pipeline_2min PROPERTIES LABELS soak TIMEOUT 420 RUN_SERIAL TRUE)
# Three hosts as network namespaces (needs root: skips otherwise), tonus-linkimpair between them.
tonus_integration_test(integration_multihost_test multihost_test.cpp)
add_dependencies(integration_multihost_test tonus-linkimpair tonus-dds-ping)
# It failed now and then (stop 9: disabled) when the wearable host's services were created while
# its link was not yet RUNNING: Fast DDS reads the interfaces once, and they announced 127.0.0.1
# to the server for good. A client of a remote server now waits for its network
# (dds.network_wait_s; AServiceStartedBeforeItsLinkIsUpJoinsOnceItIs tests exactly that).
set_tests_properties(integration_multihost_test PROPERTIES TIMEOUT 600)
# Issue 9 §2: live mode (newest-data pairing, retuner publishing on arrival) against replay mode.
tonus_integration_test(integration_live_mode_test live_mode_test.cpp)
