# Plant-in-the-loop tests over vcan0: repetita-sim + repetita-ctrl through tools/hil,
# which runs them in ONE tools/with-vcan invocation (a User-Mode Linux guest on these
# machines). Skipped (77) only where neither CAN nor User-Mode Linux is available.
# AddressSanitizer binaries cannot run inside UML (as for can.transport), so sanitizer
# builds pass --native-only: they run where the host has CAN and skip elsewhere.
set(HIL_TEST ${CMAKE_CURRENT_SOURCE_DIR}/hil_test.py)
set(HIL_ARGS --build ${CMAKE_BINARY_DIR})
if(REPETITA_SANITIZE)
  list(APPEND HIL_ARGS --native-only)
endif()
foreach(case lockstep inject faults realtime realistic sigterm puma_fd)
  add_test(NAME hil.${case}
           COMMAND /usr/bin/python3 ${HIL_TEST} ${case} ${HIL_ARGS} --work ${CMAKE_CURRENT_BINARY_DIR}/${case})
  # One UML guest at a time: these runs are timing-sensitive (feedback timeouts) and a
  # second guest on a 2-core machine is what stalls the first.
  set_tests_properties(hil.${case} PROPERTIES LABELS "hil" TIMEOUT 420 SKIP_RETURN_CODE 77
                       RESOURCE_LOCK repetita_uml_guest)
endforeach()

# Fault injection on the bus (tools/faults/run --check): repetita-ctrl on vcan0,
# repetita-fault-gateway, repetita-sim on vcan1, a representative subset of the faults of
# docs/robustness.md with shorter runs, the same invariant checks I1-I3 as the full
# run (one code path), plus: every fault was exercised. One UML guest for all.
set(GATEWAY_FAULTS baseline loss-1% delay-2T duplicate babble error-frames ctrl-restart)
# (--out: a directory only this test writes; tools/faults/run marks it as its own)
set(GATEWAY_ARGS --check --build ${CMAKE_BINARY_DIR} --out ${CMAKE_CURRENT_BINARY_DIR}/gateway.out
    --duration 0.5 --timeout 300)
foreach(f ${GATEWAY_FAULTS})
  list(APPEND GATEWAY_ARGS --only ${f})
endforeach()
if(REPETITA_SANITIZE)
  list(APPEND GATEWAY_ARGS --native-only)
endif()
add_test(NAME hil.gateway COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/faults/run ${GATEWAY_ARGS})
set_tests_properties(hil.gateway PROPERTIES LABELS "hil" TIMEOUT 330 SKIP_RETURN_CODE 77
                     RESOURCE_LOCK repetita_uml_guest)

# The runners' --out (issue 16, item 6): a foreign non-empty directory or a file is refused
# before anything runs and nothing in it is touched. No bus needed (the refusal is first).
add_test(NAME hil.out_dir_refused
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/runner_out_test.py --build ${CMAKE_BINARY_DIR}
                 --work ${CMAKE_CURRENT_BINARY_DIR}/out_dir_refused)
set_tests_properties(hil.out_dir_refused PROPERTIES LABELS "unit" TIMEOUT 120)
# ... and their numeric options (item 7): NaN, infinities, out of range -> exit 2, one line.
add_test(NAME hil.runner_numbers
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/runner_out_test.py --numbers --build ${CMAKE_BINARY_DIR}
                 --work ${CMAKE_CURRENT_BINARY_DIR}/runner_numbers)
set_tests_properties(hil.runner_numbers PROPERTIES LABELS "unit" TIMEOUT 120)

# The same nodes without a bus (LoopbackBus): drive watchdog, stale/repeated frames,
# missing feedback -> 0 V, codec-loopback SIL vs plain SIL. Runs in every build.
add_executable(test_hil_nodes test_nodes.cpp)
target_link_libraries(test_hil_nodes PRIVATE repetita_robot_sim repetita_sil_codec repetita_ctrl_board
  repetita_firmware_every_count repetita_firmware_testing repetita_catch_main)
target_compile_definitions(test_hil_nodes PRIVATE REPETITA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  REPETITA_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}/tmp")
repetita_warnings(test_hil_nodes)
catch_discover_tests(test_hil_nodes TEST_PREFIX "hil_nodes." PROPERTIES LABELS "unit;sil")
