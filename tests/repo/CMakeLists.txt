# The repository stands alone: no tracked file refers to the workplace folder beside a clone or
# to a machine-specific path outside the repository (the rule is in check_self_contained.py's header).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME repo_self_contained
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_self_contained.py ${PROJECT_SOURCE_DIR})
set_tests_properties(repo_self_contained PROPERTIES LABELS unit TIMEOUT 60)
