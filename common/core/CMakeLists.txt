tonus_library(NAME tonus_core SOURCES csv.cpp)
tonus_test(NAME core_test SOURCES csv_test.cpp DEPS tonus_core)
