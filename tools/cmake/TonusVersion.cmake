# TONUS_GIT_REVISION: `git describe --always --dirty` of the source tree at configure time (what
# every binary's --version prints beside PROJECT_VERSION), "unknown" without git or a checkout.
# It is the revision of the last configure: reconfigure (cmake -S . -B build) to refresh it.
set(TONUS_GIT_REVISION "unknown")
find_package(Git QUIET)
if(GIT_FOUND AND EXISTS "${PROJECT_SOURCE_DIR}/.git")
  execute_process(COMMAND "${GIT_EXECUTABLE}" describe --always --dirty
                  WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}"
                  RESULT_VARIABLE _tonus_git_rc OUTPUT_VARIABLE _tonus_git_rev
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(_tonus_git_rc EQUAL 0 AND NOT _tonus_git_rev STREQUAL "")
    set(TONUS_GIT_REVISION "${_tonus_git_rev}")
  endif()
endif()
message(STATUS "Tonus ${PROJECT_VERSION}, git revision ${TONUS_GIT_REVISION}")
