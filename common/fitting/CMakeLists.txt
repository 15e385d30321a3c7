tonus_library(NAME tonus_fitting
  SOURCES trials.cpp fits.cpp calibrate.cpp simulate.cpp
  DEPS tonus_calibration tonus_stiffness tonus_arm tonus_core Ceres::ceres yaml-cpp)
tonus_test(NAME fitting_test SOURCES fitting_test.cpp DEPS tonus_fitting)
# End-to-end through the tonus binary (built first).
tonus_test(NAME fitting_cli_test SOURCES cli_test.cpp DEPS tonus_calibration tonus_core)
add_dependencies(fitting_cli_test tonus)
