# Myo acquisition protocols (docs/acquisition.md): the Myo GATT layer, BGAPI (BLED112) framing
# and messages, the BLE-like burst model and per-sample stamp reconstruction. Pure C++, no I/O.
tonus_library(NAME tonus_myo SOURCES gatt.cpp bgapi.cpp stamps.cpp)
tonus_test(NAME myo_protocol_test SOURCES gatt_test.cpp bgapi_test.cpp DEPS tonus_myo)
tonus_test(NAME myo_stamps_test SOURCES stamps_test.cpp DEPS tonus_myo)
add_executable(myo_stamp_bench stamps_bench.cpp)
target_compile_options(myo_stamp_bench PRIVATE ${TONUS_WARNINGS})
target_link_libraries(myo_stamp_bench PRIVATE tonus_myo)

# libFuzzer target over the BGAPI parser and the GATT decoders: needs clang (Debian clang 14)
# with -fsanitize=fuzzer,address; built in its own sub-build so the main build's compiler
# does not matter. The ctest runs it for a bounded number of inputs (seconds).
find_program(TONUS_CLANGXX NAMES clang++-14 clang++)
if(TONUS_CLANGXX)
  set(_fuzz_bin ${CMAKE_BINARY_DIR}/tests/myo_fuzz)
  add_custom_command(
    OUTPUT ${_fuzz_bin}
    COMMAND ${TONUS_CLANGXX} -std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined
            -I${PROJECT_SOURCE_DIR}/common ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_myo.cpp
            ${CMAKE_CURRENT_SOURCE_DIR}/gatt.cpp ${CMAKE_CURRENT_SOURCE_DIR}/bgapi.cpp
            ${CMAKE_CURRENT_SOURCE_DIR}/stamps.cpp -o ${_fuzz_bin}
    DEPENDS fuzz_myo.cpp gatt.cpp bgapi.cpp stamps.cpp gatt.hpp bgapi.hpp stamps.hpp
    COMMENT "libFuzzer target myo_fuzz (clang)")
  add_custom_target(myo_fuzz ALL DEPENDS ${_fuzz_bin})
  add_test(NAME myo_fuzz_bgapi_gatt COMMAND ${_fuzz_bin} -runs=20000 -seed=1 -max_len=512)
  set_tests_properties(myo_fuzz_bgapi_gatt PROPERTIES LABELS unit TIMEOUT 120)
else()
  message(STATUS "clang++ not found: no myo_fuzz target")
endif()
