tonus_library(NAME tonus_arm
  SOURCES arm_parameters.cpp kinematics.cpp gravity.cpp triangle.cpp planar_ik.cpp armband_model.cpp
  DEPS Eigen3::Eigen)
tonus_test(NAME arm_test SOURCES kinematics_test.cpp gravity_test.cpp triangle_test.cpp planar_ik_test.cpp armband_model_test.cpp
  DEPS tonus_arm)
