# Replay and record (spec §1, §5; docs/replay.md): tonus-replay publishes a recording (Myo CSV
# sets + robot-state CSV, or a rosbag2 bag) with its stamps; tonus-record writes the Tonus topics
# into a rosbag2 bag. services/common (tonus_service_executable) is configured before replay/.
add_library(tonus_replay_node STATIC replay_plan.cpp replay_node.cpp record_node.cpp)
target_include_directories(tonus_replay_node PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/common)
target_compile_options(tonus_replay_node PRIVATE ${TONUS_WARNINGS})
target_link_libraries(tonus_replay_node PUBLIC tonus_dds tonus_recording tonus_messages
                      tonus_service yaml-cpp spdlog::spdlog)

tonus_service_executable(NAME replay SOURCES main.cpp DEPS tonus_replay_node)
tonus_service_executable(NAME record SOURCES record_main.cpp DEPS tonus_replay_node)

# Unit tests: InMemoryTransport, no real DDS.
tonus_test(NAME replay_node_test SOURCES replay_node_test.cpp DEPS tonus_replay_node tonus_dds)

# Multi-process tests over Fast DDS on leased private domains (dds::TestDomain, see
# replay_dds_test.cpp), so they may run in parallel. They start build/bin/tonus-replay,
# tonus-record and tonus, so those are dependencies.
tonus_test(NAME replay_dds_test SOURCES replay_dds_test.cpp DEPS tonus_replay_node tonus_dds)
# (tools/ is configured after replay/; add_dependencies resolves names at generate time.)
add_dependencies(replay_dds_test tonus-replay tonus-record tonus)
target_compile_definitions(replay_dds_test PRIVATE
  TONUS_PROFILES_XML="${PROJECT_SOURCE_DIR}/deploy/qos/tonus_profiles.xml")
