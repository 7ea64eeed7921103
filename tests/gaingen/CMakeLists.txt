# Tests of the gain-table generator (tools/gaingen).

# Riccati recursions on LTI systems: no robot model needed.
add_executable(repetita-test-gaingen-riccati test_riccati_lti.cpp)
target_link_libraries(repetita-test-gaingen-riccati PRIVATE repetita_gaingen repetita_catch_main)
repetita_warnings(repetita-test-gaingen-riccati)
catch_discover_tests(repetita-test-gaingen-riccati)

# A small table generated at build time, compiled into the test and compared with the
# in-memory generation.
repetita_add_gain_table(NAME gaingen_small CONFIG ${CMAKE_CURRENT_SOURCE_DIR}/data/small.toml)

find_package(ZLIB REQUIRED)
add_executable(repetita-test-gaingen test_table.cpp test_bad_input.cpp test_stability.cpp test_trajectory_kinds.cpp)
target_link_libraries(repetita-test-gaingen PRIVATE
  repetita_gaingen repetita::table::gaingen_small repetita::table::paper_95 repetita::table::paper_70
  repetita_catch_main ZLIB::ZLIB)
target_compile_definitions(repetita-test-gaingen PRIVATE
  REPETITA_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  REPETITA_GAINS_DIR="${PROJECT_SOURCE_DIR}/gains"
  REPETITA_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}"
  REPETITA_GAINGEN_EXE="$<TARGET_FILE:repetita-gaingen>")
add_dependencies(repetita-test-gaingen repetita-gaingen)
# Same optimisation as the generator library (tools/gaingen/CMakeLists.txt): otherwise
# the linker may pick this TU's -O0 copies of the Eigen templates both share, and the
# paper-size generations take a minute each under ASan.
if(REPETITA_GAINGEN_OPTIMIZE)
  target_compile_options(repetita-test-gaingen PRIVATE $<$<CONFIG:Debug>:-O2>)
endif()
repetita_warnings(repetita-test-gaingen)
catch_discover_tests(repetita-test-gaingen)
