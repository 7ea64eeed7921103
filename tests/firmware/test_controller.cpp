// Controller core: tick math against hand-computed cases and an independent double
// reference, TDC cancellation on a linear plant, saturation bound, phase wrap,
// interpolation, table validation, fault latching.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "repetita/firmware/controller.hpp"
#include "repetita/firmware/testing/synthetic_table.hpp"

using namespace repetita::fw;
using repetita::fw::testing::make_random_table;
using repetita::fw::testing::make_zero_table;
using repetita::fw::testing::OwnedTable;

namespace {

constexpr int J = kJoints;

Measurement meas(float q, float qd, std::uint64_t t_ns) {
  Measurement m{};
  for (int j = 0; j < J; ++j) {
    m.q_rad[j] = q;
    m.qd_radps[j] = qd;
  }
  m.timestamp_ns = t_ns;
  return m;
}

// ---- Independent double-precision reference of the law (loops, no Eigen) ----
struct RefStep {
  double q_d[J], qd_d[J], K[J * 2 * J], V_d[J], P[J * J], A[J * J], B[J * J];
};

RefStep ref_values(const OwnedTable& t, std::uint32_t phase) {
  const std::uint32_t stride = t.header.stride, n = t.header.n_stored;
  const std::uint32_t s0 = phase / stride, s1 = (s0 + 1) % n;
  const double f = t.header.interpolation == 1u ? double(phase % stride) / double(stride) : 0.0;
  const TableStep &a = t.steps[s0], &b = t.steps[s1];
  auto L = [f](float x, float y) { return (1.0 - f) * double(x) + f * double(y); };
  RefStep r{};
  for (int i = 0; i < J; ++i) {
    r.q_d[i] = L(a.q_d_rad[i], b.q_d_rad[i]);
    r.qd_d[i] = L(a.qd_d_radps[i], b.qd_d_radps[i]);
    r.V_d[i] = L(a.V_d_v[i], b.V_d_v[i]);
  }
  for (int i = 0; i < J * 2 * J; ++i) r.K[i] = L(a.K[i], b.K[i]);
  for (int i = 0; i < J * J; ++i) {
    r.P[i] = L(a.pinvB_lower[i], b.pinvB_lower[i]);
    r.A[i] = L(a.A_lower[i], b.A_lower[i]);
    r.B[i] = L(a.B_lower[i], b.B_lower[i]);
  }
  return r;
}

struct RefController {
  const OwnedTable* t;
  bool tdc = true;
  std::uint32_t k = 0;
  bool first = true;
  double x_prev[2 * J] = {}, u_prev[J] = {};
  struct Out { double V[J], u1[J], u2[J], x[2 * J]; bool sat; };

  Out tick(const Measurement& m) {
    const std::uint32_t N = t->header.n_steps;
    const double vmax = t->header.v_max_v;
    const RefStep cur = ref_values(*t, k);
    const RefStep prev = ref_values(*t, (k + N - 1) % N);
    Out o{};
    for (int j = 0; j < J; ++j) {
      o.x[j] = cur.q_d[j] - double(m.q_rad[j]);
      o.x[J + j] = cur.qd_d[j] - double(m.qd_radps[j]);
    }
    if (first) {
      std::copy(o.x, o.x + 2 * J, x_prev);
      std::fill(u_prev, u_prev + J, 0.0);
    }
    double pred[J];
    for (int i = 0; i < J; ++i) {
      pred[i] = -o.x[J + i];
      for (int c = 0; c < J; ++c)
        pred[i] += prev.A[i * J + c] * x_prev[J + c] + prev.B[i * J + c] * u_prev[c];
    }
    o.sat = false;
    for (int i = 0; i < J; ++i) {
      o.u1[i] = 0.0;
      for (int c = 0; c < 2 * J; ++c) o.u1[i] -= cur.K[i * 2 * J + c] * o.x[c];
      o.u2[i] = 0.0;
      if (tdc)
        for (int c = 0; c < J; ++c) o.u2[i] += cur.P[i * J + c] * pred[c];
      const double Vd = cur.V_d[i], V = Vd - (o.u1[i] + o.u2[i]);
      o.V[i] = std::clamp(V, -vmax, vmax);
      o.sat = o.sat || o.V[i] != V;
      u_prev[i] = Vd - o.V[i];  // applied
    }
    std::copy(o.x, o.x + 2 * J, x_prev);
    first = false;
    k = (k + 1) % N;
    return o;
  }
};

// Agreement of float32 with the double reference, relative to the terms' magnitude.
bool near(double got, double want, double scale) {
  return std::abs(got - want) <= 2e-5 * (1.0 + std::abs(want) + scale);
}

OwnedTable hand_table(std::uint32_t n_steps, std::uint32_t stride) {
  OwnedTable t = make_zero_table(n_steps, stride, 1e-3f, 40.f);
  for (std::size_t s = 0; s < t.steps.size(); ++s) {
    TableStep& st = t.steps[s];
    for (int j = 0; j < J; ++j) {
      st.q_d_rad[j] = 1.f;
      st.qd_d_radps[j] = 0.f;
      st.V_d_v[j] = 5.f + float(s);  // distinct per stored step: shows the phase
      st.K[j * 2 * J + j] = 1.f;
      st.K[j * 2 * J + J + j] = 2.f;
      st.pinvB_lower[j * J + j] = 2.f;
      st.A_lower[j * J + j] = 0.5f;
      st.B_lower[j * J + j] = 0.25f;
    }
  }
  t.seal();
  return t;
}

}  // namespace

TEST_CASE("fw tick: hand-computed first and second tick", "[firmware]") {
  const OwnedTable t = hand_table(4, 1);
  Controller c;
  REQUIRE(c.init(t.view()) == TableError::kOk);
  // q = 0.9, qd = 0.5: e = 0.1, ed = -0.5. u1 = -(1*0.1 + 2*(-0.5)) = 0.9.
  // First tick: x_{-1} = x_0, u_{-1} = 0: u2 = 2*(0.5*(-0.5) - (-0.5)) = 0.5.
  // u = 1.4, V = V_d,0 - u = 5 - 1.4 = 3.6.
  Command a = c.tick(meas(0.9f, 0.5f, 1000), 1e-3f);
  for (int j = 0; j < J; ++j) {
    CHECK(a.e_rad[j] == Approx(0.1).epsilon(1e-6));
    CHECK(a.ed_radps[j] == -0.5f);
    CHECK(a.u1_v[j] == Approx(0.9).epsilon(1e-6));
    CHECK(a.u2_v[j] == Approx(0.5).epsilon(1e-6));
    CHECK(a.V_v[j] == Approx(3.6).epsilon(1e-6));
  }
  CHECK(a.phase == 0u);
  CHECK_FALSE(a.saturated);
  // Second tick, q = 1.0, qd = 0.1: e = 0, ed = -0.1; u1 = 0.2.
  // u_0 applied = 1.4: pred = 0.5*(-0.5) + 0.25*1.4 = 0.1; u2 = 2*(0.1 - (-0.1)) = 0.4.
  // V = V_d,1 - 0.6 = 6 - 0.6 = 5.4.
  Command b = c.tick(meas(1.0f, 0.1f, 2000), 1e-3f);
  for (int j = 0; j < J; ++j) {
    CHECK(b.u1_v[j] == Approx(0.2).epsilon(1e-6));
    CHECK(b.u2_v[j] == Approx(0.4).epsilon(1e-5));
    CHECK(b.V_v[j] == Approx(5.4).epsilon(1e-6));
  }
  CHECK(b.phase == 1u);
}

TEST_CASE("fw tick: saturation keeps the applied input in the TDC history", "[firmware]") {
  OwnedTable t = hand_table(4, 1);
  t.header.v_max_v = 3.f;
  t.seal();
  Controller c;
  REQUIRE(c.init(t.view()) == TableError::kOk);
  // As above: V would be 3.6, clamped to 3, so u_0 applied = 5 - 3 = 2 (not 1.4).
  Command a = c.tick(meas(0.9f, 0.5f, 1000), 1e-3f);
  CHECK(a.saturated);
  CHECK((a.status & 0x7u) == 0x7u);
  for (int j = 0; j < J; ++j) CHECK(a.V_v[j] == 3.f);
  // pred = 0.5*(-0.5) + 0.25*2 = 0.25; u2 = 2*(0.25 + 0.1) = 0.7; V = 6 - 0.9 = 5.1 -> 3.
  Command b = c.tick(meas(1.0f, 0.1f, 2000), 1e-3f);
  for (int j = 0; j < J; ++j) CHECK(b.u2_v[j] == Approx(0.7).epsilon(1e-5));
}

TEST_CASE("fw tick: matches an independent double reference (stride 1, 2, 5; random)",
          "[firmware]") {
  for (std::uint32_t stride : {1u, 2u, 5u}) {
    for (bool tdc : {true, false}) {
      OwnedTable t = make_random_table(20, stride, 7u + stride);
      Controller c;
      Settings s;
      s.tdc_enabled = tdc;
      REQUIRE(c.init(t.view(), s) == TableError::kOk);
      RefController ref{&t};
      ref.tdc = tdc;
      std::mt19937 rng(42u + stride);
      std::uniform_real_distribution<float> du(-1.f, 1.f);
      int saturated = 0;
      for (int k = 0; k < 50; ++k) {  // 2.5 periods: wraps twice
        const auto p = static_cast<std::uint32_t>(k % 20);
        const TableStep& st = t.steps[p / stride];
        Measurement m{};
        for (int j = 0; j < J; ++j) {
          m.q_rad[j] = st.q_d_rad[j] + 1e-4f * du(rng);
          m.qd_radps[j] = st.qd_d_radps[j] + 1e-3f * du(rng);
        }
        m.timestamp_ns = std::uint64_t(k + 1) * 1000000u;
        const Command got = c.tick(m, 1e-3f);
        const RefController::Out want = ref.tick(m);
        REQUIRE(got.faults == 0u);
        CHECK(got.phase == p);
        CHECK(got.saturated == want.sat);
        saturated += want.sat;
        for (int j = 0; j < J; ++j) {
          INFO("stride " << stride << " tdc " << tdc << " k " << k << " j " << j);
          CHECK(near(got.e_rad[j], want.x[j], 0.0));
          CHECK(near(got.ed_radps[j], want.x[J + j], 0.0));
          CHECK(near(got.u1_v[j], want.u1[j], 10.0));
          CHECK(near(got.u2_v[j], want.u2[j], 10.0));
          CHECK(near(got.V_v[j], want.V[j], 10.0));
          if (!tdc) CHECK(got.u2_v[j] == 0.f);
        }
      }
      INFO("saturated ticks " << saturated);
      CHECK(saturated < 150);  // mostly linear region: the comparison means something
    }
  }
}

TEST_CASE("fw tick: TDC cancels a constant matched disturbance after one step", "[firmware]") {
  // Linear test plant in error coordinates, constant A, B (double):
  //   x_{k+1} = A x_k + B u_k + B d,  A = [I, s I; 0, A_l], B = [0; B_l].
  // With TDC, u2_k = -d from k = 1 on, so from x_1 the loop is the disturbance-free
  // x_{k+1} = (A - B K) x_k.
  const double s = 1.0 / 16.0;
  const double Al[J][J] = {{1.0, 0.0078125, 0.0}, {0.0, 1.0, -0.0078125}, {0.0, 0.0, 1.0}};
  const double b = 1.0 / 16.0;
  const double k1 = 4.0, k2 = 8.0;
  const double d[J] = {0.8, -1.5, 2.25};
  OwnedTable t = make_zero_table(8, 1, float(s), 1e4f);
  for (TableStep& st : t.steps) {
    for (int i = 0; i < J; ++i) {
      st.K[i * 2 * J + i] = float(k1);
      st.K[i * 2 * J + J + i] = float(k2);
      st.pinvB_lower[i * J + i] = float(1.0 / b);
      st.B_lower[i * J + i] = float(b);
      for (int c2 = 0; c2 < J; ++c2) st.A_lower[i * J + c2] = float(Al[i][c2]);
    }
  }
  t.seal();  // q_d = qd_d = 0, V_d = 0: measurement q = -e, qd = -ed

  auto plant_step = [&](double* x, const double* u, const double* dist) {
    double nx[2 * J];
    for (int i = 0; i < J; ++i) {
      nx[i] = x[i] + s * x[J + i];
      nx[J + i] = 0.0;
      for (int c2 = 0; c2 < J; ++c2) nx[J + i] += Al[i][c2] * x[J + c2];
      nx[J + i] += b * (u[i] + dist[i]);
    }
    std::copy(nx, nx + 2 * J, x);
  };

  for (bool tdc : {true, false}) {
    Controller c;
    Settings set;
    set.tdc_enabled = tdc;
    REQUIRE(c.init(t.view(), set) == TableError::kOk);
    double x[2 * J] = {0.02, -0.01, 0.015, 0.0, 0.05, -0.02};
    double x_free[2 * J] = {};  // disturbance-free LQ loop, started from x_1
    double max_dev = 0.0, final_err = 0.0;
    for (int k = 0; k < 400; ++k) {
      Measurement m{};
      for (int j = 0; j < J; ++j) {
        m.q_rad[j] = float(-x[j]);
        m.qd_radps[j] = float(-x[J + j]);
      }
      m.timestamp_ns = std::uint64_t(k + 1) * 62500000u;
      const Command cmd = c.tick(m, float(s));
      REQUIRE(cmd.faults == 0u);
      double u[J];
      for (int j = 0; j < J; ++j) u[j] = -double(cmd.V_v[j]);  // u = V_d - V, V_d = 0
      if (tdc && k >= 1)
        for (int j = 0; j < J; ++j) CHECK(cmd.u2_v[j] == Approx(-d[j]).margin(1e-4));
      if (k == 1) std::copy(x, x + 2 * J, x_free);
      if (k >= 1) {
        for (int i = 0; i < 2 * J; ++i) max_dev = std::max(max_dev, std::abs(x[i] - x_free[i]));
        double uf[J];
        const double zero[J] = {0, 0, 0};
        for (int j = 0; j < J; ++j) uf[j] = -(k1 * x_free[j] + k2 * x_free[J + j]);
        plant_step(x_free, uf, zero);
      }
      plant_step(x, u, d);
      final_err = std::max({std::abs(x[0]), std::abs(x[1]), std::abs(x[2])});
    }
    if (tdc) {
      CHECK(max_dev < 1e-5);     // follows the disturbance-free loop
      CHECK(final_err < 1e-6);   // and converges like it
    } else {
      CHECK(max_dev > 1e-2);     // without TDC the disturbance shows
      CHECK(final_err > 1e-2);   // steady offset b d / (b k1)
    }
  }
}

TEST_CASE("fw tick: |V| <= v_max for random states", "[firmware]") {
  const OwnedTable t = make_random_table(50, 5, 3u, 1e-3f, 40.f);
  Controller c;
  REQUIRE(c.init(t.view()) == TableError::kOk);
  std::mt19937 rng(5u);
  std::uniform_real_distribution<float> q(-4.f, 4.f), qd(-20.f, 20.f);
  int saturated = 0;
  for (int k = 0; k < 2000; ++k) {
    Measurement m{};
    for (int j = 0; j < J; ++j) {
      m.q_rad[j] = q(rng);
      m.qd_radps[j] = qd(rng);
    }
    m.timestamp_ns = std::uint64_t(k + 1);
    const Command cmd = c.tick(m, 1e-3f);
    REQUIRE(cmd.faults == 0u);
    bool any = false;
    for (int j = 0; j < J; ++j) {
      REQUIRE(std::abs(cmd.V_v[j]) <= 40.f);
      const float unclamped = cmd.V_d_v[j] - (cmd.u1_v[j] + cmd.u2_v[j]);
      const bool sat = std::abs(unclamped) > 40.f;
      CHECK(((cmd.status >> j) & 1u) == (sat ? 1u : 0u));
      if (!sat) CHECK(cmd.V_v[j] == unclamped);
      any = any || sat;
    }
    CHECK(cmd.saturated == any);
    saturated += any;
  }
  CHECK(saturated > 100);  // the bound was actually exercised
}

TEST_CASE("fw tick: phase wraps at N and reset restarts it", "[firmware]") {
  const OwnedTable t = hand_table(4, 1);  // V_d,k = 5 + k shows the phase
  Controller c;
  REQUIRE(c.init(t.view()) == TableError::kOk);
  for (int k = 0; k < 9; ++k) {
    const Command cmd = c.tick(meas(1.f, 0.f, std::uint64_t(k + 1)), 1e-3f);
    CHECK(cmd.phase == std::uint32_t(k % 4));
    CHECK(cmd.V_d_v[0] == 5.f + float(k % 4));
  }
  c.reset(2u);
  CHECK(c.tick(meas(1.f, 0.f, 1), 1e-3f).phase == 2u);
  CHECK(c.tick(meas(1.f, 0.f, 2), 1e-3f).phase == 3u);
  CHECK(c.tick(meas(1.f, 0.f, 3), 1e-3f).phase == 0u);
}

TEST_CASE("fw table: stride > 1 interpolates linearly with wrap; hold holds", "[firmware]") {
  for (Interpolation mode : {Interpolation::kLinear, Interpolation::kHold}) {
    OwnedTable t = make_random_table(12, 4, 11u);  // 3 stored steps
    t.header.interpolation = static_cast<std::uint32_t>(mode);
    t.seal();
    Controller c;
    REQUIRE(c.init(t.view()) == TableError::kOk);
    for (std::uint32_t p = 0; p < 12; ++p) {
      TableStep got;
      table_values_at(t.view(), p, got);
      const std::uint32_t s0 = p / 4, s1 = (s0 + 1) % 3;  // 2 -> 0 at the period end
      const double f = mode == Interpolation::kLinear ? (p % 4) / 4.0 : 0.0;
      const TableStep &a = t.steps[s0], &b = t.steps[s1];
      for (int i = 0; i < J * 2 * J; ++i)
        CHECK(got.K[i] == Approx((1 - f) * a.K[i] + f * b.K[i]).epsilon(1e-6).margin(1e-4));
      for (int i = 0; i < J * J; ++i) {
        CHECK(got.A_lower[i] == Approx((1 - f) * a.A_lower[i] + f * b.A_lower[i]).epsilon(1e-6));
        CHECK(got.B_lower[i] ==
              Approx((1 - f) * a.B_lower[i] + f * b.B_lower[i]).epsilon(1e-5).margin(1e-9));
        CHECK(got.pinvB_lower[i] ==
              Approx((1 - f) * a.pinvB_lower[i] + f * b.pinvB_lower[i]).epsilon(1e-6).margin(1e-4));
      }
      // The tick's error uses the interpolated q_d and its V_d the interpolated V_d.
      const Command cmd = c.tick(meas(1.f, 0.f, p + 1u), 1e-3f);
      for (int j = 0; j < J; ++j) {
        const double qd_ref = (1 - f) * a.q_d_rad[j] + f * b.q_d_rad[j];
        CHECK(cmd.e_rad[j] == Approx(qd_ref - 1.0).margin(1e-6));
        CHECK(cmd.V_d_v[j] == Approx((1 - f) * a.V_d_v[j] + f * b.V_d_v[j]).margin(1e-5));
      }
    }
  }
}

TEST_CASE("fw tick: the error is formed without rounding q_d at the 1-rad scale",
          "[firmware]") {
  // q_d goes from 1.0 to 1.0 + 2^-23 (one ulp) over a stride of 4; at f = 1/4 and
  // q = 1.0 the error is 2^-25. Interpolating q_d first would round 1 + 2^-25 to 1.0
  // and give e = 0; forming (q_d[s] - q) + f * delta first keeps it exactly.
  OwnedTable t = make_zero_table(8, 4, 1e-3f, 40.f);
  t.steps[0].q_d_rad[0] = 1.f;
  t.steps[1].q_d_rad[0] = 1.f + std::ldexp(1.f, -23);
  t.seal();
  Controller c;
  REQUIRE(c.init(t.view()) == TableError::kOk);
  c.tick(meas(1.f, 0.f, 1), 1e-3f);                // phase 0
  const Command cmd = c.tick(meas(1.f, 0.f, 2), 1e-3f);  // phase 1: f = 1/4
  CHECK(cmd.e_rad[0] == std::ldexp(1.f, -25));
}

TEST_CASE("fw tick: TDC off gives u2 = 0 and the status bit", "[firmware]") {
  const OwnedTable t = hand_table(4, 1);
  Controller c;
  Settings s;
  s.tdc_enabled = false;
  REQUIRE(c.init(t.view(), s) == TableError::kOk);
  for (int k = 0; k < 6; ++k) {
    const Command cmd = c.tick(meas(0.9f + 0.01f * float(k), 0.5f, std::uint64_t(k + 1)), 1e-3f);
    for (int j = 0; j < J; ++j) {
      CHECK(cmd.u2_v[j] == 0.f);
      CHECK(cmd.V_v[j] == cmd.V_d_v[j] - cmd.u1_v[j]);
    }
    CHECK((cmd.status & kStatusTdcOff) != 0u);
  }
  c.set_tdc_enabled(true);
  const Command on = c.tick(meas(0.95f, 0.2f, 10), 1e-3f);
  CHECK(on.u2_v[0] != 0.f);
  CHECK((on.status & kStatusTdcOff) == 0u);
}

TEST_CASE("fw init: rejects each kind of bad table", "[firmware]") {
  const OwnedTable good = make_random_table(12, 3, 1u);
  struct Case {
    const char* what;
    TableError want;
    void (*mutate)(OwnedTable&);
  };
  const Case cases[] = {
      {"magic", TableError::kBadMagic, [](OwnedTable& t) { t.header.magic ^= 1u; }},
      {"version", TableError::kBadVersion, [](OwnedTable& t) { t.header.format_version = 1u; }},
      {"estimator kind", TableError::kBadEstimator, [](OwnedTable& t) { t.header.estimator.estimator = 3u; }},
      {"current lag kind", TableError::kBadEstimator, [](OwnedTable& t) { t.header.estimator.current_lag = 3u; }},
      {"delay 2", TableError::kBadEstimator, [](OwnedTable& t) { t.header.estimator.actuation_delay_steps = 2u; }},
      {"filter beta 0", TableError::kBadEstimator,
       [](OwnedTable& t) {
         t.header.estimator.estimator = static_cast<std::uint32_t>(Estimator::kFiltered);
         t.header.estimator.tde_beta = 0.f;
       }},
      {"lag without resistance", TableError::kBadEstimator,
       [](OwnedTable& t) {
         t.header.estimator.current_lag = static_cast<std::uint32_t>(CurrentLag::kModel);
         t.header.estimator.R_a_ohm[1] = 0.f;
       }},
      {"observer gain NaN", TableError::kBadEstimator,
       [](OwnedTable& t) { t.header.estimator.observer_gain[2][1] = std::numeric_limits<float>::quiet_NaN(); }},
      {"zero steps", TableError::kZeroSteps, [](OwnedTable& t) { t.header.n_steps = 0u; }},
      {"stride 0", TableError::kBadStride, [](OwnedTable& t) { t.header.stride = 0u; }},
      {"stride not dividing N", TableError::kBadStride,
       [](OwnedTable& t) { t.header.stride = 5u; }},
      {"n_stored mismatch", TableError::kStoredCountMismatch,
       [](OwnedTable& t) { t.header.n_stored = 3u; }},
      {"interpolation", TableError::kBadInterpolation,
       [](OwnedTable& t) { t.header.interpolation = 7u; }},
      {"sigma 0", TableError::kBadSigma, [](OwnedTable& t) { t.header.sigma_s = 0.f; }},
      {"sigma NaN", TableError::kBadSigma,
       [](OwnedTable& t) { t.header.sigma_s = std::numeric_limits<float>::quiet_NaN(); }},
      {"v_max negative", TableError::kBadVoltageLimit,
       [](OwnedTable& t) { t.header.v_max_v = -1.f; }},
      {"crc", TableError::kCrcMismatch, [](OwnedTable& t) { t.steps[2].K[5] += 1.f; }},
      {"crc field", TableError::kCrcMismatch, [](OwnedTable& t) { t.header.data_crc32 ^= 4u; }},
      {"non-finite data", TableError::kNonFiniteData,
       [](OwnedTable& t) {
         t.steps[1].A_lower[4] = std::numeric_limits<float>::infinity();
         t.seal();
       }},
  };
  for (const Case& k : cases) {
    INFO(k.what);
    OwnedTable bad = good;
    k.mutate(bad);
    Controller c;
    CHECK(c.init(bad.view()) == k.want);
    CHECK(c.faults() == kFaultInvalidTable);
    const Command cmd = c.tick(meas(0.5f, 0.1f, 1), 1e-3f);
    for (int j = 0; j < J; ++j) CHECK(cmd.V_v[j] == 0.f);
    CHECK(cmd.faults == kFaultInvalidTable);
    c.reset();  // does not clear an invalid table
    CHECK(c.faults() == kFaultInvalidTable);
    CHECK(std::string(table_error_name(k.want)) != "unknown");
    CHECK(c.init(good.view()) == TableError::kOk);  // a good table does
    CHECK(c.ok());
  }
  Controller c;
  CHECK(c.init(GainTable{nullptr, nullptr, nullptr}) == TableError::kNullPointer);
  CHECK(std::string(table_error_name(TableError::kCrcMismatch)) == "crc_mismatch");
}

TEST_CASE("fw faults: stable codes", "[firmware]") {
  // The wire/log values; changing one is a protocol break.
  CHECK(kFaultInvalidTable == 0x01u);
  CHECK(kFaultNotInitialized == 0x02u);
  CHECK(kFaultNonFiniteMeasurement == 0x04u);
  CHECK(kFaultStaleMeasurement == 0x08u);
  CHECK(kFaultDeadlineMissed == 0x10u);
  CHECK(kFaultFeedbackMissing == 0x20u);
  CHECK(kFaultHalError == 0x40u);
  CHECK(kFaultNonFinitePeriod == 0x80u);
  CHECK(static_cast<int>(TableError::kCrcMismatch) == 10);
  CHECK(std::string(fault_name(kFaultStaleMeasurement)) == "stale_measurement");
}

namespace {

// Runs a few good ticks, then `bad` (which must fault with `want`), then checks the
// fault latches (0 V on good input) until reset(), and that reset restarts the TDC
// history (the first tick after reset equals the first tick of a fresh controller).
template <class Bad>
void check_latch(std::uint32_t want, Bad bad, Settings s = Settings{}) {
  const OwnedTable t = hand_table(4, 1);
  Controller c;
  REQUIRE(c.init(t.view(), s) == TableError::kOk);
  std::uint64_t ts = 1000;
  for (int k = 0; k < 3; ++k) REQUIRE(c.tick(meas(0.9f, 0.5f, ts += 1000), 1e-3f).faults == 0u);
  const Command f = bad(c, ts);
  CHECK(f.faults == want);
  CHECK(c.faults() == want);
  for (int j = 0; j < J; ++j) CHECK(f.V_v[j] == 0.f);
  for (int k = 0; k < 5; ++k) {
    const Command g = c.tick(meas(0.9f, 0.5f, ts += 1000), 1e-3f);
    CHECK(g.faults == want);
    for (int j = 0; j < J; ++j) CHECK(g.V_v[j] == 0.f);
  }
  c.reset();
  CHECK(c.ok());
  Controller fresh;
  REQUIRE(fresh.init(t.view(), s) == TableError::kOk);
  const Command r = c.tick(meas(0.9f, 0.5f, 5), 1e-3f);  // timestamps may restart
  const Command w = fresh.tick(meas(0.9f, 0.5f, 5), 1e-3f);
  CHECK(r.faults == 0u);
  for (int j = 0; j < J; ++j) {
    CHECK(r.u2_v[j] == w.u2_v[j]);
    CHECK(r.V_v[j] == w.V_v[j]);
  }
}

}  // namespace

TEST_CASE("fw faults: non-finite measurement latches until reset", "[firmware]") {
  for (float badv : {std::numeric_limits<float>::quiet_NaN(),
                     std::numeric_limits<float>::infinity()}) {
    check_latch(kFaultNonFiniteMeasurement, [badv](Controller& c, std::uint64_t& ts) {
      Measurement m = meas(0.9f, 0.5f, ts += 1000);
      m.qd_radps[2] = badv;
      return c.tick(m, 1e-3f);
    });
  }
}

TEST_CASE("fw faults: stale measurement latches until reset", "[firmware]") {
  check_latch(kFaultStaleMeasurement,
              [](Controller& c, std::uint64_t& ts) { return c.tick(meas(0.9f, 0.5f, ts), 1e-3f); });
}

TEST_CASE("fw faults: missed deadline latches; tolerance is a setting", "[firmware]") {
  Settings s;
  s.deadline_tolerance_s = 2e-4f;
  check_latch(kFaultDeadlineMissed,
              [](Controller& c, std::uint64_t& ts) {
                return c.tick(meas(0.9f, 0.5f, ts += 1000), 1.25e-3f);
              },
              s);
  check_latch(kFaultNonFinitePeriod, [](Controller& c, std::uint64_t& ts) {
    return c.tick(meas(0.9f, 0.5f, ts += 1000), std::numeric_limits<float>::quiet_NaN());
  });
  // Within tolerance: no fault.
  const OwnedTable t = hand_table(4, 1);
  Controller c;
  REQUIRE(c.init(t.view(), s) == TableError::kOk);
  c.tick(meas(1.f, 0.f, 1), 1e-3f);
  CHECK(c.tick(meas(1.f, 0.f, 2), 1.19e-3f).faults == 0u);
  // check_deadline = false ignores the period (offline replay).
  Settings off;
  off.check_deadline = false;
  REQUIRE(c.init(t.view(), off) == TableError::kOk);
  c.tick(meas(1.f, 0.f, 1), 1e-3f);
  CHECK(c.tick(meas(1.f, 0.f, 2), 1.f).faults == 0u);
}

TEST_CASE("fw faults: missing feedback and explicit latch", "[firmware]") {
  check_latch(kFaultFeedbackMissing,
              [](Controller& c, std::uint64_t&) { return c.tick_without_measurement(); });
  check_latch(kFaultHalError, [](Controller& c, std::uint64_t& ts) {
    c.latch_fault(kFaultHalError);
    return c.tick(meas(0.9f, 0.5f, ts += 1000), 1e-3f);
  });
}

TEST_CASE("fw faults: tick before init commands 0 V", "[firmware]") {
  Controller c;
  CHECK(c.faults() == kFaultNotInitialized);
  const Command cmd = c.tick(meas(0.5f, 0.f, 1), 1e-3f);
  CHECK(cmd.faults == kFaultNotInitialized);
  for (int j = 0; j < J; ++j) CHECK(cmd.V_v[j] == 0.f);
  c.reset();
  CHECK(c.faults() == kFaultNotInitialized);
}
