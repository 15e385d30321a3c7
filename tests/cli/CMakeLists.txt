# Tests of the `tonus` command-line contracts (spec §4.2): run the real binary.
tonus_test(NAME cli_estimate_test SOURCES estimate_cli_test.cpp DEPS tonus_arm tonus_core)
add_dependencies(cli_estimate_test tonus)
