# SIL: the paper's cases end to end (firmware core + true plant), scenario loader.
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tmp)
add_executable(test_sil test_paper_cases.cpp test_realistic_cases.cpp test_scenario.cpp)
target_link_libraries(test_sil PRIVATE repetita_sil repetita_catch_main)
target_compile_definitions(test_sil PRIVATE
  REPETITA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  REPETITA_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}/tmp")
target_compile_options(test_sil PRIVATE ${REPETITA_DEBUG_O1})
repetita_warnings(test_sil)
catch_discover_tests(test_sil)
