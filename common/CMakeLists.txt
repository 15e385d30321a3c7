# Pure libraries (no DDS, except common/dds). Each subdirectory with a CMakeLists.txt is one
# library with its tests beside it.
tonus_add_subdirectories()
