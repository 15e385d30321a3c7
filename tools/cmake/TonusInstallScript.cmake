# Runs inside `cmake --install` (install(SCRIPT) from TonusInstall.cmake), after the binaries
# and the data are in place. Inputs set by the install(CODE) before it: TONUS_SOURCE_DIR,
# TONUS_BUILD_DIR, TONUS_INSTALL_BINDIR, TONUS_INSTALLED_PROGRAMS, TONUS_VERSION.
#
# 1. Configuration into <prefix>/etc/tonus, or /etc/tonus when the prefix is /usr (FHS; the same
#    rule as common/core/layout.cpp and deploy/scripts/tonus-pipeline).
# 2. systemd units with this prefix's paths, and one <service>.args per service.
# 3. Help pages: each installed binary's --help (and its subcommands') as text and as a man page.
set(_prefix "${CMAKE_INSTALL_PREFIX}")
string(REGEX REPLACE "/+$" "" _prefix "${_prefix}")
if(_prefix STREQUAL "/usr")
  set(_etc "/etc/tonus")
else()
  set(_etc "${_prefix}/etc/tonus")
endif()
set(_bin "${_prefix}/${TONUS_INSTALL_BINDIR}")
# Generated files are staged per destination, so two installs (a test's and cpack's) never share.
string(MD5 _stage_id "$ENV{DESTDIR}${_prefix}")
set(_stage "${TONUS_BUILD_DIR}/install-stage/${_stage_id}")
file(REMOVE_RECURSE "${_stage}")
file(MAKE_DIRECTORY "${_stage}/etc" "${_stage}/systemd" "${_stage}/help" "${_stage}/man")

# --- 1. configuration ---------------------------------------------------------------------
file(GLOB _configs "${TONUS_SOURCE_DIR}/deploy/config/*.yaml")
file(INSTALL DESTINATION "${_etc}" TYPE FILE FILES ${_configs}
     "${TONUS_SOURCE_DIR}/deploy/qos/tonus_profiles.xml" "${TONUS_SOURCE_DIR}/deploy/systemd/tonus.env")

# --- 2. systemd -----------------------------------------------------------------------------
set(TONUS_BINDIR "${_bin}")
set(TONUS_CONFDIR "${_etc}")
configure_file("${TONUS_SOURCE_DIR}/deploy/systemd/tonus@.service.in" "${_stage}/systemd/tonus@.service" @ONLY)
configure_file("${TONUS_SOURCE_DIR}/deploy/systemd/tonus.target" "${_stage}/systemd/tonus.target" COPYONLY)
file(INSTALL DESTINATION "${_prefix}/lib/systemd/system" TYPE FILE
     FILES "${_stage}/systemd/tonus@.service" "${_stage}/systemd/tonus.target")
# Per-service arguments: its settings file and data files (calibration.yaml is the calibration
# itself, the calibration service's settings are calibration_service.yaml).
set(_args_calibration "--config ${_etc}/calibration_service.yaml --calibration ${_etc}/calibration.yaml")
set(_args_damping "--config ${_etc}/damping.yaml --table ${_etc}/damping_table.yaml")
set(_args_files "")
foreach(_svc calibration posture coactivation stiffness damping retuner robotsim)
  if(DEFINED _args_${_svc})
    set(_args "${_args_${_svc}}")
  else()
    set(_args "--config ${_etc}/${_svc}.yaml")
  endif()
  file(WRITE "${_stage}/etc/${_svc}.args"
       "# tonus@${_svc}.service: arguments beyond tonus.env (deploy/systemd/tonus@.service.in)\nTONUS_ARGS=\"${_args}\"\n")
  list(APPEND _args_files "${_stage}/etc/${_svc}.args")
endforeach()
file(INSTALL DESTINATION "${_etc}" TYPE FILE FILES ${_args_files})

# --- 3. help pages ----------------------------------------------------------------------------
# The installed binary prints its defaults for this prefix; under DESTDIR (cpack) its location
# is the staging directory, so the staged paths are mapped back to the final ones.
set(_destdir "$ENV{DESTDIR}")
function(_tonus_clean_paths text out)
  if(_destdir)
    string(REPLACE "${_destdir}${_prefix}/etc/tonus" "${_etc}" text "${text}")
    string(REPLACE "${_destdir}" "" text "${text}")
  endif()
  set(${out} "${text}" PARENT_SCOPE)
endfunction()

function(_tonus_help exe args out)
  execute_process(COMMAND "${exe}" ${args} --help RESULT_VARIABLE rc OUTPUT_VARIABLE text
                  ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${exe} ${args} --help failed (exit ${rc}): ${err}")
  endif()
  _tonus_clean_paths("${text}" text)
  set(${out} "${text}" PARENT_SCOPE)
endfunction()

# roff needs backslashes doubled and lines starting with . or ' protected.
function(_tonus_roff text out)
  string(REPLACE "\\" "\\\\" text "${text}")
  string(REGEX REPLACE "(^|\n)([.'])" "\\1\\\\&\\2" text "${text}")
  set(${out} "${text}" PARENT_SCOPE)
endfunction()

set(_pages "")
foreach(_program ${TONUS_INSTALLED_PROGRAMS} tonus-pipeline tonus-security)
  set(_exe "${_destdir}${_bin}/${_program}")
  _tonus_help("${_exe}" "" _text)
  set(_full "${_text}")
  # Subcommands (tonus, tonus-bench): CLI11 lists them under "Subcommands:".
  string(REGEX MATCH "[Ss][Uu][Bb][Cc][Oo][Mm][Mm][Aa][Nn][Dd][Ss]:\n(  [^\n]*\n?)+" _subs "${_text}")
  string(REGEX MATCHALL "\n  [a-z][a-z0-9-]*" _names "${_subs}")
  foreach(_name ${_names})
    string(STRIP "${_name}" _name)
    _tonus_help("${_exe}" "${_name}" _sub_text)
    string(APPEND _full "\n${_program} ${_name}\n\n${_sub_text}")
  endforeach()
  file(WRITE "${_stage}/help/${_program}.txt" "${_full}")
  string(REGEX MATCH "^[^\n]*" _summary "${_text}")
  string(REGEX REPLACE "^${_program}: *" "" _summary "${_summary}")
  string(REGEX REPLACE "^Usage:.*" "Tonus ${_program}" _summary "${_summary}")
  string(TOUPPER "${_program}" _upper)
  _tonus_roff("${_full}" _body)
  _tonus_roff("${_summary}" _summary)
  file(WRITE "${_stage}/man/${_program}.1"
       ".TH ${_upper} 1 \"\" \"Tonus ${TONUS_VERSION}\" \"Tonus manual\"\n"
       ".SH NAME\n${_program} \\- ${_summary}\n"
       ".SH DESCRIPTION\nThe text of \\fB${_program} --help\\fR"
       " (paths as installed under ${_prefix}).\n.PP\n.nf\n${_body}\n.fi\n"
       ".SH FILES\n${_bin}, ${_etc}, ${_prefix}/share/tonus\n"
       ".SH SEE ALSO\n${_prefix}/share/doc/tonus/README.md\n")
  list(APPEND _pages "${_stage}/man/${_program}.1")
endforeach()
file(GLOB _help_texts "${_stage}/help/*.txt")
file(INSTALL DESTINATION "${_prefix}/share/doc/tonus/help" TYPE FILE FILES ${_help_texts})
file(INSTALL DESTINATION "${_prefix}/share/man/man1" TYPE FILE FILES ${_pages})
