# tonus-viz on a real pipeline with an independent Foxglove client (Node, vendored npm packages),
# the dashboard in headless Chromium, and a client that never reads (viz_test.cpp).
find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
tonus_integration_test(integration_viz_test viz_test.cpp)
target_include_directories(integration_viz_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/integration)
target_link_libraries(integration_viz_test PRIVATE Boost::headers nlohmann_json::nlohmann_json
  Eigen3::Eigen)
add_dependencies(integration_viz_test tonus-viz)
