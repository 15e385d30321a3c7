tonus_library(NAME tonus_admittance SOURCES stability.cpp retuner.cpp DEPS Eigen3::Eigen)
tonus_test(NAME admittance_stability_test SOURCES stability_test.cpp DEPS tonus_admittance)
tonus_test(NAME admittance_retuner_test SOURCES retuner_test.cpp DEPS tonus_admittance)
