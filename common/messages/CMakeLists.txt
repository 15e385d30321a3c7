# Plain message structs of every topic; no DDS (spec §3). Used by the maths, tools and tests.
tonus_library(NAME tonus_messages SOURCES messages.cpp cell.cpp)

# Same as tonus_test() but ctest names get the prefix "messages_" (ctest -R messages_).
add_executable(messages_test messages_test.cpp cell_test.cpp)
target_compile_options(messages_test PRIVATE ${TONUS_WARNINGS})
target_link_libraries(messages_test PRIVATE tonus_messages GTest::gtest GTest::gtest_main)
set_target_properties(messages_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
gtest_discover_tests(messages_test TEST_PREFIX "messages_" DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS unit)
