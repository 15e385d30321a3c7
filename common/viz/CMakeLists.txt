# Derived views of the estimates for tonus-viz (issue 10): arm skeleton through the forward
# kinematics, principal axes of stiffness and damping, colour scale, rates, latency percentiles.
tonus_library(NAME tonus_viz SOURCES scene.cpp stats.cpp DEPS tonus_arm Eigen3::Eigen)
tonus_test(NAME viz_test SOURCES scene_test.cpp stats_test.cpp DEPS tonus_viz)
