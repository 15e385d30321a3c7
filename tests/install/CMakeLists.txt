# Tests of what users get from `cmake --install` and `cpack -G DEB` (README "Install"), and of
# --version on every binary. They run the real binaries; the install run leases its two DDS domains (dds_with_domain).
set(_programs "")
foreach(_program ${TONUS_PROGRAMS})  # tools/cmake/TonusPrograms.cmake
  if(TARGET ${_program})
    list(APPEND _programs ${_program})
  endif()
endforeach()

add_test(NAME install_version_of_every_binary
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/version_test.sh ${CMAKE_BINARY_DIR}/bin
          ${PROJECT_SOURCE_DIR} ${PROJECT_VERSION} ${TONUS_GIT_REVISION} ${_programs})

# Install into a temporary prefix, hide the source and build trees (tmpfs mounts in a private
# mount namespace), run the installed pipeline on the installed recording and compare its
# estimates with the build tree's run of the same recording.
add_test(NAME install_runs_without_source_and_build_trees
  COMMAND ${TONUS_WITH_DOMAIN} 2 bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh
          ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} @DOMAIN@ @DOMAIN+1@)
set_tests_properties(install_runs_without_source_and_build_trees PROPERTIES
  TIMEOUT 300 SKIP_RETURN_CODE 77 LABELS integration RUN_SERIAL TRUE)

# cpack -G DEB: the package builds, lists the expected files, depends on the packages of the
# libraries the binaries link.
add_test(NAME install_deb_package
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deb_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_VERSION})
set_tests_properties(install_version_of_every_binary install_deb_package PROPERTIES
  TIMEOUT 300 LABELS integration)
