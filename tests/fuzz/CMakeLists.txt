# Fuzzing (issue 7, item 1). Harnesses (harness_*.cpp) are shared by:
#  - repetita-test-fuzz-replay (every build): replays the seed corpus and the
#    regression inputs through the harnesses, so fixed findings stay fixed;
#  - repetita-fuzz-<target> (REPETITA_FUZZ=ON, clang only): libFuzzer executables.
#    tools/fuzz configures that build (build/fuzz) and runs each target for a bounded
#    time. The whole build is then instrumented (CMAKE_CXX_FLAGS from tools/fuzz:
#    -fsanitize=fuzzer-no-link,address,undefined) so coverage reaches the libraries.
set(REPETITA_FUZZ_HARNESS_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/harness_can.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/harness_table.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/harness_toml.cpp)
add_library(repetita_fuzz_harness STATIC ${REPETITA_FUZZ_HARNESS_SOURCES})
target_link_libraries(repetita_fuzz_harness PUBLIC repetita_can_codec repetita_firmware_every_count
  repetita_gaingen_config repetita_scenario repetita::model)
target_compile_definitions(repetita_fuzz_harness PRIVATE
  REPETITA_GAINS_DIR="${PROJECT_SOURCE_DIR}/gains")
repetita_warnings(repetita_fuzz_harness)

add_executable(repetita-test-fuzz-replay replay_test.cpp replay_support.cpp)
target_link_libraries(repetita-test-fuzz-replay PRIVATE repetita_fuzz_harness repetita_catch_main)
target_compile_definitions(repetita-test-fuzz-replay PRIVATE
  REPETITA_FUZZ_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
repetita_warnings(repetita-test-fuzz-replay)
catch_discover_tests(repetita-test-fuzz-replay)

option(REPETITA_FUZZ "Build the libFuzzer targets (clang only; see tools/fuzz)" OFF)
if(REPETITA_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "REPETITA_FUZZ=ON needs clang (libFuzzer); got ${CMAKE_CXX_COMPILER_ID}")
  endif()
  set(REPETITA_FUZZ_TARGETS can gain_table robot controller scenario)
  foreach(t IN LISTS REPETITA_FUZZ_TARGETS)
    string(REPLACE "_" "-" exe "repetita-fuzz-${t}")
    add_executable(${exe} fuzz_entry.cpp finding_abort.cpp)
    target_link_libraries(${exe} PRIVATE repetita_fuzz_harness)
    target_compile_definitions(${exe} PRIVATE REPETITA_FUZZ_FN=fuzz_${t})
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
    repetita_warnings(${exe})
  endforeach()
endif()
