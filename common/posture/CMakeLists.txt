# Posture from the two armbands' IMUs and the robot's end-effector orientation (spec §2.4).
tonus_library(NAME tonus_posture
  SOURCES rotation_fit.cpp config.cpp calibration.cpp estimator.cpp
  DEPS tonus_arm Eigen3::Eigen)
tonus_test(NAME posture_test
  SOURCES rotation_fit_test.cpp calibration_test.cpp calibration_check_test.cpp estimator_test.cpp validity_test.cpp
    allocation_test.cpp
  DEPS tonus_posture tonus_messages)
