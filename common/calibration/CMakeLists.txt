tonus_library(NAME tonus_calibration SOURCES calibration_file.cpp
  DEPS tonus_stiffness tonus_core yaml-cpp)
tonus_test(NAME calibration_test SOURCES calibration_file_test.cpp DEPS tonus_calibration)
