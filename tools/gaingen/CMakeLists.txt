# Gain-table generator: library (used by the CLI, the tests and the SIL runner), CLI,
# benchmark. Host only, double precision.
# The controller-config loader is a library of its own: the TOML fuzzer and the config
# tests need it without the generator's template-heavy numerics.
add_library(repetita_gaingen_config src/config.cpp)
target_include_directories(repetita_gaingen_config PUBLIC include)
target_link_libraries(repetita_gaingen_config
  PUBLIC repetita::model repetita_trajectory repetita_firmware_headers Eigen3::Eigen
  PRIVATE repetita_can_codec)  # the [bus] kind check: the codec's bus-load counters
repetita_warnings(repetita_gaingen_config)

add_library(repetita_gaingen
  src/riccati.cpp
  src/generate.cpp
  src/emit.cpp
  src/stability.cpp
)
add_library(repetita::gaingen ALIAS repetita_gaingen)
find_package(ZLIB REQUIRED)  # the table's CRC-32 (data_crc32), table-driven
find_package(Threads REQUIRED)  # emit and the loop check use the second core
target_link_libraries(repetita_gaingen
  PUBLIC repetita_gaingen_config
  PRIVATE repetita_firmware repetita_firmware_testing nlohmann_json::nlohmann_json
          ZLIB::ZLIB Threads::Threads)
repetita_warnings(repetita_gaingen)
# The generator is a build tool that runs at every table rebuild: compile it optimised
# even in Debug (sanitizers stay on), as LLVM does with its tablegen. -O0 Eigen makes the
# 20000-step paper table take ~1 min under ASan instead of a second.
option(REPETITA_GAINGEN_OPTIMIZE "Compile the gain generator with -O2 in Debug builds too" ON)
if(REPETITA_GAINGEN_OPTIMIZE)
  target_compile_options(repetita_gaingen PRIVATE $<$<CONFIG:Debug>:-O2>)
endif()

add_executable(repetita-gaingen src/main.cpp)
target_link_libraries(repetita-gaingen PRIVATE repetita_gaingen repetita_cli)
repetita_warnings(repetita-gaingen)

add_executable(repetita-bench-gaingen bench/bench_gaingen.cpp)
target_link_libraries(repetita-bench-gaingen PRIVATE repetita_gaingen benchmark::benchmark_main)
target_compile_definitions(repetita-bench-gaingen PRIVATE
  REPETITA_GAINS_DIR="${PROJECT_SOURCE_DIR}/gains")
repetita_warnings(repetita-bench-gaingen)
