# PIL test (label `pil`), included from firmware/mcu/CMakeLists.txt in the cross build
# (tests/ itself is not built when cross-compiling). Needs REPETITA_PIL_TOOL (host
# repetita-pil) and the target table library repetita_table_paper_95.
#
#   pil.record          the measurements of a whole 40 s sim2 SIL run (repetita-sil
#                       --measurements), or REPETITA_PIL_RECORDING
#   pil.pack            recording -> binary replay input (float32, both sides read it)
#   pil.host_replay     host firmware build -> host.txt
#   pil.target_replay   the image in QEMU (-icount) -> target.txt, with SysTick counts
#   pil.bit_identical   host.txt == target.txt, bit for bit
#   pil.cost            instructions per tick(): min/median/max, fails over the budget
#   pil.detects_difference  a 1-ulp input change at one tick must make compare fail
#   pil.bad_recording, pil.bad_input_image   bad input -> exit 2 with a clear message
set(REPETITA_PIL_RECORDING "" CACHE FILEPATH
  "Measurement recording to replay (CSV: t_s, q0..q2, qd0..qd2); empty: record sim2 in SIL")
set(REPETITA_PIL_MAX_INSNS 5000 CACHE STRING "pil.cost fails if a tick() takes more instructions")
# 2^5 ns per instruction: SysTick (168 MHz) then counts 5.376 per instruction, so counts
# resolve single instructions (at shift=0 one count is ~6 instructions).
set(REPETITA_PIL_ICOUNT_SHIFT 5)

repetita_mcu_image(mcu_pil ${PROJECT_SOURCE_DIR}/tests/pil/pil_main.cpp)
target_include_directories(mcu_pil PRIVATE ${PROJECT_SOURCE_DIR}/tools/pil/include)
target_link_libraries(mcu_pil PRIVATE repetita_firmware repetita_table_paper_95)

set(dir ${CMAKE_BINARY_DIR}/pil)
file(MAKE_DIRECTORY ${dir})
if(REPETITA_PIL_RECORDING)
  set(recording ${REPETITA_PIL_RECORDING})
  add_test(NAME pil.record COMMAND ${CMAKE_COMMAND} -E sha256sum ${recording})  # must exist
else()
  # What the controller read in a whole 40 s sim2 run (true plant, TDC on, paper_95):
  # the same table and firmware source the image runs.
  set(recording ${dir}/recording.csv)
  add_test(NAME pil.record
    COMMAND ${REPETITA_PIL_SIL_TOOL} --scenario ${PROJECT_SOURCE_DIR}/gains/sim2.toml --out ${dir}/sim2-sil
            --no-plots --measurements ${recording})
endif()
set_tests_properties(pil.record PROPERTIES FIXTURES_SETUP pil_recording)
add_test(NAME pil.pack COMMAND ${REPETITA_PIL_TOOL} pack --csv ${recording} --out ${dir}/input.bin)
set_tests_properties(pil.pack PROPERTIES FIXTURES_REQUIRED pil_recording FIXTURES_SETUP pil_input)

add_test(NAME pil.host_replay COMMAND ${REPETITA_PIL_TOOL} replay --in ${dir}/input.bin --out ${dir}/host.txt)
set_tests_properties(pil.host_replay PROPERTIES FIXTURES_REQUIRED pil_input FIXTURES_SETUP pil_host)

add_test(NAME pil.target_replay COMMAND mcu_pil
  -icount shift=${REPETITA_PIL_ICOUNT_SHIFT},align=off,sleep=off
  -append "${dir}/input.bin ${dir}/target.txt ${REPETITA_PIL_ICOUNT_SHIFT}")
set_tests_properties(pil.target_replay PROPERTIES FIXTURES_REQUIRED pil_input FIXTURES_SETUP pil_target
  PASS_REGULAR_EXPRESSION "pil: [0-9]+ ticks replayed")

add_test(NAME pil.bit_identical COMMAND ${REPETITA_PIL_TOOL} compare ${dir}/host.txt ${dir}/target.txt)
set_tests_properties(pil.bit_identical PROPERTIES FIXTURES_REQUIRED "pil_host;pil_target")

# The budget is for optimised code; a Debug image (-O0, live Eigen asserts) takes ~77 000
# instructions per tick, so there the figures are only reported.
add_test(NAME pil.cost COMMAND ${REPETITA_PIL_TOOL} cost ${dir}/target.txt
  --max-insns $<IF:$<CONFIG:Debug>,1e9,${REPETITA_PIL_MAX_INSNS}> --json ${dir}/cost.json)
set_tests_properties(pil.cost PROPERTIES FIXTURES_REQUIRED pil_target)

# The comparison must be able to fail: one ulp on one input changes the commands.
add_test(NAME pil.perturbed_replay COMMAND ${REPETITA_PIL_TOOL} replay --in ${dir}/input.bin
  --out ${dir}/host-perturbed.txt --perturb-tick 20000)
set_tests_properties(pil.perturbed_replay PROPERTIES FIXTURES_REQUIRED pil_input FIXTURES_SETUP pil_perturbed)
add_test(NAME pil.detects_difference COMMAND ${CMAKE_COMMAND}
  "-DCOMMAND=${REPETITA_PIL_TOOL}|compare|${dir}/host-perturbed.txt|${dir}/target.txt"
  -DEXPECT_STATUS=1 "-DEXPECT_OUTPUT=differ; first at tick 20000"
  -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/expect-run.cmake)
set_tests_properties(pil.detects_difference PROPERTIES FIXTURES_REQUIRED "pil_perturbed;pil_target")

# Bad input: one line naming the file (and line) and what was expected, exit 2.
file(WRITE ${dir}/bad-recording.csv "t_s,q0_rad,q1_rad,q2_rad,qd0_radps,qd1_radps,qd2_radps\n0,1,1,1,0,0,0\n0.001,1,1,x,0,0,0\n")
add_test(NAME pil.bad_recording COMMAND ${CMAKE_COMMAND}
  "-DCOMMAND=${REPETITA_PIL_TOOL}|pack|--csv|${dir}/bad-recording.csv|--out|${dir}/bad-input.bin"
  -DEXPECT_STATUS=2 "-DEXPECT_OUTPUT=bad-recording.csv:3: expected 7 finite numbers"
  -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/expect-run.cmake)
set(cmd ${CMAKE_CROSSCOMPILING_EMULATOR} $<TARGET_FILE:mcu_pil> -append "${dir}/bad-recording.csv ${dir}/unused.txt")
list(JOIN cmd "|" cmd)
add_test(NAME pil.bad_input_image COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${cmd}" -DEXPECT_STATUS=2
  "-DEXPECT_OUTPUT=pil: expected a repetita-pil input" -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/expect-run.cmake)

get_property(_pil_tests DIRECTORY PROPERTY TESTS)
foreach(t IN LISTS _pil_tests)
  if(t MATCHES "^pil\\.")
    set_tests_properties(${t} PROPERTIES LABELS pil TIMEOUT 300)
  endif()
endforeach()
