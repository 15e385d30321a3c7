# Every command shown in README.md and docs/*.md runs as written (the rule, the skip list and its
# reasons are in check_documented_commands.py's header). Needs the built binaries and gnuplot.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME docs_commands_run
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_documented_commands.py
          ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
set_tests_properties(docs_commands_run PROPERTIES LABELS integration TIMEOUT 600)
