# CAN codec, DBC and SocketCAN transport tests.
# repetita-dbcgen lives in tools/dbc; it is built from here so the tools/ list stays
# untouched by the CAN work.
add_subdirectory(${PROJECT_SOURCE_DIR}/tools/dbc ${CMAKE_BINARY_DIR}/tools/dbc)

add_executable(test_can_codec test_codec.cpp test_codec_fd.cpp)
target_link_libraries(test_can_codec PRIVATE repetita_can_codec repetita_catch_main)
# (the bus-load and EMCY tables of docs/protocol.md are checked against the codec)
target_compile_definitions(test_can_codec PRIVATE REPETITA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
repetita_warnings(test_can_codec)
catch_discover_tests(test_can_codec TEST_PREFIX "can.codec." PROPERTIES LABELS "unit;can")

# The committed DBC must be exactly what the signal table generates.
add_test(NAME can.dbc_matches_table
         COMMAND repetita-dbcgen --check ${PROJECT_SOURCE_DIR}/docs/repetita.dbc)
set_tests_properties(can.dbc_matches_table PROPERTIES LABELS "unit;can")

# An independent DBC reader (Debian's python3-canmatrix) decodes the codec's bytes to the
# codec's values and encodes the values back to the same bytes.
add_executable(can_vectors can_vectors.cpp)
# (repetita_socketcan for candump_line() only: --fd --candump writes a candump log)
target_link_libraries(can_vectors PRIVATE repetita_can_codec repetita_socketcan)
repetita_warnings(can_vectors)
add_test(NAME can.dbc_canmatrix
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/dbc_canmatrix.py
                 ${PROJECT_SOURCE_DIR}/docs/repetita.dbc $<TARGET_FILE:can_vectors>)
set_tests_properties(can.dbc_canmatrix PROPERTIES LABELS "unit;can")

# The CAN FD bus (6 drives, the PUMA): its DBC from the same tables (docs/repetita-fd.dbc),
# read by canmatrix (every message StandardCAN_FD), and a candump log of its FD frames
# (`ID##1...`) read by python-can, sent over its fd=True virtual bus and decoded.
add_test(NAME can.dbc_fd_matches_table
         COMMAND repetita-dbcgen --bus fd --joints 6 --check ${PROJECT_SOURCE_DIR}/docs/repetita-fd.dbc)
add_test(NAME can.dbc_fd_canmatrix
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/dbc_canmatrix.py --fd
                 ${PROJECT_SOURCE_DIR}/docs/repetita-fd.dbc $<TARGET_FILE:can_vectors>)
add_test(NAME can.candump_fd_python_can
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/candump_fd_python_can.py
                 ${PROJECT_SOURCE_DIR}/docs/repetita-fd.dbc $<TARGET_FILE:can_vectors>)
set_tests_properties(can.dbc_fd_matches_table can.dbc_fd_canmatrix can.candump_fd_python_can
                     PROPERTIES LABELS "unit;can")

# tools/with-vcan: the command's exit status comes back, with vcan0 up. Like every test
# that boots a guest, one at a time (RESOURCE_LOCK): a second guest booting on a 2-core
# machine stalls the first one's bus.
set(WITH_VCAN ${PROJECT_SOURCE_DIR}/tools/with-vcan)
add_test(NAME can.with_vcan_status
         COMMAND sh -c "\"$0\" --timeout 120 sh -c 'ip link show vcan0 && ip link show vcan1 && exit 7'; s=$?; echo with-vcan exit status $s; test $s -eq 7"
                 ${WITH_VCAN})
set_tests_properties(can.with_vcan_status PROPERTIES LABELS "hil;can" RESOURCE_LOCK repetita_uml_guest
                     TIMEOUT 150
                     PASS_REGULAR_EXPRESSION "vcan1:.*with-vcan exit status 7")
# --timeout kills the whole instance (no process of it is left) and reports 124. The
# checks wait up to 20 s / 30 s for the guest to be gone: under CI load it takes longer
# than a fixed second.
add_test(NAME can.with_vcan_timeout
         COMMAND sh -c "\"$0\" --timeout 12 sleep 100 & p=$!; wait $p; s=$?; i=0; while [ $i -lt 200 ] && ps -eo args | grep -q \"[u]mid=wv$p-\"; do sleep 0.1; i=$((i+1)); done; n=$(ps -eo args | grep -c \"[u]mid=wv$p-\"); echo with-vcan exit status $s, $n processes left; test $s -eq 124 && test $n -eq 0"
                 ${WITH_VCAN})
set_tests_properties(can.with_vcan_timeout PROPERTIES LABELS "hil;can" RESOURCE_LOCK repetita_uml_guest
                     TIMEOUT 60
                     PASS_REGULAR_EXPRESSION "with-vcan exit status 124, 0 processes left")
# kill -9 of with-vcan (no trap can run): its watchdog ends the guest and removes the
# temporaries (issue 16, item 11). The guest is found by its umid (wv<with-vcan pid>-).
add_test(NAME can.with_vcan_kill9
         COMMAND sh -c "t=$(mktemp -d); TMPDIR=$t \"$0\" --timeout 120 sleep 100 & p=$!; i=0; while [ $i -lt 600 ] && ! ps -eo args | grep -q \"[u]mid=wv$p-\"; do sleep 0.1; i=$((i+1)); done; sleep 2; b=$(ps -eo args | grep -c \"[u]mid=wv$p-\"); kill -KILL $p; i=0; while [ $i -lt 300 ] && { ps -eo args | grep -q \"[u]mid=wv$p-\" || [ -n \"$(ls -A $t)\" ]; }; do sleep 0.1; i=$((i+1)); done; n=$(ps -eo args | grep -c \"[u]mid=wv$p-\"); f=$(ls -A $t | wc -l); rmdir $t; echo with-vcan killed: $b guest processes before, $n processes left, $f temporaries left; test $b -gt 0 && test $n -eq 0 && test $f -eq 0"
                 ${WITH_VCAN})
set_tests_properties(can.with_vcan_kill9 PROPERTIES LABELS "hil;can" RESOURCE_LOCK repetita_uml_guest
                     TIMEOUT 90
                     PASS_REGULAR_EXPRESSION "with-vcan killed: [1-9][0-9]* guest processes before, 0 processes left, 0 temporaries left")

# The guest on one host CPU: WITH_VCAN_CPU=0 puts every process of the instance (found by
# its umid) on CPU 0; a CPU the process may not use is refused (125, naming the variable).
add_test(NAME can.with_vcan_cpu
         COMMAND sh -c "WITH_VCAN_CPU=99999 WITH_VCAN_MODE=uml \"$0\" true 2>&1; echo bad cpu: exit status $?; WITH_VCAN_CPU=0 WITH_VCAN_MODE=uml \"$0\" --timeout 60 sleep 6 & p=$!; i=0; while [ $i -lt 300 ] && ! ps -eo args | grep -q \"[u]mid=wv$p-\"; do sleep 0.1; i=$((i+1)); done; sleep 1; a=$(for q in $(pgrep -f \"umid=wv$p-\"); do taskset -pc $q; done | sed 's/.*: //' | sort -u | paste -sd, -); wait $p; echo guest processes on CPUs [$a], exit status $?"
                 ${WITH_VCAN})
set_tests_properties(can.with_vcan_cpu PROPERTIES LABELS "hil;can" RESOURCE_LOCK repetita_uml_guest
                     TIMEOUT 90
                     PASS_REGULAR_EXPRESSION "WITH_VCAN_CPU: expected .*got '99999'.*bad cpu: exit status 125.*guest processes on CPUs \\[0\\], exit status 0")

# SocketCAN transport over a real vcan0, through tools/with-vcan (UML here).
# ASan cannot run inside User-Mode Linux (its shadow memory does not fit in the guest's
# address space), so sanitizer builds make this binary with UBSan only, from sources,
# and it still runs in UML.
if(REPETITA_SANITIZE)
  add_executable(test_can_transport test_transport.cpp ${PROJECT_SOURCE_DIR}/hal/can/src/socketcan.cpp
                                    ${PROJECT_SOURCE_DIR}/hal/can/src/protocol.cpp
                                    ${PROJECT_SOURCE_DIR}/hal/can/src/protocol_fd.cpp
                                    ${PROJECT_SOURCE_DIR}/tests/catch_main.cpp)
  set_target_properties(test_can_transport PROPERTIES
    COMPILE_OPTIONS "-fsanitize=undefined;-fno-sanitize-recover=all;-fno-omit-frame-pointer"
    LINK_OPTIONS "-fsanitize=undefined")
  target_include_directories(test_can_transport PRIVATE ${PROJECT_SOURCE_DIR}/hal/can/include)
  target_link_libraries(test_can_transport PRIVATE repetita_hal_interfaces Catch2::Catch2)
else()
  add_executable(test_can_transport test_transport.cpp)
  target_link_libraries(test_can_transport PRIVATE repetita_socketcan repetita_can_codec repetita_catch_main)
endif()
repetita_warnings(test_can_transport)
add_test(NAME can.transport
         COMMAND ${WITH_VCAN} --timeout 240 $<TARGET_FILE:test_can_transport> --use-colour no)
# (classic and CAN FD cases in one guest; one UML guest at a time, as tests/hil does)
set_tests_properties(can.transport PROPERTIES LABELS "hil;can" TIMEOUT 270 SKIP_RETURN_CODE 77
                     RESOURCE_LOCK repetita_uml_guest)

# Benchmark (not a test): vcan0 round trip; run it through tools/with-vcan.
find_package(Threads REQUIRED)
add_executable(bench_can_roundtrip bench_can_roundtrip.cpp)
target_link_libraries(bench_can_roundtrip PRIVATE repetita_socketcan benchmark::benchmark Threads::Threads)
repetita_warnings(bench_can_roundtrip)

# Protocol resolution vs the paper's cases: SIL with exact values vs SIL with every
# value quantised by the codec (needs the plant and the generated tables).
if(TARGET repetita_table_paper_95 AND TARGET repetita_table_paper_70 AND TARGET repetita_plant)
  add_executable(test_can_quantisation test_quantisation.cpp)
  target_link_libraries(test_can_quantisation PRIVATE repetita_can_codec repetita_firmware_every_count
    repetita_table_paper_95 repetita_table_paper_70 repetita_plant repetita_scenario repetita_catch_main)
  target_compile_definitions(test_can_quantisation PRIVATE REPETITA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  repetita_warnings(test_can_quantisation)
  catch_discover_tests(test_can_quantisation TEST_PREFIX "can.quantisation." PROPERTIES LABELS "sil;can")
endif()
