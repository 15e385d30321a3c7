# Tests of the command-line contracts and multi-process integration tests.
tonus_add_subdirectories()
