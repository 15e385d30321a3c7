# Starting and stopping real Tonus processes (integration tests, tonus-bench pipeline).
add_library(tonus_launch STATIC process.cpp)
target_include_directories(tonus_launch PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(tonus_launch PRIVATE ${TONUS_WARNINGS})
target_compile_definitions(tonus_launch PRIVATE TONUS_LAUNCH_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
