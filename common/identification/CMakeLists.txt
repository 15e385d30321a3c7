tonus_library(NAME tonus_identification
  SOURCES perturbation.cpp frf.cpp identify.cpp synthetic.cpp imp_yaml.cpp
  DEPS tonus_core Eigen3::Eigen yaml-cpp)
tonus_test(NAME identification_test
  SOURCES identification_test.cpp
  DEPS tonus_identification)
