# Middleware layer (spec §3): typed transport over the plain messages; Fast DDS inside only.
tonus_library(NAME tonus_dds
  SOURCES config.cpp transport.cpp cdr.cpp convert.cpp in_memory_transport.cpp
          fastdds_transport.cpp fastdds_log.cpp ping.cpp domain_lease.cpp
          network_interfaces.cpp participant_id.cpp
  DEPS tonus_messages tonus_idl_fastdds fastrtps fastcdr Threads::Threads)

# tonus-dds-ping (build/bin): one-hop round-trip latency, spawns its own pong peer.
add_executable(tonus-dds-ping ping_main.cpp)
target_compile_options(tonus-dds-ping PRIVATE ${TONUS_WARNINGS})
target_link_libraries(tonus-dds-ping PRIVATE tonus_dds tonus_core CLI11::CLI11)

# Tests: same as tonus_test() but ctest names get the prefix "dds_" (ctest -R dds_).
function(tonus_dds_gtest name)
  add_executable(${name} ${ARGN})
  target_compile_options(${name} PRIVATE ${TONUS_WARNINGS})
  target_link_libraries(${name} PRIVATE tonus_dds GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE TONUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             TONUS_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(${name} TEST_PREFIX "dds_" DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
endfunction()
tonus_dds_gtest(dds_cdr_test cdr_test.cpp)
tonus_dds_gtest(dds_transport_test transport_test.cpp)
tonus_dds_gtest(dds_cell_test cell_transport_test.cpp)
tonus_dds_gtest(dds_raw_subscriber_test raw_subscriber_test.cpp)
tonus_dds_gtest(dds_network_interfaces_test network_interfaces_test.cpp)
tonus_dds_gtest(dds_participant_id_test participant_id_test.cpp)
# Destroying a transport before its endpoints: no invalid access (valgrind memcheck).
find_program(VALGRIND_EXECUTABLE valgrind)
if(VALGRIND_EXECUTABLE)
  add_test(NAME dds_transport_destroy_order_valgrind
    COMMAND ${VALGRIND_EXECUTABLE} --error-exitcode=99 --errors-for-leak-kinds=none
            --leak-check=no $<TARGET_FILE:dds_transport_test>
            --gtest_filter=*EndpointsMayOutliveTransport*)
  set_tests_properties(dds_transport_destroy_order_valgrind PROPERTIES LABELS unit TIMEOUT 300)
endif()

# The same, under AddressSanitizer: the transport's own sources and the test are compiled again
# with -fsanitize=address (Fast DDS, fastcdr and the generated types stay uninstrumented), for
# the Fast DDS and the in-memory transport; any ASan report fails the test (exit code 99).
include(CheckCXXSourceCompiles)
set(CMAKE_REQUIRED_FLAGS "-fsanitize=address")
set(CMAKE_REQUIRED_LINK_OPTIONS "-fsanitize=address")
check_cxx_source_compiles("int main() { return 0; }" TONUS_HAS_ASAN)
unset(CMAKE_REQUIRED_FLAGS)
unset(CMAKE_REQUIRED_LINK_OPTIONS)
if(TONUS_HAS_ASAN)
  add_executable(dds_transport_destroy_order_asan transport_test.cpp config.cpp transport.cpp
                 cdr.cpp convert.cpp in_memory_transport.cpp fastdds_transport.cpp fastdds_log.cpp
                 network_interfaces.cpp participant_id.cpp
                 domain_lease.cpp)
  target_compile_options(dds_transport_destroy_order_asan PRIVATE ${TONUS_WARNINGS}
                         -fsanitize=address -fno-omit-frame-pointer -O1 -g)
  target_link_options(dds_transport_destroy_order_asan PRIVATE -fsanitize=address)
  target_include_directories(dds_transport_destroy_order_asan PRIVATE ${PROJECT_SOURCE_DIR}/common)
  target_link_libraries(dds_transport_destroy_order_asan PRIVATE tonus_messages tonus_idl_fastdds
                        fastrtps fastcdr Threads::Threads GTest::gtest GTest::gtest_main)
  target_compile_definitions(dds_transport_destroy_order_asan PRIVATE
    TONUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}" TONUS_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  set_target_properties(dds_transport_destroy_order_asan PROPERTIES
                        RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  add_test(NAME dds_transport_destroy_order_asan
    COMMAND dds_transport_destroy_order_asan --gtest_filter=*EndpointsMayOutliveTransport*)
  # Leaks are not the question (Fast DDS keeps process-wide singletons); invalid accesses are.
  # new_delete_type_mismatch=0: Fast DDS 2.9.1 itself deletes its StatisticsReaderImpl (64 B)
  # through RTPSReader (56 B) in ~RTPSReader, inside libfastrtps, in any destruction order.
  set_tests_properties(dds_transport_destroy_order_asan PROPERTIES LABELS unit TIMEOUT 120
    ENVIRONMENT
    "ASAN_OPTIONS=detect_leaks=0:new_delete_type_mismatch=0:halt_on_error=1:exitcode=99")
endif()

# Every test that touches DDS runs on domain ids leased for it alone (dds/domain_lease.hpp):
# command-line tests through the wrapper dds_with_domain (it replaces @DOMAIN@ / @DOMAIN+k@ in
# the arguments, exports TONUS_DOMAIN_ID and a private TMPDIR it removes on success), C++ tests
# through tonus::dds::TestDomain(). Two ctest runs on one host (or in parallel) never share one.
add_executable(dds_with_domain with_domain_main.cpp)
target_compile_options(dds_with_domain PRIVATE ${TONUS_WARNINGS})
target_link_libraries(dds_with_domain PRIVATE tonus_dds)
set_target_properties(dds_with_domain PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
set(TONUS_WITH_DOMAIN $<TARGET_FILE:dds_with_domain> CACHE INTERNAL
  "ctest wrapper: dds_with_domain <count> <command...> (leased domains, private TMPDIR)")
set(_wd ${TONUS_WITH_DOMAIN})
set(_profiles ${PROJECT_SOURCE_DIR}/deploy/qos/tonus_profiles.xml)
add_executable(dds_test_peer dds_test_peer.cpp)
target_compile_options(dds_test_peer PRIVATE ${TONUS_WARNINGS})
target_link_libraries(dds_test_peer PRIVATE tonus_dds CLI11::CLI11)
set_target_properties(dds_test_peer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
set(_driver ${CMAKE_CURRENT_SOURCE_DIR}/run_two_process.sh)
set(_peer $<TARGET_FILE:dds_test_peer>)

add_test(NAME dds_two_process_shm
  COMMAND ${_wd} 1 ${_driver}
    ${_peer} --role sub --domain @DOMAIN@ --profiles ${_profiles} --count 200 --
    ${_peer} --role pub --domain @DOMAIN@ --profiles ${_profiles} --count 200 --period-ms 2)
add_test(NAME dds_two_process_udp_localhost
  COMMAND ${_wd} 1 ${_driver}
    ${_peer} --role sub --domain @DOMAIN@ --profiles ${_profiles} --count 200
             --participant-profile tonus_participant_udp_localhost --
    ${_peer} --role pub --domain @DOMAIN@ --profiles ${_profiles} --count 200 --period-ms 2
             --participant-profile tonus_participant_udp_localhost)
# Publisher stops (deadline missed after 200 ms), then is SIGKILLed (liveliness lost after the
# 1 s lease of tonus_estimate).
add_test(NAME dds_deadline_and_liveliness_lost
  COMMAND ${_wd} 1 ${_driver}
    ${_peer} --role sub --domain @DOMAIN@ --profiles ${_profiles} --count 20 --expect-deadline
             --expect-liveliness-lost --
    ${_peer} --role pub --domain @DOMAIN@ --profiles ${_profiles} --count 20 --then crash)
# Replay as fast as possible through tonus_replay_lossless into a slow consumer with a small
# queue: every one of 20000 samples must arrive, in order (the writer is paced, nothing dropped).
add_test(NAME dds_replay_lossless
  COMMAND ${_wd} 1 ${_driver}
    ${_peer} --role sub --domain @DOMAIN@ --profiles ${_profiles} --count 20000
             --profile tonus_replay_lossless --queue 64 --backpressure --consume-us 20 --
    ${_peer} --role pub --domain @DOMAIN@ --profiles ${_profiles} --count 20000 --period-ms 0
             --profile tonus_replay_lossless)
# Two copies of a multi-process test at once, each on its own leased domain: both must pass
# (what two ctest runs on one host need). With one fixed domain for both, each subscriber gets
# the other copy's samples too and fails.
add_test(NAME dds_two_copies_at_once
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/run_twice_at_once.sh ${_wd} 1 ${_driver}
    ${_peer} --role sub --domain @DOMAIN@ --profiles ${_profiles} --count 200 --
    ${_peer} --role pub --domain @DOMAIN@ --profiles ${_profiles} --count 200 --period-ms 2)
set_tests_properties(dds_two_process_shm dds_two_process_udp_localhost
  dds_deadline_and_liveliness_lost dds_replay_lossless dds_two_copies_at_once
  PROPERTIES LABELS integration TIMEOUT 60)

# Cross-vendor: Fast DDS publisher -> Cyclone DDS C subscriber (idlc types) over UDPv4 loopback.
# (idl/ builds tonus_idl_cyclone under the same condition; it is configured after common/.)
find_package(CycloneDDS QUIET CONFIG)
find_program(IDLC_EXECUTABLE idlc)
if(CycloneDDS_FOUND AND IDLC_EXECUTABLE)
  add_executable(dds_cyclone_sub dds_cyclone_sub.c)
  target_link_libraries(dds_cyclone_sub PRIVATE tonus_idl_cyclone CycloneDDS::ddsc)
  set_target_properties(dds_cyclone_sub PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  add_test(NAME dds_cyclone_interop
    COMMAND ${_wd} 1 ${_driver}
      $<TARGET_FILE:dds_cyclone_sub> @DOMAIN@ 100 20 --
      ${_peer} --role pub --domain @DOMAIN@ --profiles ${_profiles} --count 100 --period-ms 5
               --participant-profile tonus_participant_udp_localhost)
  # Late joiners of a lossless stream (Fast DDS and Cyclone DDS readers): no hole.
  add_test(NAME dds_lossless_late_joiners
    COMMAND ${_wd} 1 ${CMAKE_CURRENT_SOURCE_DIR}/run_late_joiners.sh ${_peer}
      $<TARGET_FILE:dds_cyclone_sub> ${_profiles} @DOMAIN@ 40000)
  set_tests_properties(dds_lossless_late_joiners PROPERTIES LABELS integration TIMEOUT 180
    ENVIRONMENT "CYCLONEDDS_URI=file://${CMAKE_CURRENT_SOURCE_DIR}/cyclone_localhost.xml")
  # The same, with every 10th of the first 2000 packets to each reader lost (the writer's
  # --join-loss): a late reader that took samples before its first heartbeat would get a hole;
  # the writer's sync of new readers (docs/dds.md, "Late joiners") must prevent it. The writer's
  # final wait for acknowledgments is bounded at 60 s (it only prints the outcome): once, with
  # two full test suites running at once, it waited its whole 120 s default for two late
  # readers that had received every sample, and the test hit its 180 s timeout.
  add_test(NAME dds_lossless_late_joiners_lossy
    COMMAND ${_wd} 1 ${CMAKE_CURRENT_SOURCE_DIR}/run_late_joiners.sh ${_peer}
      $<TARGET_FILE:dds_cyclone_sub> ${_profiles} @DOMAIN@ 40000)
  set_tests_properties(dds_lossless_late_joiners_lossy PROPERTIES LABELS integration TIMEOUT 180
    ENVIRONMENT "CYCLONEDDS_URI=file://${CMAKE_CURRENT_SOURCE_DIR}/cyclone_localhost.xml;LATE_JOINERS_PUB_ARGS=--join-loss 10 2000 --timeout-s 60")
  set_tests_properties(dds_cyclone_interop PROPERTIES LABELS integration TIMEOUT 60
    ENVIRONMENT "CYCLONEDDS_URI=file://${CMAKE_CURRENT_SOURCE_DIR}/cyclone_localhost.xml")
endif()

add_test(NAME dds_ping_smoke
  COMMAND ${_wd} 1 $<TARGET_FILE:tonus-dds-ping> --domain @DOMAIN@ --samples 50 --warmup 5 --period-ms 2)
set_tests_properties(dds_ping_smoke PROPERTIES LABELS integration TIMEOUT 60)

# Restarts on one host over shared memory (issue 15; docs/dds.md, "Participant ids under shared
# memory"): a SIGKILLed and at once restarted reader hears its writers again (8 restarts; with
# Fast DDS's own ids 4 runs in 5 failed within 5 restarts), and 6 participants started at once
# get distinct ids, none of a killed participant's.
add_executable(dds_restart_peer dds_restart_peer.cpp)
target_compile_options(dds_restart_peer PRIVATE ${TONUS_WARNINGS})
target_link_libraries(dds_restart_peer PRIVATE tonus_dds CLI11::CLI11)
set_target_properties(dds_restart_peer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
add_test(NAME dds_restarted_reader_shm
  COMMAND ${_wd} 1 sh ${CMAKE_CURRENT_SOURCE_DIR}/run_restarted_reader.sh
    $<TARGET_FILE:dds_restart_peer> ${_profiles} @DOMAIN@ 8 100 0)
add_test(NAME dds_simultaneous_start_shm
  COMMAND ${_wd} 1 sh ${CMAKE_CURRENT_SOURCE_DIR}/run_simultaneous_start.sh
    $<TARGET_FILE:dds_restart_peer> ${_profiles} @DOMAIN@ 6)
set_tests_properties(dds_restarted_reader_shm dds_simultaneous_start_shm
  PROPERTIES LABELS integration TIMEOUT 120)
