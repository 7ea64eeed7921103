// Host-only helper (tests, benchmarks, SIL fixtures): an owned gain table built in
// memory, with a correct header and CRC, so firmware code can be exercised without the
// generated paper table, for any joint count N. Uses std::vector: never linked into the
// firmware itself.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "repetita/firmware/crc32.hpp"
#include "repetita/firmware/table.hpp"

namespace repetita::fw::testing {

template <int N>
struct OwnedTable {
  TableHeader<N> header{};
  std::vector<TableStep<N>> steps;

  // Recomputes n_stored and the data CRC after the steps were edited.
  void seal() {
    header.n_stored = static_cast<std::uint32_t>(steps.size());
    header.data_crc32 = crc32(steps.data(), steps.size() * sizeof(TableStep<N>));
    refresh_increments();
  }
  // With the increments of the steps as they are now (stores_increments(N)).
  GainTable<N> view() const {
    refresh_increments();
    return GainTable<N>{&header, steps.data(), "synthetic", stores_increments(N) ? increments.data() : nullptr};
  }
  void refresh_increments() const {
    if (!stores_increments(N)) return;
    increments.resize(steps.size());
    for (std::size_t i = 0; i < steps.size(); ++i)
      table_increment(steps.data(), static_cast<std::uint32_t>(steps.size()), static_cast<std::uint32_t>(i), increments[i]);
  }
  mutable std::vector<TableStep<N>> increments;
};

// A valid header for n_steps / stride with zeroed steps (sealed).
template <int N>
OwnedTable<N> make_zero_table(std::uint32_t n_steps, std::uint32_t stride, float sigma_s = 1e-3f,
                              float v_max_v = 40.f, Interpolation interp = Interpolation::kLinear) {
  OwnedTable<N> t;
  t.header.magic = kTableMagic;
  t.header.format_version = kTableFormatVersion;
  t.header.joint_count = static_cast<std::uint32_t>(N);
  t.header.n_steps = n_steps;
  t.header.stride = stride;
  t.header.interpolation = static_cast<std::uint32_t>(interp);
  t.header.sigma_s = sigma_s;
  t.header.v_max_v = v_max_v;
  t.header.config_hash = 0u;
  t.steps.assign(stride == 0u ? 0u : n_steps / stride, TableStep<N>{});
  t.seal();
  return t;
}

// Random finite values of realistic magnitude (q_d ~ 1 rad, K ~ 1e3, Mh/sigma ~ 1e3,
// A_lower ~ I, B_lower ~ 1e-3): for benchmarks and bound tests, not for tracking.
template <int N>
OwnedTable<N> make_random_table(std::uint32_t n_steps, std::uint32_t stride, std::uint32_t seed,
                                float sigma_s = 1e-3f, float v_max_v = 40.f) {
  OwnedTable<N> t = make_zero_table<N>(n_steps, stride, sigma_s, v_max_v);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  for (TableStep<N>& s : t.steps) {
    for (float& v : s.q_d_rad) v = 1.f + 0.5f * u(rng);
    for (float& v : s.qd_d_radps) v = 0.3f * u(rng);
    for (float& v : s.K) v = 1000.f * u(rng);
    for (float& v : s.V_d_v) v = 20.f * u(rng);
    for (int i = 0; i < N * N; ++i) {
      const bool diag = i % (N + 1) == 0;
      s.pinvB_lower[i] = (diag ? 1000.f : 0.f) + 50.f * u(rng);
      s.A_lower[i] = (diag ? 1.f : 0.f) + 1e-3f * u(rng);
      s.B_lower[i] = (diag ? 1e-3f : 0.f) + 5e-5f * u(rng);
    }
  }
  t.seal();
  return t;
}

// A law-variant block whose constants pass init()'s checks for the chosen variant
// (the paper motors' lag at sigma = 1 ms, observer gains of a ~40 Hz design).
template <int N>
LawVariant<N> valid_law_variant(DisturbanceEstimator d, CurrentLag lag, std::uint32_t delay) {
  LawVariant<N> v{};
  v.disturbance = static_cast<std::uint32_t>(d);
  v.current_lag = static_cast<std::uint32_t>(lag);
  v.actuation_delay_steps = delay;
  v.tde_beta = 0.3f;
  for (int j = 0; j < N; ++j) {
    v.observer_gain[j][0] = 0.25f;
    v.observer_gain[j][1] = 40.f;
    v.observer_gain[j][2] = 2.f;
    v.lag_decay[j] = 0.2865f;
    v.lag_inversion_gain[j] = 1.33f;
    v.R_a_ohm[j] = 1.2f;
    v.K_b_over_r[j] = 24.7f;
  }
  return v;
}

}  // namespace repetita::fw::testing
