tonus_library(NAME tonus_damping
  SOURCES table.cpp builder.cpp
  DEPS tonus_identification tonus_core Eigen3::Eigen yaml-cpp)
tonus_test(NAME damping_test
  SOURCES damping_test.cpp
  DEPS tonus_damping)
