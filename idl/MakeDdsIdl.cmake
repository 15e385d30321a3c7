# cmake -DIN=<idl/Name.idl> -DOUT=<build>/dds_idl/Name_.idl -P MakeDdsIdl.cmake
#
# Writes the DDS-level copy of one message IDL, the way rosidl does for ROS 2: the struct
# `tonus::msg::Name` becomes `tonus::msg::dds_::Name_`. Why: the wire type name must read
# `tonus::msg::dds_::Name_` (spec §3) for every vendor, and the generated C++ class must not be
# called `tonus::msg::Name`, which is the plain struct of common/messages. fastddsgen -typeros2
# renames only the registered name and keeps the class `tonus::msg::Name`; idlc has no such
# option. So both generators read this copy (fastddsgen without -typeros2, which would make it
# `dds_::dds_::Name__`); the ctest dds_idl_typeros2_names checks that the names agree with what
# -typeros2 gives for the source IDL. See docs/dds.md.
if(NOT IN OR NOT OUT)
  message(FATAL_ERROR "MakeDdsIdl.cmake: IN and OUT must be set (IN='${IN}' OUT='${OUT}')")
endif()
file(READ "${IN}" text)
get_filename_component(name "${IN}" NAME_WE)

string(REGEX MATCHALL "struct[ \t]+[A-Za-z0-9_]+" structs "${text}")
list(LENGTH structs n_structs)
if(NOT n_structs EQUAL 1 OR NOT structs STREQUAL "struct ${name}")
  message(FATAL_ERROR "${IN}: expected exactly one 'struct ${name}', found '${structs}'")
endif()
foreach(marker "module msg {" "};  // module msg")
  string(FIND "${text}" "${marker}" pos)
  if(pos EQUAL -1)
    message(FATAL_ERROR "${IN}: missing the line '${marker}' that MakeDdsIdl.cmake relies on")
  endif()
endforeach()

string(REPLACE "module msg {" "module msg {\nmodule dds_ {" text "${text}")
string(REPLACE "};  // module msg" "};  // module dds_\n};  // module msg" text "${text}")
string(REGEX REPLACE "struct[ \t]+${name}([ \t\n{])" "struct ${name}_\\1" text "${text}")
set(text "// GENERATED from ${IN} by idl/MakeDdsIdl.cmake; do not edit.\n${text}")

# Only rewrite when the content changes, so the generators do not re-run needlessly.
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
  if(old STREQUAL text)
    return()
  endif()
endif()
file(WRITE "${OUT}" "${text}")
