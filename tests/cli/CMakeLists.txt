# Tests of the `tonus` command-line contracts (spec §4.2): run the real binary.
tonus_test(NAME cli_estimate_test SOURCES estimate_cli_test.cpp DEPS tonus_arm tonus_core)
add_dependencies(cli_estimate_test tonus)
# Bad inputs refused with their bound (issue 13 §2): the tonus tool, services' flags and configs.
tonus_test(NAME cli_input_checks_test SOURCES input_checks_cli_test.cpp DEPS tonus_core)
foreach(_bin tonus tonus-posture tonus-damping tonus-replay tonus-record tonus-monitor tonus-bench
             tonus-dds-ping tonus-viz)
  if(TARGET ${_bin})
    add_dependencies(cli_input_checks_test ${_bin})
  endif()
endforeach()
# tonus-pipeline never signals a process a stale pid file names (the pid may be reused).
add_test(NAME cli_pipeline_stale_pid
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/pipeline_stale_pid_test.sh
                 ${PROJECT_SOURCE_DIR}/deploy/scripts/tonus-pipeline ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
set_tests_properties(cli_pipeline_stale_pid PROPERTIES LABELS unit TIMEOUT 30)
# Issue 14: a new subject through subject init -> mvc -> identify --trials -> calibrate --subject.
tonus_test(NAME cli_subject_chain_test SOURCES subject_chain_cli_test.cpp
  DEPS tonus_calibration tonus_fitting tonus_stiffness tonus_arm tonus_core)
add_dependencies(cli_subject_chain_test tonus)
