tonus_library(NAME tonus_robotsim SOURCES robotsim.cpp scenario.cpp
              DEPS tonus_admittance tonus_core Eigen3::Eigen)
add_executable(tonus-robotsim-demo demo_main.cpp)
target_compile_options(tonus-robotsim-demo PRIVATE ${TONUS_WARNINGS})
target_link_libraries(tonus-robotsim-demo PRIVATE tonus_robotsim CLI11::CLI11)
tonus_test(NAME robotsim_test SOURCES robotsim_test.cpp DEPS tonus_robotsim)
