# Catch2 tests, one folder per area; every area links the shared Catch2 main.
add_library(repetita_catch_main STATIC catch_main.cpp)
target_link_libraries(repetita_catch_main PUBLIC Catch2::Catch2)
# Catch2's runner (one header of ~17 000 lines) took 50 s to compile in Release (-O3)
# and takes 17 s at -O0; how fast it runs is immaterial next to the tests, so it is
# compiled unoptimised in every build type.
target_compile_options(repetita_catch_main PRIVATE -O0)

add_subdirectory(model)
add_subdirectory(gaingen)
add_subdirectory(trajectory)
add_subdirectory(firmware)
add_subdirectory(can)
add_subdirectory(sil)
add_subdirectory(fuzz)    # corpus replay always; libFuzzer targets with REPETITA_FUZZ=ON
add_subdirectory(hil)
add_subdirectory(config)  # every key of every shipped TOML: removed / wrong -> exit 2
add_subdirectory(cli)     # the tools as processes: numbers, exit statuses, outputs, config paths

# Layers: every #include "repetita/<lib>/..." against the allowed-dependency table of
# cmake/CheckLayers.cmake (README.md, "Dependencies point one way").
add_test(NAME layers.includes
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayers.cmake)
set_tests_properties(layers.includes PROPERTIES LABELS "unit")
