tonus_library(NAME tonus_stiffness
  SOURCES size_index.cpp proposed_model.cpp previous_method.cpp estimator.cpp
  DEPS tonus_arm tonus_core)
tonus_test(NAME stiffness_test
  SOURCES size_index_test.cpp proposed_model_test.cpp previous_method_test.cpp
  DEPS tonus_stiffness)
