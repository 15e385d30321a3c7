# tonus-myo (live Myo acquisition over a BLED112) and tonus-myo-emulator (a BLED112 + armbands on
# a pseudo-terminal). docs/acquisition.md.
add_library(tonus_acquisition STATIC serial_link.cpp bled112_client.cpp emulator.cpp myo_node.cpp)
target_include_directories(tonus_acquisition PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/common)
target_compile_options(tonus_acquisition PRIVATE ${TONUS_WARNINGS})
target_link_libraries(tonus_acquisition PUBLIC tonus_myo tonus_recording tonus_dds tonus_service
                      spdlog::spdlog util)
tonus_service_executable(NAME myo SOURCES main.cpp DEPS tonus_acquisition)
add_executable(tonus-myo-emulator emulator_main.cpp)
target_compile_options(tonus-myo-emulator PRIVATE ${TONUS_WARNINGS})
target_link_libraries(tonus-myo-emulator PRIVATE tonus_acquisition CLI11::CLI11)

# End to end through DDS against the emulator (leased domains, dds::TestDomain).
tonus_test(NAME acquisition_dds_test SOURCES acquisition_dds_test.cpp DEPS tonus_acquisition tonus_dds)
add_dependencies(acquisition_dds_test tonus-myo tonus-myo-emulator)
target_compile_definitions(acquisition_dds_test PRIVATE
  TONUS_PROFILES_XML="${PROJECT_SOURCE_DIR}/deploy/qos/tonus_profiles.xml")
