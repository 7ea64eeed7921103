// SIL speed: simulated seconds per wall second for the paper's 40 s Simulation 2
// (firmware core + true plant with 10 RK4 sub-steps per tick), table generated once;
// and the true plant alone over the same 40 001 ticks (the floor of a SIL run:
// docs/performance.md).
#include "repetita/model/robot.hpp"
#include "repetita/scenario/scenario.hpp"
#include "repetita/sil/sil.hpp"
#include "repetita/sim/plant.hpp"

#include <benchmark/benchmark.h>

#include <string>

namespace {

void BM_SilSim2(benchmark::State& state) {
  const auto sc = repetita::scenario::load_scenario<3>(std::string(REPETITA_SOURCE_DIR) + "/gains/sim2.toml");
  const auto table = repetita::sil::scenario_table<3>(sc);
  double simulated_s = 0.0;
  for (auto _ : state) {
    const auto summary = repetita::sil::run(sc, table, nullptr);
    benchmark::DoNotOptimize(summary.max_abs_error_rad);
    simulated_s += summary.duration_s;
  }
  // Rate counter: simulated seconds per (CPU) second of the benchmark.
  state.counters["sim_s_per_s"] = benchmark::Counter(simulated_s, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SilSim2)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The plant of sim2 driven by the table's feed-forward V_d (eq. 10) for 40 001 ticks:
// 1.6 M derivative evaluations (2 sin/cos pairs and one 3x3 solve by cofactors each).
void BM_PlantSim2(benchmark::State& state) {
  const auto sc = repetita::scenario::load_scenario<3>(std::string(REPETITA_SOURCE_DIR) + "/gains/sim2.toml");
  const auto table = repetita::sil::scenario_table<3>(sc);
  const auto truth = repetita::model::load_robot<3>(sc.true_robot).nominal(sc.true_scale);
  const std::size_t n = table.full.size();
  const repetita::model::Vec<3> xi = repetita::model::Vec<3>::Zero();
  for (auto _ : state) {
    repetita::sim::Plant<3> plant(truth, sc.plant, table.full[0].q_d, table.full[0].qd_d);
    for (std::size_t k = 0; k < 40000; ++k) plant.step(table.full[k % n].V_d_v, xi, table.sigma_s);
    benchmark::DoNotOptimize(plant.state().q_rad);
  }
}
BENCHMARK(BM_PlantSim2)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace
