# tonus-viz (issue 10): Foxglove WebSocket bridge and dashboard page (docs/viz.md).
find_package(Boost 1.74 REQUIRED)  # Beast and Asio, header-only (libboost1.74-dev)
find_package(nlohmann_json 3 REQUIRED)

# The IDL of every topic and the page, compiled in (assets.hpp).
file(GLOB _viz_idl ${PROJECT_SOURCE_DIR}/idl/*.idl)
set(_viz_web ${CMAKE_CURRENT_SOURCE_DIR}/web/index.html ${CMAKE_CURRENT_SOURCE_DIR}/web/dashboard.js)
set(_viz_assets ${CMAKE_CURRENT_BINARY_DIR}/viz_assets.cpp)
string(REPLACE ";" "|" _viz_files "${_viz_idl};${_viz_web}")  # one argument on the command line
add_custom_command(OUTPUT ${_viz_assets}
  COMMAND ${CMAKE_COMMAND} -DOUT=${_viz_assets} "-DFILES=${_viz_files}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  DEPENDS ${_viz_idl} ${_viz_web} ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  VERBATIM
  COMMENT "tonus-viz: embedding idl/*.idl and the dashboard page")

# The protocol, the view model and the embedded files: no DDS, no sockets (unit-tested).
add_library(tonus_viz_bridge STATIC protocol.cpp schemas.cpp view_model.cpp ${_viz_assets})
target_include_directories(tonus_viz_bridge PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/common)
target_compile_options(tonus_viz_bridge PRIVATE ${TONUS_WARNINGS})
target_link_libraries(tonus_viz_bridge PUBLIC tonus_viz tonus_arm tonus_messages nlohmann_json::nlohmann_json)

add_library(tonus_viz_node STATIC server.cpp viz_node.cpp)
target_include_directories(tonus_viz_node PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/common)
target_compile_options(tonus_viz_node PRIVATE ${TONUS_WARNINGS})
target_link_libraries(tonus_viz_node PUBLIC tonus_viz_bridge tonus_service tonus_dds Boost::headers
  spdlog::spdlog Threads::Threads)
tonus_service_executable(NAME viz SOURCES main.cpp DEPS tonus_viz_node)

tonus_test(NAME viz_bridge_test SOURCES protocol_test.cpp view_model_test.cpp DEPS tonus_viz_bridge tonus_dds)
tonus_test(NAME viz_server_test SOURCES server_test.cpp DEPS tonus_viz_node)
