tonus_library(NAME tonus_config SOURCES yaml_config.cpp DEPS tonus_core yaml-cpp)
tonus_test(NAME config_test SOURCES yaml_config_test.cpp DEPS tonus_config)
