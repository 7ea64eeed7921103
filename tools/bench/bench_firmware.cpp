// ns per Controller::tick() on the host (issue 4, item 8). The table is a synthetic
// full-size one (N = 20000 steps = 20 s at 1 kHz, random finite values) stored at
// stride 20 (interpolated ticks, the MCU-sized layout) and at stride 1 (no
// interpolation). The measurement changes every tick so nothing is hoisted.
#include <benchmark/benchmark.h>

#include <cstdint>

#include "repetita/firmware/controller.hpp"
#include "repetita/firmware/testing/synthetic_table.hpp"

namespace {

using namespace repetita::fw;

void tick_loop(benchmark::State& state, std::uint32_t stride, bool tdc) {
  const auto table = testing::make_random_table(20000u, stride, 1234u);
  Controller c;
  Settings s;
  s.tdc_enabled = tdc;
  if (c.init(table.view(), s) != TableError::kOk) {
    state.SkipWithError("synthetic table rejected");
    return;
  }
  Measurement m{};
  std::uint64_t t_ns = 0;
  std::uint32_t k = 0;
  for (auto _ : state) {
    const TableStep& ref = table.steps[(k % 20000u) / stride];
    const float wiggle = 1e-5f * static_cast<float>(k & 15u);
    for (int j = 0; j < kJoints; ++j) {
      m.q_rad[j] = ref.q_d_rad[j] + wiggle;
      m.qd_radps[j] = ref.qd_d_radps[j] - wiggle;
    }
    m.timestamp_ns = (t_ns += 1000000u);
    const Command cmd = c.tick(m, 1e-3f);
    benchmark::DoNotOptimize(cmd);
    ++k;
  }
  if (!c.ok()) state.SkipWithError("controller faulted during the benchmark");
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

void BM_Tick_Stride20(benchmark::State& st) { tick_loop(st, 20u, true); }
void BM_Tick_Stride1(benchmark::State& st) { tick_loop(st, 1u, true); }
void BM_Tick_Stride20_NoTdc(benchmark::State& st) { tick_loop(st, 20u, false); }

void BM_Init_Stride20(benchmark::State& state) {  // header + CRC + finiteness of 1000 steps
  const auto table = testing::make_random_table(20000u, 20u, 1234u);
  for (auto _ : state) {
    Controller c;
    benchmark::DoNotOptimize(c.init(table.view()));
  }
}

}  // namespace

BENCHMARK(BM_Tick_Stride20);
BENCHMARK(BM_Tick_Stride1);
BENCHMARK(BM_Tick_Stride20_NoTdc);
BENCHMARK(BM_Init_Stride20)->Unit(benchmark::kMicrosecond);
