// ns per Controller::tick() on the host (issue 4, item 8). The table is a synthetic
// full-size one (N = 20000 steps = 20 s at 1 kHz, random finite values) stored at
// stride 20 (interpolated ticks, the MCU-sized layout) and at stride 1 (no
// interpolation). The measurement changes every tick so nothing is hoisted.
#include <benchmark/benchmark.h>

#include <cstdint>

#include "repetita/firmware/controller.hpp"
#include "repetita/firmware/testing/synthetic_table.hpp"
#ifdef REPETITA_BENCH_HAVE_PAPER_95
#include "repetita/tables/paper_95.hpp"
#include "repetita/tables/real_95.hpp"
#include "repetita/tables/real_95_delay.hpp"
#endif

namespace {

using namespace repetita::fw;

template <int N>
void tick_loop(benchmark::State& state, const GainTable<N>& table, bool tdc) {
  const std::uint32_t n = table.header->n_steps, stride = table.header->stride;
  Controller<N> c;
  Settings s;
  s.tdc_enabled = tdc;
  if (c.init(table, s) != TableError::kOk) {
    state.SkipWithError("table rejected");
    return;
  }
  Measurement<N> m{};
  std::uint64_t t_ns = 0;
  std::uint32_t k = 0;
  for (auto _ : state) {
    const TableStep<N>& ref = table.steps[(k % n) / stride];
    const float wiggle = 1e-5f * static_cast<float>(k & 15u);
    for (int j = 0; j < N; ++j) {
      m.q_rad[j] = ref.q_d_rad[j] + wiggle;
      m.qd_radps[j] = ref.qd_d_radps[j] - wiggle;
    }
    m.timestamp_ns = (t_ns += 1000000u);
    const Command<N> cmd = c.tick(m, 1e-3f);
    benchmark::DoNotOptimize(cmd);
    ++k;
  }
  if (!c.ok()) state.SkipWithError("controller faulted during the benchmark");
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

template <int N = 3>
const testing::OwnedTable<N>& synthetic(std::uint32_t stride) {
  static const testing::OwnedTable<N> t20 = testing::make_random_table<N>(20000u, 20u, 1234u);
  static const testing::OwnedTable<N> t1 = testing::make_random_table<N>(20000u, 1u, 1234u);
  return stride == 1u ? t1 : t20;
}

void BM_Tick_Stride20(benchmark::State& st) { tick_loop(st, synthetic(20u).view(), true); }
void BM_Tick_Stride1(benchmark::State& st) { tick_loop(st, synthetic(1u).view(), true); }
void BM_Tick_Stride20_NoTdc(benchmark::State& st) { tick_loop(st, synthetic(20u).view(), false); }
// Other arms: the paper's law on a synthetic table of 1, 6 and 7 joints (stride 20).
template <int N>
void BM_Tick_Joints(benchmark::State& st) { tick_loop(st, synthetic<N>(20u).view(), true); }
#ifdef REPETITA_BENCH_HAVE_PAPER_95
void BM_Tick_Paper95(benchmark::State& st) { tick_loop(st, repetita::tables::paper_95, true); }
// The realistic plant's default (observer + modelled-current lag inversion) and its
// late-drive twin (+ one-step prediction, a second table lookup): issue 8.
void BM_Tick_Real95(benchmark::State& st) { tick_loop(st, repetita::tables::real_95, true); }
void BM_Tick_Real95Delay(benchmark::State& st) { tick_loop(st, repetita::tables::real_95_delay, true); }
#endif

void BM_Init_Stride20(benchmark::State& state) {  // header + CRC + finiteness of 1000 steps
  const GainTable<3> table = synthetic(20u).view();
  for (auto _ : state) {
    Controller<3> c;
    benchmark::DoNotOptimize(c.init(table));
  }
}

}  // namespace

BENCHMARK(BM_Tick_Stride20);
BENCHMARK_TEMPLATE(BM_Tick_Joints, 1);
BENCHMARK_TEMPLATE(BM_Tick_Joints, 6);
BENCHMARK_TEMPLATE(BM_Tick_Joints, 7);
BENCHMARK(BM_Tick_Stride1);
BENCHMARK(BM_Tick_Stride20_NoTdc);
#ifdef REPETITA_BENCH_HAVE_PAPER_95
BENCHMARK(BM_Tick_Paper95);
BENCHMARK(BM_Tick_Real95);
BENCHMARK(BM_Tick_Real95Delay);
#endif
BENCHMARK(BM_Init_Stride20)->Unit(benchmark::kMicrosecond);
