# tonus-damping: stiffness + posture + coactivation -> arm/impedance (spec §2.8).
add_library(tonus_damping_node STATIC damping_node.cpp)
target_include_directories(tonus_damping_node PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/common)
target_compile_options(tonus_damping_node PRIVATE ${TONUS_WARNINGS})
target_link_libraries(tonus_damping_node PUBLIC tonus_dds tonus_damping tonus_arm tonus_service
                      spdlog::spdlog)
tonus_service_executable(NAME damping SOURCES main.cpp DEPS tonus_damping_node)
tonus_test(NAME damping_node_test SOURCES damping_node_test.cpp DEPS tonus_damping_node tonus_dds)
