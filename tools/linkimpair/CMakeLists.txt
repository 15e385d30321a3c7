# tonus-linkimpair: user-space delay and loss on a routed link (multi-host tests; not installed).
add_library(tonus_linkimpair STATIC delay_line.cpp)
target_include_directories(tonus_linkimpair PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(tonus_linkimpair PRIVATE ${TONUS_WARNINGS})
add_executable(tonus-linkimpair linkimpair_main.cpp)
target_compile_options(tonus-linkimpair PRIVATE ${TONUS_WARNINGS})
target_link_libraries(tonus-linkimpair PRIVATE tonus_linkimpair CLI11::CLI11)
tonus_test(NAME linkimpair_test SOURCES delay_line_test.cpp DEPS tonus_linkimpair)
