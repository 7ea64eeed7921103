# Tests of the gain-table generator (tools/gaingen).

# Riccati recursions on LTI systems: no robot model needed.
add_executable(repetita-test-gaingen-riccati test_riccati_lti.cpp)
target_link_libraries(repetita-test-gaingen-riccati PRIVATE repetita_gaingen repetita_catch_main)
repetita_warnings(repetita-test-gaingen-riccati)
catch_discover_tests(repetita-test-gaingen-riccati)

