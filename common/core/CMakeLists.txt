tonus_library(NAME tonus_core SOURCES csv.cpp text_file.cpp layout.cpp version.cpp)
# Only these two files see the source path and the revision (top-level CMakeLists.txt), so the
# rest of core keeps its compiler-cache entries across worktrees and commits.
set_source_files_properties(layout.cpp PROPERTIES
  COMPILE_DEFINITIONS "TONUS_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\"")
set_source_files_properties(version.cpp PROPERTIES
  COMPILE_DEFINITIONS "TONUS_PROJECT_VERSION=\"${PROJECT_VERSION}\";TONUS_GIT_REVISION=\"${TONUS_GIT_REVISION}\"")
tonus_test(NAME core_test SOURCES csv_test.cpp text_file_test.cpp layout_test.cpp DEPS tonus_core)
