// Generation time of the paper's table (gains/paper-95.toml: N = 20000 at sigma = 1 ms),
// both Riccati variants, with the diagnostics (per-step eigenvalues, monodromy,
// interpolation error, loop check) as repetita-gaingen makes them, and the paper's
// table alone as the SIL makes it (Diagnose::kTableOnly), what the CLI runs without
// --report (Diagnose::kLoopCheck), and the Riccati recursion alone.
#include "repetita/gaingen/generate.hpp"
#include "repetita/gaingen/riccati.hpp"

#include <benchmark/benchmark.h>

namespace {

void generate_paper_95(benchmark::State& state, repetita::gaingen::Riccati riccati,
                       repetita::gaingen::Diagnose diagnose = repetita::gaingen::Diagnose::kFull) {
  repetita::gaingen::ControllerConfig cfg =
      repetita::gaingen::load_controller_config<3>(REPETITA_GAINS_DIR "/paper-95.toml");
  cfg.riccati = riccati;
  int periods = 0;
  for (auto _ : state) {
    const repetita::gaingen::GeneratedTable t = repetita::gaingen::generate(cfg, {0.0, 0.5, 1.0, 2.0}, diagnose);
    periods = t.diag.periods_iterated;
    benchmark::DoNotOptimize(t.header.data_crc32);
  }
  state.counters["n_steps"] = cfg.n_steps();
  state.counters["periods"] = periods;
}

BENCHMARK_CAPTURE(generate_paper_95, paper_forward, repetita::gaingen::Riccati::kPaperForward)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(generate_paper_95, paper_forward_table_only, repetita::gaingen::Riccati::kPaperForward,
                  repetita::gaingen::Diagnose::kTableOnly)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(generate_paper_95, periodic, repetita::gaingen::Riccati::kPeriodic)
    ->Unit(benchmark::kMillisecond);

// What repetita-gaingen --config gains/paper-95.toml --out T.cpp runs: the table and the
// loop check at s = 1 (its warning), without the full-resolution steps.
void generate_paper_95_cli(benchmark::State& state) {
  const repetita::gaingen::ControllerConfig cfg =
      repetita::gaingen::load_controller_config<3>(REPETITA_GAINS_DIR "/paper-95.toml");
  for (auto _ : state) {
    const repetita::gaingen::GeneratedTable t = repetita::gaingen::generate(cfg, {1.0}, repetita::gaingen::Diagnose::kLoopCheck);
    benchmark::DoNotOptimize(t.header.data_crc32);
  }
}
BENCHMARK(generate_paper_95_cli)->Name("generate_paper_95/paper_forward_cli")->Unit(benchmark::kMillisecond);

// The eqs. (34)-(35) recursion alone on the paper's A_k, B_k (paper_forward(), until
// periodic; counter `steps`: the recursion steps computed): the generator's structured
// steps (riccati.hpp ErrorSystem) and, `_general`, the same on the full 6x6 / 6x3 matrices.
void riccati_paper_95(benchmark::State& state, bool structured) {
  const repetita::gaingen::ControllerConfig cfg =
      repetita::gaingen::load_controller_config<3>(REPETITA_GAINS_DIR "/paper-95.toml");
  const repetita::gaingen::GeneratedTable t = repetita::gaingen::generate(cfg, {}, repetita::gaingen::Diagnose::kTableOnly);
  std::vector<repetita::gaingen::StateMat<3>> A;
  std::vector<repetita::gaingen::InputMat<3>> B;
  std::vector<repetita::gaingen::ErrorSystem<3>> sys;
  for (const auto& s : t.full) {
    A.push_back(s.A);
    B.push_back(s.B);
    sys.push_back({cfg.sigma_s, s.A.bottomRightCorner<3, 3>(), s.B.bottomRows<3>()});
  }
  int periods = 0;
  long long steps = 0;
  for (auto _ : state) {
    const auto r = structured ? repetita::gaingen::paper_forward<3>(sys, cfg.Q, cfg.R, cfg.periodicity_tol, cfg.max_periods)
                              : repetita::gaingen::paper_forward<3>(A, B, cfg.Q, cfg.R, cfg.periodicity_tol, cfg.max_periods);
    periods = r.periods;
    steps = r.steps;
    benchmark::DoNotOptimize(r.K.back()(0, 0));
  }
  state.counters["periods"] = periods;
  state.counters["steps"] = static_cast<double>(steps);
}
BENCHMARK_CAPTURE(riccati_paper_95, paper_forward, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(riccati_paper_95, paper_forward_general, false)->Unit(benchmark::kMillisecond);

}  // namespace
