# Pure libraries (no DDS, except common/dds). Each subdirectory with a CMakeLists.txt is one
# library with its tests beside it; link order between them is resolved by target names.
file(GLOB _tonus_libs RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
list(SORT _tonus_libs)
foreach(_lib_cmake ${_tonus_libs})
  get_filename_component(_lib_dir ${_lib_cmake} DIRECTORY)
  add_subdirectory(${_lib_dir})
endforeach()
