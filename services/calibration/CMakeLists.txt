# tonus-calibration: publishes the calibration file on `calibration` (reliable, transient-local).

# CalibrationFile <-> msg::Calibration, shared with the stiffness service (no DDS inside).
add_library(tonus_calibration_message STATIC calibration_message.cpp)
target_include_directories(tonus_calibration_message PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(tonus_calibration_message PRIVATE ${TONUS_WARNINGS})
target_link_libraries(tonus_calibration_message PUBLIC tonus_calibration tonus_messages)

add_library(tonus_calibration_node STATIC calibration_node.cpp)
target_include_directories(tonus_calibration_node PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(tonus_calibration_node PRIVATE ${TONUS_WARNINGS})
target_link_libraries(tonus_calibration_node PUBLIC tonus_calibration_message tonus_dds
  tonus_service spdlog::spdlog)

tonus_service_executable(NAME calibration SOURCES main.cpp DEPS tonus_calibration_node)

tonus_test(NAME calibration_node_test SOURCES calibration_node_test.cpp
  DEPS tonus_calibration_node tonus_dds)

# Multi-process, real DDS (a domain leased by dds_with_domain): a subscriber that joins
# after the publication still gets the calibration (transient local), and a changed file is
# re-published.
add_executable(calibration_late_joiner calibration_late_joiner.cpp)
target_compile_options(calibration_late_joiner PRIVATE ${TONUS_WARNINGS})
target_link_libraries(calibration_late_joiner PRIVATE tonus_calibration_node CLI11::CLI11)
set_target_properties(calibration_late_joiner PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
add_test(NAME calibration_late_joiner_dds
  COMMAND ${TONUS_WITH_DOMAIN} 1 ${CMAKE_CURRENT_SOURCE_DIR}/run_late_joiner.sh
    $<TARGET_FILE:tonus-calibration>
    $<TARGET_FILE:calibration_late_joiner> ${PROJECT_SOURCE_DIR}/deploy/config/calibration.yaml
    @DOMAIN@ ${PROJECT_SOURCE_DIR}/deploy/qos/tonus_profiles.xml)
set_tests_properties(calibration_late_joiner_dds PROPERTIES LABELS integration TIMEOUT 40)
