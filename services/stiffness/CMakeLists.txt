# tonus-stiffness: posture + coactivation + calibration -> arm/stiffness (spec §2.6, §2.7).
add_library(tonus_stiffness_node STATIC stiffness_node.cpp)
target_include_directories(tonus_stiffness_node PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/common)
target_compile_options(tonus_stiffness_node PRIVATE ${TONUS_WARNINGS})
target_link_libraries(tonus_stiffness_node PUBLIC tonus_dds tonus_stiffness tonus_calibration
                      tonus_calibration_message tonus_service spdlog::spdlog)
tonus_service_executable(NAME stiffness SOURCES main.cpp DEPS tonus_stiffness_node)
tonus_test(NAME stiffness_node_test SOURCES stiffness_node_test.cpp DEPS tonus_stiffness_node tonus_dds)
