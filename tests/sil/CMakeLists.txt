# SIL: the paper's cases end to end (firmware core + true plant), scenario loader, the
# user-written trajectories (issue 14).
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tmp)
add_executable(test_sil test_paper_cases.cpp test_realistic_cases.cpp test_scenario.cpp test_trajectory_cases.cpp)
target_link_libraries(test_sil PRIVATE repetita_sil repetita_robot_sim repetita_table_registry repetita_catch_main)
target_compile_definitions(test_sil PRIVATE
  REPETITA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  REPETITA_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}/tmp")
target_compile_options(test_sil PRIVATE ${REPETITA_DEBUG_O1})
repetita_warnings(test_sil)
catch_discover_tests(test_sil)

# The voltage sequence of every scenario in gains/, against fingerprints recorded
# before the joint-count template (issue 12). Release only: 26 runs of 40 s each take
# ~25 s optimised and minutes under ASan; the fingerprint is of the optimised build.
if(NOT REPETITA_SANITIZE)
  add_executable(test_voltage_fixture test_voltage_fixture.cpp)
  target_link_libraries(test_voltage_fixture PRIVATE repetita_sil repetita_catch_main)
  target_compile_definitions(test_voltage_fixture PRIVATE REPETITA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  repetita_warnings(test_voltage_fixture)
  catch_discover_tests(test_voltage_fixture)
  # The PUMA 560 cases (issue 13): 6 joints, 50 RK4 sub-steps of a general chain per
  # period, ~15 s optimised; under ASan they would add minutes to CI for no new coverage
  # (the chain and plant code paths run under ASan in the model tests).
  add_executable(test_sil_puma test_puma_cases.cpp)
  target_link_libraries(test_sil_puma PRIVATE repetita_sil repetita_catch_main)
  target_compile_definitions(test_sil_puma PRIVATE REPETITA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  repetita_warnings(test_sil_puma)
  catch_discover_tests(test_sil_puma)
endif()

# tools/sil-diff, the before/after check of a change of numerics (issue 17).
add_test(NAME sil.diff_tool COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/sil_diff_test.py)
