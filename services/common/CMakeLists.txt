# Scaffolding shared by every service main (flags, DDS config, logging, signals).
add_library(tonus_service STATIC service.cpp status.cpp)
target_include_directories(tonus_service PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/common)
target_compile_options(tonus_service PRIVATE ${TONUS_WARNINGS})
target_link_libraries(tonus_service PUBLIC tonus_dds tonus_config tonus_core CLI11::CLI11 spdlog::spdlog Threads::Threads)

# tonus_service_executable(NAME <name> SOURCES ... DEPS ...): build/bin/tonus-<name>.
function(tonus_service_executable)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;DEPS" ${ARGN})
  add_executable(tonus-${ARG_NAME} ${ARG_SOURCES})
  target_compile_options(tonus-${ARG_NAME} PRIVATE ${TONUS_WARNINGS})
  target_link_libraries(tonus-${ARG_NAME} PRIVATE tonus_service ${ARG_DEPS})
endfunction()

tonus_test(NAME service_test SOURCES service_test.cpp DEPS tonus_service)
