// The law's variants beyond the paper (TableHeader::estimator; docs/derivation.md §11):
// each one against its defining equation on synthetic tables, the fault when the
// measured current is needed and missing, and no variant touching the paper's law.
#include <catch2/catch.hpp>

#include <cmath>

#include "repetita/firmware/controller.hpp"
#include "repetita/firmware/testing/synthetic_table.hpp"

using namespace repetita::fw;
using repetita::fw::testing::make_random_table;
using repetita::fw::testing::make_zero_table;
using repetita::fw::testing::OwnedTable;

namespace {

constexpr int J = kJoints;
constexpr float kSigma = 1e-3f;

// A table whose steps differ only in V_d (= 10 + step index, volts) and that has the
// diagonal model blocks of a plausible joint: A_lower = 0.9 I, B_lower = 4e-3 I,
// pinvB = B_lower^-1, K = 0 unless set.
OwnedTable diagonal_table(std::uint32_t n) {
  OwnedTable t = make_zero_table(n, 1u, kSigma);
  for (std::uint32_t k = 0; k < n; ++k) {
    TableStep& s = t.steps[k];
    for (int j = 0; j < J; ++j) {
      s.V_d_v[j] = 10.f + static_cast<float>(k);
      s.A_lower[j * J + j] = 0.9f;
      s.B_lower[j * J + j] = 4e-3f;
      s.pinvB_lower[j * J + j] = 250.f;
    }
  }
  t.seal();
  return t;
}

Measurement sample(float q, float qd, std::uint64_t t_ns) {
  Measurement m{};
  for (int j = 0; j < J; ++j) {
    m.q_rad[j] = q;
    m.qd_radps[j] = qd;
  }
  m.timestamp_ns = t_ns;
  return m;
}

}  // namespace

TEST_CASE("variants: the measured-current law faults without a current and inverts the lag with one",
          "[firmware][variants]") {
  OwnedTable t = diagonal_table(8);
  EstimatorParams& e = t.header.estimator;
  e.current_lag = static_cast<std::uint32_t>(CurrentLag::kMeasured);
  for (int j = 0; j < J; ++j) {
    e.lag_decay[j] = 0.2865f;
    e.lag_gain[j] = 1.33f;
    e.R_a_ohm[j] = 1.26f;
    e.K_b_over_r[j] = 26.f;
  }
  Settings no_tdc;
  no_tdc.tdc_enabled = false;
  Controller c;
  REQUIRE(c.init(t.view(), no_tdc) == TableError::kOk);
  Measurement m = sample(0.f, 0.1f, 1u);
  const Command faulted = c.tick(m, kSigma);  // has_current = false
  CHECK(faulted.faults == kFaultCurrentMissing);
  for (float v : faulted.V_v) CHECK(v == 0.f);

  c.reset(0u);
  m.has_current = true;
  for (int j = 0; j < J; ++j) m.i_a[j] = 2.f;
  const Command cmd = c.tick(m, kSigma);
  REQUIRE(cmd.faults == 0u);
  // K = 0, TDC off: V* = V_d; V = V* + g (V* - (R_a i + K_b/r qd)).
  const float V_eff = 1.26f * 2.f + 26.f * 0.1f;
  for (int j = 0; j < J; ++j) CHECK(cmd.V_v[j] == Approx(10.f + 1.33f * (10.f - V_eff)).epsilon(1e-6));
}

TEST_CASE("variants: a one-period-late drive gets the command of phase k+1", "[firmware][variants]") {
  OwnedTable t = diagonal_table(8);
  t.header.estimator.actuation_delay_steps = 1u;
  Settings no_tdc;
  no_tdc.tdc_enabled = false;
  Controller c;
  REQUIRE(c.init(t.view(), no_tdc) == TableError::kOk);
  for (std::uint32_t k = 0; k < 10; ++k) {
    const Command cmd = c.tick(sample(0.f, 0.f, k + 1u), kSigma);
    INFO("tick " << k);
    CHECK(cmd.phase == k % 8u);
    CHECK(cmd.V_v[0] == 10.f + static_cast<float>((k + 1u) % 8u));  // V_d one step ahead
  }
}

TEST_CASE("variants: the delayed law feeds back the one-step prediction", "[firmware][variants]") {
  OwnedTable t = diagonal_table(8);
  for (TableStep& s : t.steps) s.K[0 * 2 * J + 0] = 100.f;  // joint 0: position gain only
  t.header.estimator.actuation_delay_steps = 1u;
  t.seal();
  Settings no_tdc;
  no_tdc.tdc_enabled = false;
  Controller c;
  REQUIRE(c.init(t.view(), no_tdc) == TableError::kOk);
  // First tick: e = q_d - q = -0.01, ed = -0.5: x^(k+1|k) has e + sigma ed (no input yet).
  const Command cmd = c.tick(sample(0.01f, 0.5f, 1u), kSigma);
  const float e_next = -0.01f + kSigma * -0.5f;
  CHECK(cmd.u1_v[0] == Approx(-100.f * e_next).epsilon(1e-6));
  CHECK(cmd.V_v[0] == Approx(11.f + 100.f * e_next).epsilon(1e-6));
}

// One tick from a hand-set history: the bracket of (25) is
// raw = A_prev xv_prev + B_prev a_prev - xv = 0.9 * 0.2 + 4e-3 * 5 - 0.3 = -0.1 per joint.
void tick_from_history(Estimator est, float beta, float* d_v_after, float* u2_after) {
  OwnedTable t = diagonal_table(8);
  t.header.estimator.estimator = static_cast<std::uint32_t>(est);
  t.header.estimator.tde_beta = beta;
  Controller c;
  REQUIRE(c.init(t.view()) == TableError::kOk);
  REQUIRE(c.tick(sample(0.f, 0.f, 1u), kSigma).faults == 0u);
  Controller::History h = c.history();
  for (int j = 0; j < J; ++j) {
    h.x_prev[J + j] = 0.2f;
    h.u_prev[j] = 5.f;
    h.d_v[j] = 1.f;
  }
  c.set_history(h);
  const Command cmd = c.tick(sample(0.f, -0.3f, 2u), kSigma);  // xv = qd_d - qd = 0.3
  REQUIRE(cmd.faults == 0u);
  for (int j = 0; j < J; ++j) {
    d_v_after[j] = c.history().d_v[j];
    u2_after[j] = cmd.u2_v[j];
  }
}

TEST_CASE("variants: the filtered time-delay estimate is (25) through a first-order low-pass",
          "[firmware][variants]") {
  float d[J], u2[J];
  tick_from_history(Estimator::kPaper, 1.f, d, u2);
  for (int j = 0; j < J; ++j) {
    CHECK(d[j] == Approx(-0.1f).epsilon(1e-5));          // the paper's law: the raw bracket
    CHECK(u2[j] == Approx(250.f * -0.1f).epsilon(1e-5));  // u2 = pinvB_k d
  }
  tick_from_history(Estimator::kFiltered, 0.25f, d, u2);
  for (int j = 0; j < J; ++j) {
    CHECK(d[j] == Approx(1.f + 0.25f * (-0.1f - 1.f)).epsilon(1e-5));  // d + beta (raw - d)
    CHECK(u2[j] == Approx(250.f * 0.725f).epsilon(1e-5));
  }
}

TEST_CASE("variants: the paper's law ignores the estimator constants it does not use", "[firmware][variants]") {
  const OwnedTable plain = make_random_table(16, 4, 11u);
  OwnedTable decorated = plain;  // constants present, variant still kPaper / kNone / 0
  EstimatorParams& e = decorated.header.estimator;
  e.tde_beta = 0.5f;
  for (int j = 0; j < J; ++j) {
    e.observer_gain[j][0] = 0.3f;
    e.lag_decay[j] = 0.3f;
    e.lag_gain[j] = 1.3f;
    e.R_a_ohm[j] = 1.2f;
    e.K_b_over_r[j] = 26.f;
  }
  Controller a, b;
  REQUIRE(a.init(plain.view()) == TableError::kOk);
  REQUIRE(b.init(decorated.view()) == TableError::kOk);
  for (std::uint32_t k = 0; k < 40; ++k) {
    const Measurement m = sample(1.f + 1e-3f * static_cast<float>(k % 5u), 0.01f * static_cast<float>(k % 3u), k + 1u);
    const Command ca = a.tick(m, kSigma), cb = b.tick(m, kSigma);
    for (int j = 0; j < J; ++j) REQUIRE(ca.V_v[j] == cb.V_v[j]);  // bit-identical
  }
}
