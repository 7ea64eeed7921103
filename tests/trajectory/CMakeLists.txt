# The desired-trajectory library (host_sim/trajectory): every kind against an
# independent evaluation, the wrap and knot continuity, feasibility, bad input.
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tmp)
add_executable(repetita-test-trajectory test_trajectory.cpp)
target_link_libraries(repetita-test-trajectory PRIVATE repetita_trajectory repetita_catch_main)
target_compile_definitions(repetita-test-trajectory PRIVATE
  REPETITA_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp"
  REPETITA_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
repetita_warnings(repetita-test-trajectory)
catch_discover_tests(repetita-test-trajectory TEST_PREFIX "trajectory:")
