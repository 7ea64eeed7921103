# Configuration errors (issue 7, item 6): a mutation generator over every key of every
# shipped TOML (in-process, all loaders) and a sample through the CLIs (exit 2).
add_executable(test_config_mutations test_config_mutations.cpp)
target_link_libraries(test_config_mutations PRIVATE repetita_gaingen_config repetita_scenario repetita::model
  repetita_catch_main)
target_compile_definitions(test_config_mutations PRIVATE
  REPETITA_GAINS_DIR="${PROJECT_SOURCE_DIR}/gains"
  REPETITA_MODEL_CLI="$<TARGET_FILE:repetita-model>"
  REPETITA_GAINGEN_CLI="$<TARGET_FILE:repetita-gaingen>"
  REPETITA_SIL_CLI="$<TARGET_FILE:repetita-sil>")
add_dependencies(test_config_mutations repetita-model repetita-gaingen repetita-sil)
repetita_warnings(test_config_mutations)
catch_discover_tests(test_config_mutations)
