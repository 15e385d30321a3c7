# `cmake --install build --prefix P` and `cpack -G DEB` (README "Install"). FHS layout:
#   P/bin/                     the binaries, tonus-pipeline and tonus-security
#   P/share/tonus/data/        thesis tables, assumed trial positions, myo-readings (MIT, LICENSE)
#   P/share/tonus/recordings/  the bundled session (session-p5p7)
#   P/share/tonus/foxglove/    the Foxglove layout of tonus-viz (tonus-layout.json)
#   P/etc/tonus/               service configs, calibration.yaml, damping_table.yaml,
#                              tonus_profiles.xml, tonus.env, <service>.args (systemd) --
#                              /etc/tonus when P is /usr (decided at install time, see below)
#   P/lib/systemd/system/      tonus@.service (paths of this prefix filled in), tonus.target
#   P/share/man/man1/          one page per binary, from its --help (generated at install time)
#   P/share/doc/tonus/         README, docs/, the --help texts (help/<binary>.txt)
# The binaries and the script find these files from their own location (common/core/layout.hpp),
# so an installed Tonus never reads the source or build tree.
include(GNUInstallDirs)

set(_tonus_targets "")
foreach(_program ${TONUS_PROGRAMS})
  if(TARGET ${_program})
    list(APPEND _tonus_targets ${_program})
  endif()
endforeach()
install(TARGETS ${_tonus_targets} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(PROGRAMS deploy/scripts/tonus-pipeline deploy/security/tonus-security
        DESTINATION ${CMAKE_INSTALL_BINDIR})

# Read-only data.
install(DIRECTORY deploy/data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/tonus/data)
install(DIRECTORY replay/data/session-p5p7 DESTINATION ${CMAKE_INSTALL_DATADIR}/tonus/recordings)
install(FILES replay/data/README.md DESTINATION ${CMAKE_INSTALL_DATADIR}/tonus/recordings)
install(FILES deploy/foxglove/tonus-layout.json DESTINATION ${CMAKE_INSTALL_DATADIR}/tonus/foxglove)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)

# Configuration, systemd units and help pages need the final prefix, which `cmake --install
# --prefix` may change after configuring: tools/cmake/TonusInstallScript.cmake decides them at
# install time (CMAKE_INSTALL_PREFIX there is the effective prefix, DESTDIR is honoured).
install(CODE "
  set(TONUS_SOURCE_DIR \"${PROJECT_SOURCE_DIR}\")
  set(TONUS_BUILD_DIR \"${PROJECT_BINARY_DIR}\")
  set(TONUS_INSTALL_BINDIR \"${CMAKE_INSTALL_BINDIR}\")
  set(TONUS_INSTALLED_PROGRAMS \"${_tonus_targets}\")
  set(TONUS_VERSION \"${PROJECT_VERSION}\")
")
install(SCRIPT tools/cmake/TonusInstallScript.cmake)

# Debian package: cpack -G DEB in the build directory (tools/cmake/TonusPackage.cmake).
include(tools/cmake/TonusPackage.cmake)
