# The offline tool, the monitor, the benchmarks and the process launcher.
tonus_add_subdirectories()
