# Benchmarks (Google Benchmark). Timing lives here, never in unit tests.

# ns per Controller::tick() on the host, full-size synthetic table (N = 20000, stride 20).
add_executable(repetita-bench-firmware bench_firmware.cpp)
target_link_libraries(repetita-bench-firmware PRIVATE repetita_firmware repetita_firmware_testing
  benchmark::benchmark_main)
repetita_warnings(repetita-bench-firmware)
