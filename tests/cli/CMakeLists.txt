# The tools as processes (issue 16, items 7, 9, 10, 11b, 12): numbers checked for range
# and finiteness, usage errors exit 2, exit statuses in --help, atomic outputs never onto
# an input, config paths that are not small regular files refused. Also the shared
# helpers of tools/cli (repetita/cli/cli.hpp) and the TOML loader's checks.
add_executable(test_cli test_cli.cpp)
target_link_libraries(test_cli PRIVATE repetita_cli repetita::model repetita_catch_main)
set(_cli_tools repetita-ctrl repetita-sim repetita-sil repetita-gaingen repetita-model repetita-fault-gateway
    repetita-pil repetita-dbcgen)
target_compile_definitions(test_cli PRIVATE
  REPETITA_GAINS_DIR="${PROJECT_SOURCE_DIR}/gains"
  REPETITA_GAINGEN_SMALL_CONFIG="${PROJECT_SOURCE_DIR}/tests/gaingen/data/small.toml"
  REPETITA_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}"
  REPETITA_CTRL_EXE="$<TARGET_FILE:repetita-ctrl>"
  REPETITA_SIM_EXE="$<TARGET_FILE:repetita-sim>"
  REPETITA_SIL_EXE="$<TARGET_FILE:repetita-sil>"
  REPETITA_GAINGEN_EXE="$<TARGET_FILE:repetita-gaingen>"
  REPETITA_MODEL_EXE="$<TARGET_FILE:repetita-model>"
  REPETITA_GATEWAY_EXE="$<TARGET_FILE:repetita-fault-gateway>"
  REPETITA_PIL_EXE="$<TARGET_FILE:repetita-pil>"
  REPETITA_DBCGEN_EXE="$<TARGET_FILE:repetita-dbcgen>")
add_dependencies(test_cli ${_cli_tools})
repetita_warnings(test_cli)
catch_discover_tests(test_cli TEST_PREFIX "cli." PROPERTIES LABELS "unit")
