# The offline tool: one binary, one <name>_command.cpp per subcommand (self-registering).
file(GLOB TONUS_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_command.cpp)
add_executable(tonus main.cpp ${TONUS_COMMAND_SOURCES})
target_include_directories(tonus PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(tonus PRIVATE ${TONUS_WARNINGS})
target_link_libraries(tonus PRIVATE CLI11::CLI11 spdlog::spdlog)
# Every pure library that exists is available to the commands.
foreach(_lib tonus_core tonus_arm tonus_stiffness tonus_calibration tonus_fitting tonus_emg
        tonus_identification tonus_damping tonus_posture tonus_recording tonus_admittance
        tonus_robotsim tonus_dds tonus_messages)
  if(TARGET ${_lib})
    target_link_libraries(tonus PRIVATE ${_lib})
  endif()
endforeach()
