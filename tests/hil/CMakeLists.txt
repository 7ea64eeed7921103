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
foreach(case lockstep inject faults realtime)
  add_test(NAME hil.${case}
           COMMAND /usr/bin/python3 ${HIL_TEST} ${case} ${HIL_ARGS} --work ${CMAKE_CURRENT_BINARY_DIR}/${case})
  set_tests_properties(hil.${case} PROPERTIES LABELS "hil" TIMEOUT 420 SKIP_RETURN_CODE 77)
endforeach()
