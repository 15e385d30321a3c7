# tonus-robotsim: simulated admittance robot + simulated arm for the closed loop (spec §2.10).
add_library(tonus_robotsim_node STATIC robotsim_node.cpp)
target_include_directories(tonus_robotsim_node PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/common)
target_compile_options(tonus_robotsim_node PRIVATE ${TONUS_WARNINGS})
target_link_libraries(tonus_robotsim_node PUBLIC tonus_dds tonus_robotsim tonus_admittance
                      tonus_service spdlog::spdlog)
tonus_service_executable(NAME robotsim SOURCES main.cpp DEPS tonus_robotsim_node)
tonus_test(NAME robotsim_node_test SOURCES robotsim_node_test.cpp
           DEPS tonus_robotsim_node tonus_retuner_node tonus_dds)
target_compile_definitions(robotsim_node_test PRIVATE
  TONUS_CLOSED_LOOP_DIR="${CMAKE_BINARY_DIR}/closed_loop")

# Closed loop over real Fast DDS (3 leased domains): tonus-robotsim <-> tonus-retuner, and the
# two fixed sets; traces in the run's private TMPDIR, removed on success (run the script by hand
# with an OUT_DIR to keep them; plot: services/robotsim/plot_closed_loop.gp).
add_test(NAME robotsim_closed_loop_dds
  COMMAND ${TONUS_WITH_DOMAIN} 3 ${CMAKE_CURRENT_SOURCE_DIR}/run_closed_loop_dds.sh
          ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${PROJECT_SOURCE_DIR}/deploy/qos/tonus_profiles.xml)
set_tests_properties(robotsim_closed_loop_dds PROPERTIES TIMEOUT 40 LABELS multiprocess)
