# `cpack -G DEB` in the build directory: tonus_<version>_<arch>.deb, installed under /usr with
# the configuration in /etc/tonus (marked as conffiles, so an upgrade keeps local edits). The
# runtime dependencies are the packages of the shared libraries the binaries link
# (dpkg-shlibdeps, from dpkg-dev: tools/setup.sh installs it).
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME tonus)
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_DESCRIPTION
    "Tonus estimates online the impedance of the human arm guiding a collaborative robot by hand (two Myo armbands: posture and co-activation) and retunes the robot's admittance controller from it. Services over Fast DDS, an offline tool, a replay of recorded sessions.")
set(CPACK_PACKAGE_CONTACT "Tonus project <tonus@localhost>")
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "Tonus project <tonus@localhost>")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# tonus-security (a script) runs openssl; shlibdeps only sees the binaries.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "openssl")
# The install script decides /etc/tonus from the prefix /usr: that needs DESTDIR staging with
# the real prefix (not a staging prefix).
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_INSTALL_PREFIX /usr)  # the prefix of the install step when CPACK_SET_DESTDIR is on
set(CPACK_SET_DESTDIR ON)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_COMPRESSION_TYPE gzip)  # xz takes minutes on 2 cores for ~10 MB of binaries
# Every file installed under /etc is a conffile.
set(_tonus_conffiles "${PROJECT_BINARY_DIR}/debian/conffiles")
file(GLOB _tonus_config_names RELATIVE "${PROJECT_SOURCE_DIR}/deploy/config"
     "${PROJECT_SOURCE_DIR}/deploy/config/*.yaml")
set(_tonus_conf_text "")
foreach(_name ${_tonus_config_names} tonus_profiles.xml tonus.env calibration.args posture.args
        coactivation.args stiffness.args damping.args retuner.args robotsim.args)
  string(APPEND _tonus_conf_text "/etc/tonus/${_name}\n")
endforeach()
file(WRITE "${_tonus_conffiles}" "${_tonus_conf_text}")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA "${_tonus_conffiles}")
include(CPack)
