# tests for firmware: the controller core, its loop glue, and the no-heap proofs.

add_executable(test_firmware test_controller.cpp test_loop.cpp test_variants.cpp)
target_link_libraries(test_firmware PRIVATE repetita_firmware_every_count repetita_firmware_testing
  repetita_catch_main)
# Same Eigen malloc policy as the core itself (the core's definitions are PRIVATE).
target_compile_definitions(test_firmware PRIVATE EIGEN_NO_MALLOC)
repetita_warnings(test_firmware)
catch_discover_tests(test_firmware)

# The gain-table fuzz harness needs only the core: its seeds and regressions (and built
# inputs of every joint count) replayed against the firmware alone, so the replay runs,
# and runs under ASan, independently of the host libraries the other harnesses link
# (tests/fuzz/replay_test.cpp replays the same files with every harness).
add_executable(test_firmware_fuzz_table_replay fuzz_table_replay.cpp ${PROJECT_SOURCE_DIR}/tests/fuzz/replay_support.cpp
  ${PROJECT_SOURCE_DIR}/tests/fuzz/harness_table.cpp)
target_include_directories(test_firmware_fuzz_table_replay PRIVATE ${PROJECT_SOURCE_DIR}/tests/fuzz)
target_link_libraries(test_firmware_fuzz_table_replay PRIVATE repetita_firmware_every_count
  repetita_firmware_testing repetita_catch_main)
target_compile_definitions(test_firmware_fuzz_table_replay PRIVATE
  REPETITA_FUZZ_DIR="${PROJECT_SOURCE_DIR}/tests/fuzz")
repetita_warnings(test_firmware_fuzz_table_replay)
catch_discover_tests(test_firmware_fuzz_table_replay)

# --- No heap, proof 1 (run time): the core compiled again with EIGEN_RUNTIME_NO_MALLOC
# and live asserts (NDEBUG removed even in Release), tick() run with
# set_is_malloc_allowed(false), and every malloc/new counted through --wrap.
# Not built under sanitizers: ASan intercepts malloc itself, the counting wrap then lies
# (and the seven extra copies of the core would only cost build time).
if(NOT REPETITA_SANITIZE)
  add_executable(test_firmware_no_malloc test_no_malloc.cpp ${REPETITA_FIRMWARE_SOURCES})
  target_link_libraries(test_firmware_no_malloc PRIVATE repetita_firmware_headers
    repetita_hal_interfaces repetita_firmware_testing repetita_catch_main Eigen3::Eigen)
  target_compile_definitions(test_firmware_no_malloc PRIVATE EIGEN_RUNTIME_NO_MALLOC
    EIGEN_DONT_VECTORIZE)
  target_compile_options(test_firmware_no_malloc PRIVATE -UNDEBUG -ffp-contract=off)
  target_link_options(test_firmware_no_malloc PRIVATE
    -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc)
  repetita_warnings(test_firmware_no_malloc)
  catch_discover_tests(test_firmware_no_malloc)
endif()

# --- No heap, proof 2 (link time): every allocation entry point is wrapped and no
# __wrap_ symbol exists, so a reference to any of them from the core is an undefined
# symbol and the link fails. Built in ALL: adding `new` to the firmware breaks the build.
set(REPETITA_HEAP_SYMBOLS malloc free calloc realloc aligned_alloc posix_memalign memalign
  _Znwm _Znam _ZnwmRKSt9nothrow_t _ZnamRKSt9nothrow_t _ZnwmSt11align_val_t
  _ZnamSt11align_val_t _ZdlPv _ZdaPv _ZdlPvm _ZdaPvm _ZdlPvSt11align_val_t
  _ZdaPvSt11align_val_t __cxa_allocate_exception __cxa_throw)
set(guard_wraps "")
foreach(sym IN LISTS REPETITA_HEAP_SYMBOLS)
  list(APPEND guard_wraps "-Wl,--wrap=${sym}")
endforeach()

add_executable(firmware_link_guard link_guard_main.cpp)
target_link_libraries(firmware_link_guard PRIVATE repetita_firmware_every_count)
target_compile_options(firmware_link_guard PRIVATE -fno-exceptions -fno-rtti)
target_link_options(firmware_link_guard PRIVATE ${guard_wraps})
repetita_warnings(firmware_link_guard)
if(NOT REPETITA_SANITIZE)  # the sanitizer runtime links its own allocator
  add_test(NAME fw_link_guard_runs COMMAND firmware_link_guard)
endif()

# The canary: a heap-using TU linked the same way must fail to link.
add_executable(firmware_heap_canary EXCLUDE_FROM_ALL heap_canary.cpp)
target_link_libraries(firmware_heap_canary PRIVATE repetita_firmware_every_count)
target_compile_options(firmware_heap_canary PRIVATE -fno-exceptions -fno-rtti)
target_link_options(firmware_heap_canary PRIVATE ${guard_wraps})
add_test(NAME fw_link_guard_rejects_heap
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DTARGET=firmware_heap_canary
          -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_link_failure.cmake)

# --- No heap, proof 3 (symbols): the core's objects reference no allocator, no
# exception machinery.
set(firmware_library_files "")
foreach(lib IN LISTS REPETITA_FIRMWARE_LIBRARIES)
  list(APPEND firmware_library_files $<TARGET_FILE:${lib}>)
endforeach()
add_test(NAME fw_no_heap_symbols
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} "-DLIBS=${firmware_library_files}"
          "-DSYMBOLS=${REPETITA_HEAP_SYMBOLS}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_no_heap_symbols.cmake)

# With the generated paper table (gains/ is configured before tests/): the generator's
# and the core's conventions agree on the table's own linearised plant.
if(TARGET repetita_table_paper_95)
  add_executable(test_firmware_paper_table test_paper_table.cpp)
  target_link_libraries(test_firmware_paper_table PRIVATE repetita_firmware_every_count
    repetita_table_paper_95 repetita_catch_main)
  repetita_warnings(test_firmware_paper_table)
  catch_discover_tests(test_firmware_paper_table)
endif()

# The law's in-place table products against Eigen's, compiled as the core is (its private
# headers, EIGEN_DONT_VECTORIZE, -ffp-contract=off): the summation order the commands'
# bits rest on.
add_executable(test_firmware_products test_products.cpp)
target_include_directories(test_firmware_products PRIVATE ${REPETITA_FIRMWARE_PRIVATE_INCLUDE})
target_link_libraries(test_firmware_products PRIVATE repetita_firmware_headers repetita_firmware_testing Eigen3::Eigen
  repetita_catch_main)
target_compile_definitions(test_firmware_products PRIVATE EIGEN_DONT_VECTORIZE)
target_compile_options(test_firmware_products PRIVATE -ffp-contract=off)
repetita_warnings(test_firmware_products)
catch_discover_tests(test_firmware_products)
