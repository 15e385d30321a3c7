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

# End to end through DDS against the emulator (leased domains, dds::TestDomain). Its stamp
# check compares with the emulated sensor time, so it runs alone (RUN_SERIAL): two busy cores
# shared with other tests delay the emulator's and the reader's wake-ups by whole periods.
add_executable(acquisition_dds_test acquisition_dds_test.cpp)
target_compile_options(acquisition_dds_test PRIVATE ${TONUS_WARNINGS})
target_link_libraries(acquisition_dds_test PRIVATE tonus_acquisition tonus_dds GTest::gtest
                      GTest::gtest_main)
target_compile_definitions(acquisition_dds_test PRIVATE
  TONUS_DATA_DIR="${PROJECT_SOURCE_DIR}/deploy/data" TONUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TONUS_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
set_target_properties(acquisition_dds_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
gtest_discover_tests(acquisition_dds_test DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS integration RUN_SERIAL TRUE)
add_dependencies(acquisition_dds_test tonus-myo tonus-myo-emulator)
target_compile_definitions(acquisition_dds_test PRIVATE
  TONUS_PROFILES_XML="${PROJECT_SOURCE_DIR}/deploy/qos/tonus_profiles.xml")
