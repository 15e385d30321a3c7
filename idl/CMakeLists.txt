# Message types (spec §3): idl/<Name>.idl, module tonus::msg, one @final struct per file.
# Generated code is a build product (never committed):
#  - tonus_idl_fastdds: Fast DDS C++ types (fastddsgen 2.3.0), classes tonus::msg::dds_::Name_,
#    registered as "tonus::msg::dds_::Name_".
#  - tonus_idl_cyclone: Cyclone DDS C types (idlc 0.10.2), tonus_msg_dds__Name_ with
#    descriptors tonus_msg_dds__Name__desc, registered under the same name (test peer only).
# Both are generated from the same DDS-level copy of the IDL (MakeDdsIdl.cmake explains why).
set(TONUS_IDL_NAMES EmgSample ImuSample RobotState ArmPosture Coactivation ArmStiffness
    ArmImpedance AdmittanceCommand Calibration ProcessStatus MyoStatus)
set(TONUS_IDL_NAMES ${TONUS_IDL_NAMES} PARENT_SCOPE)

find_program(FASTDDSGEN_EXECUTABLE fastddsgen REQUIRED)
set(_dds_idl_dir ${CMAKE_CURRENT_BINARY_DIR}/dds_idl)
set(_fast_dir ${CMAKE_CURRENT_BINARY_DIR}/fastdds)
set(_cyc_dir ${CMAKE_CURRENT_BINARY_DIR}/cyclone)
file(MAKE_DIRECTORY ${_dds_idl_dir} ${_fast_dir} ${_cyc_dir})

set(_fast_sources)
set(_cyc_sources)
set(_source_idls)
foreach(_n ${TONUS_IDL_NAMES})
  set(_src ${CMAKE_CURRENT_SOURCE_DIR}/${_n}.idl)
  set(_dds ${_dds_idl_dir}/${_n}_.idl)
  list(APPEND _source_idls ${_src})
  add_custom_command(
    OUTPUT ${_dds}
    COMMAND ${CMAKE_COMMAND} -DIN=${_src} -DOUT=${_dds} -P ${CMAKE_CURRENT_SOURCE_DIR}/MakeDdsIdl.cmake
    DEPENDS ${_src} ${CMAKE_CURRENT_SOURCE_DIR}/MakeDdsIdl.cmake
    COMMENT "DDS-level IDL ${_n}_.idl")
  set(_fast_out ${_fast_dir}/${_n}_.h ${_fast_dir}/${_n}_.cxx ${_fast_dir}/${_n}_PubSubTypes.h
      ${_fast_dir}/${_n}_PubSubTypes.cxx)
  add_custom_command(
    OUTPUT ${_fast_out}
    COMMAND ${FASTDDSGEN_EXECUTABLE} -replace -d ${_fast_dir} ${_dds}
    DEPENDS ${_dds}
    COMMENT "fastddsgen ${_n}_.idl")
  list(APPEND _fast_sources ${_fast_out})
  list(APPEND _cyc_sources ${_cyc_dir}/${_n}_.c ${_cyc_dir}/${_n}_.h)
endforeach()

add_library(tonus_idl_fastdds STATIC ${_fast_sources})
target_include_directories(tonus_idl_fastdds SYSTEM PUBLIC ${_fast_dir})
target_link_libraries(tonus_idl_fastdds PUBLIC fastrtps fastcdr)
set_target_properties(tonus_idl_fastdds PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Cyclone DDS C types, for the cross-vendor test peer only (services use Fast DDS).
find_package(CycloneDDS QUIET CONFIG)
find_program(IDLC_EXECUTABLE idlc)
if(CycloneDDS_FOUND AND IDLC_EXECUTABLE)
  # idlc takes one IDL file per run.
  foreach(_n ${TONUS_IDL_NAMES})
    add_custom_command(
      OUTPUT ${_cyc_dir}/${_n}_.c ${_cyc_dir}/${_n}_.h
      COMMAND ${IDLC_EXECUTABLE} -o ${_cyc_dir} ${_dds_idl_dir}/${_n}_.idl
      DEPENDS ${_dds_idl_dir}/${_n}_.idl
      COMMENT "idlc ${_n}_.idl (Cyclone DDS C types)")
  endforeach()
  add_library(tonus_idl_cyclone STATIC ${_cyc_sources})
  target_include_directories(tonus_idl_cyclone SYSTEM PUBLIC ${_cyc_dir})
  target_link_libraries(tonus_idl_cyclone PUBLIC CycloneDDS::ddsc)
  set_target_properties(tonus_idl_cyclone PROPERTIES POSITION_INDEPENDENT_CODE ON LINKER_LANGUAGE C)
else()
  message(STATUS "Cyclone DDS or idlc not found: no tonus_idl_cyclone, no cross-vendor test")
endif()

# Check that the wire names equal what `fastddsgen -typeros2` gives for the source IDL.
add_test(NAME dds_idl_typeros2_names
         COMMAND ${CMAKE_COMMAND} -DFASTDDSGEN=${FASTDDSGEN_EXECUTABLE}
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/typeros2_check -DGEN=${_fast_dir}
                 "-DNAMES=${TONUS_IDL_NAMES}" -DSRC=${CMAKE_CURRENT_SOURCE_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/CheckTypeRos2.cmake)
set_tests_properties(dds_idl_typeros2_names PROPERTIES LABELS unit)
