# Benchmarks (Google Benchmark). Timing lives here, never in unit tests.

# ns per Controller::tick() on the host, full-size synthetic table (N = 20000, stride 20).
add_executable(repetita-bench-firmware bench_firmware.cpp)
target_link_libraries(repetita-bench-firmware PRIVATE repetita_firmware_every_count repetita_firmware_testing
  benchmark::benchmark_main)
repetita_warnings(repetita-bench-firmware)
# When the generated paper table exists (gains/, configured after tools/), also time a
# tick on it; TARGET_EXISTS is evaluated at generate time, so the order does not matter.
set(have_paper "$<TARGET_EXISTS:repetita_table_paper_95>")
target_link_libraries(repetita-bench-firmware PRIVATE
  "$<${have_paper}:repetita_table_paper_95>" "$<${have_paper}:repetita_table_real_95>"
  "$<${have_paper}:repetita_table_real_95_delay>")
target_compile_definitions(repetita-bench-firmware PRIVATE
  "$<${have_paper}:REPETITA_BENCH_HAVE_PAPER_95>")

# SIL speed: simulated seconds per second for the 40 s sim2 case.
add_executable(repetita-bench-sil bench_sil.cpp)
target_link_libraries(repetita-bench-sil PRIVATE repetita_sil benchmark::benchmark_main)
target_compile_definitions(repetita-bench-sil PRIVATE REPETITA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
repetita_warnings(repetita-bench-sil)
