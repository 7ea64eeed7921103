// Controller core: tick math against hand-computed cases and an independent double
// reference, TDC cancellation on a linear plant, saturation bound, phase wrap,
// interpolation, table validation (including the joint count), fault latching.
//
// Every case that is not about one joint count runs for 1, 3 (the paper's arm), 6 and
// 7 joints: the core is one template, instantiated once per count (joints.hpp).
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "repetita/firmware/controller.hpp"
#include "repetita/firmware/testing/synthetic_table.hpp"

using namespace repetita::fw;
using repetita::fw::testing::make_random_table;
using repetita::fw::testing::make_zero_table;
using repetita::fw::testing::OwnedTable;

// The joint counts the generic cases run for.
#define FW_JOINT_COUNTS JointCount<1>, JointCount<3>, JointCount<6>, JointCount<7>

namespace {

template <int N>
Measurement<N> meas(float q, float qd, std::uint64_t t_ns) {
  Measurement<N> m{};
  for (int j = 0; j < N; ++j) {
    m.q_rad[j] = q;
    m.qd_radps[j] = qd;
  }
  m.timestamp_ns = t_ns;
  return m;
}

// ---- Independent double-precision reference of the law (loops, no Eigen) ----
template <int N>
struct RefStep {
  double q_d[N], qd_d[N], K[N * 2 * N], V_d[N], P[N * N], A[N * N], B[N * N];
};

template <int N>
RefStep<N> ref_values(const OwnedTable<N>& t, std::uint32_t phase) {
  const std::uint32_t stride = t.header.stride, n = t.header.n_stored;
  const std::uint32_t s0 = phase / stride, s1 = (s0 + 1) % n;
  const double f = t.header.interpolation == 1u ? double(phase % stride) / double(stride) : 0.0;
  const TableStep<N>&a = t.steps[s0], &b = t.steps[s1];
  auto L = [f](float x, float y) { return (1.0 - f) * double(x) + f * double(y); };
  RefStep<N> r{};
  for (int i = 0; i < N; ++i) {
    r.q_d[i] = L(a.q_d_rad[i], b.q_d_rad[i]);
    r.qd_d[i] = L(a.qd_d_radps[i], b.qd_d_radps[i]);
    r.V_d[i] = L(a.V_d_v[i], b.V_d_v[i]);
  }
  for (int i = 0; i < N * 2 * N; ++i) r.K[i] = L(a.K[i], b.K[i]);
  for (int i = 0; i < N * N; ++i) {
    r.P[i] = L(a.pinvB_lower[i], b.pinvB_lower[i]);
    r.A[i] = L(a.A_lower[i], b.A_lower[i]);
    r.B[i] = L(a.B_lower[i], b.B_lower[i]);
  }
  return r;
}

template <int N>
struct RefController {
  const OwnedTable<N>* t;
  bool tdc = true;
  std::uint32_t k = 0;
  bool first = true;
  double x_prev[2 * N] = {}, u_prev[N] = {};
  struct Out {
    double V[N], u1[N], u2[N], x[2 * N];
    bool sat;
  };

  Out tick(const Measurement<N>& m) {
    const std::uint32_t n_steps = t->header.n_steps;
    const double vmax = t->header.v_max_v;
    const RefStep<N> cur = ref_values(*t, k);
    const RefStep<N> prev = ref_values(*t, (k + n_steps - 1) % n_steps);
    Out o{};
    for (int j = 0; j < N; ++j) {
      o.x[j] = cur.q_d[j] - double(m.q_rad[j]);
      o.x[N + j] = cur.qd_d[j] - double(m.qd_radps[j]);
    }
    if (first) {
      std::copy(o.x, o.x + 2 * N, x_prev);
      std::fill(u_prev, u_prev + N, 0.0);
    }
    double pred[N];
    for (int i = 0; i < N; ++i) {
      pred[i] = -o.x[N + i];
      for (int c = 0; c < N; ++c)
        pred[i] += prev.A[i * N + c] * x_prev[N + c] + prev.B[i * N + c] * u_prev[c];
    }
    o.sat = false;
    for (int i = 0; i < N; ++i) {
      o.u1[i] = 0.0;
      for (int c = 0; c < 2 * N; ++c) o.u1[i] -= cur.K[i * 2 * N + c] * o.x[c];
      o.u2[i] = 0.0;
      if (tdc)
        for (int c = 0; c < N; ++c) o.u2[i] += cur.P[i * N + c] * pred[c];
      const double Vd = cur.V_d[i], V = Vd - (o.u1[i] + o.u2[i]);
      o.V[i] = std::clamp(V, -vmax, vmax);
      o.sat = o.sat || o.V[i] != V;
      u_prev[i] = Vd - o.V[i];  // applied
    }
    std::copy(o.x, o.x + 2 * N, x_prev);
    first = false;
    k = (k + 1) % n_steps;
    return o;
  }
};

// Agreement of float32 with the double reference, relative to the terms' magnitude.
bool near(double got, double want, double scale) {
  return std::abs(got - want) <= 2e-5 * (1.0 + std::abs(want) + scale);
}

template <int N>
OwnedTable<N> hand_table(std::uint32_t n_steps, std::uint32_t stride) {
  OwnedTable<N> t = make_zero_table<N>(n_steps, stride, 1e-3f, 40.f);
  for (std::size_t s = 0; s < t.steps.size(); ++s) {
    TableStep<N>& st = t.steps[s];
    for (int j = 0; j < N; ++j) {
      st.q_d_rad[j] = 1.f;
      st.qd_d_radps[j] = 0.f;
      st.V_d_v[j] = 5.f + float(s);  // distinct per stored step: shows the phase
      st.K[j * 2 * N + j] = 1.f;
      st.K[j * 2 * N + N + j] = 2.f;
      st.pinvB_lower[j * N + j] = 2.f;
      st.A_lower[j * N + j] = 0.5f;
      st.B_lower[j * N + j] = 0.25f;
    }
  }
  t.seal();
  return t;
}

// The voltage-limit status bits of motors 0 .. N-1.
template <int N>
constexpr std::uint32_t all_voltage_limits() {
  std::uint32_t b = 0u;
  for (int j = 0; j < N; ++j) b |= status_voltage_limit(j);
  return b;
}

}  // namespace

TEMPLATE_TEST_CASE("fw tick: hand-computed first and second tick", "[firmware]", FW_JOINT_COUNTS) {
  constexpr int N = TestType::value;
  const OwnedTable<N> t = hand_table<N>(4, 1);
  Controller<N> c;
  REQUIRE(c.init(t.view()) == TableError::kOk);
  // q = 0.9, qd = 0.5: e = 0.1, ed = -0.5. u1 = -(1*0.1 + 2*(-0.5)) = 0.9.
  // First tick: x_{-1} = x_0, u_{-1} = 0: u2 = 2*(0.5*(-0.5) - (-0.5)) = 0.5.
  // u = 1.4, V = V_d,0 - u = 5 - 1.4 = 3.6.
  Command<N> a = c.tick(meas<N>(0.9f, 0.5f, 1000), 1e-3f);
  for (int j = 0; j < N; ++j) {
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
  Command<N> b = c.tick(meas<N>(1.0f, 0.1f, 2000), 1e-3f);
  for (int j = 0; j < N; ++j) {
    CHECK(b.u1_v[j] == Approx(0.2).epsilon(1e-6));
    CHECK(b.u2_v[j] == Approx(0.4).epsilon(1e-5));
    CHECK(b.V_v[j] == Approx(5.4).epsilon(1e-6));
  }
  CHECK(b.phase == 1u);
}

TEMPLATE_TEST_CASE("fw tick: saturation keeps the applied input in the TDC history", "[firmware]",
                   FW_JOINT_COUNTS) {
  constexpr int N = TestType::value;
  OwnedTable<N> t = hand_table<N>(4, 1);
  t.header.v_max_v = 3.f;
  t.seal();
  Controller<N> c;
  REQUIRE(c.init(t.view()) == TableError::kOk);
  // As above: V would be 3.6, clamped to 3, so u_0 applied = 5 - 3 = 2 (not 1.4).
  Command<N> a = c.tick(meas<N>(0.9f, 0.5f, 1000), 1e-3f);
  CHECK(a.saturated);
  // Every motor's voltage-limit bit (for N = 3: status & 0x7 == 0x7), and none of a
  // motor the arm does not have.
  CHECK((a.status & kStatusVoltageLimitAny) == all_voltage_limits<N>());
  for (int j = 0; j < N; ++j) CHECK(a.V_v[j] == 3.f);
  // pred = 0.5*(-0.5) + 0.25*2 = 0.25; u2 = 2*(0.25 + 0.1) = 0.7; V = 6 - 0.9 = 5.1 -> 3.
  Command<N> b = c.tick(meas<N>(1.0f, 0.1f, 2000), 1e-3f);
  for (int j = 0; j < N; ++j) CHECK(b.u2_v[j] == Approx(0.7).epsilon(1e-5));
}

TEMPLATE_TEST_CASE("fw tick: matches an independent double reference (stride 1, 2, 5; random)",
                   "[firmware]", FW_JOINT_COUNTS) {
  constexpr int N = TestType::value;
  int clamped_ticks = 0, linear_ticks = 0;  // over the whole case: both paths must be compared
  for (std::uint32_t stride : {1u, 2u, 5u}) {
    for (bool tdc : {true, false}) {
      OwnedTable<N> t = make_random_table<N>(20, stride, 7u + stride);
      Controller<N> c;
      Settings s;
      s.tdc_enabled = tdc;
      REQUIRE(c.init(t.view(), s) == TableError::kOk);
      RefController<N> ref{&t};
      ref.tdc = tdc;
      std::mt19937 rng(42u + stride);
      std::uniform_real_distribution<float> du(-1.f, 1.f);
      int saturated = 0;
      for (int k = 0; k < 50; ++k) {  // 2.5 periods: wraps twice
        const auto p = static_cast<std::uint32_t>(k % 20);
        const TableStep<N>& st = t.steps[p / stride];
        Measurement<N> m{};
        for (int j = 0; j < N; ++j) {
          m.q_rad[j] = st.q_d_rad[j] + 1e-4f * du(rng);
          m.qd_radps[j] = st.qd_d_radps[j] + 1e-3f * du(rng);
        }
        m.timestamp_ns = std::uint64_t(k + 1) * 1000000u;
        const Command<N> got = c.tick(m, 1e-3f);
        const typename RefController<N>::Out want = ref.tick(m);
        REQUIRE(got.faults == 0u);
        CHECK(got.phase == p);
        CHECK(got.saturated == want.sat);
        saturated += want.sat;
        for (int j = 0; j < N; ++j) {
          INFO("N " << N << " stride " << stride << " tdc " << tdc << " k " << k << " j " << j);
          CHECK(near(got.e_rad[j], want.x[j], 0.0));
          CHECK(near(got.ed_radps[j], want.x[N + j], 0.0));
          CHECK(near(got.u1_v[j], want.u1[j], 10.0));
          CHECK(near(got.u2_v[j], want.u2[j], 10.0));
          CHECK(near(got.V_v[j], want.V[j], 10.0));
          if (!tdc) CHECK(got.u2_v[j] == 0.f);
        }
      }
      clamped_ticks += saturated;
      linear_ticks += 50 - saturated;
    }
  }
  INFO("clamped ticks " << clamped_ticks << ", unclamped " << linear_ticks);
  CHECK(clamped_ticks > 0);
  CHECK(linear_ticks > 0);
}

namespace {

// The table of the linear test plant x_{k+1} = A x_k + B u_k (+ B d) of the TDC cases:
// A = [I, s I; 0, A_l], B = [0; b I], K = [k1 I, k2 I], q_d = qd_d = V_d = 0.
template <int N>
OwnedTable<N> linear_plant_table(double s, double b, double k1, double k2, const double (&Al)[N][N]) {
  OwnedTable<N> t = make_zero_table<N>(8, 1, float(s), 1e4f);
  for (TableStep<N>& st : t.steps) {
    for (int i = 0; i < N; ++i) {
      st.K[i * 2 * N + i] = float(k1);
      st.K[i * 2 * N + N + i] = float(k2);
      st.pinvB_lower[i * N + i] = float(1.0 / b);
      st.B_lower[i * N + i] = float(b);
      for (int c2 = 0; c2 < N; ++c2) st.A_lower[i * N + c2] = float(Al[i][c2]);
    }
  }
  t.seal();
  return t;
}

}  // namespace

TEMPLATE_TEST_CASE("fw tick: TDC cancels a constant matched disturbance after one step", "[firmware]",
                   FW_JOINT_COUNTS) {
  constexpr int N = TestType::value;
  // Linear test plant in error coordinates, constant A, B (double):
  //   x_{k+1} = A x_k + B u_k + B d,  A = [I, s I; 0, A_l], B = [0; B_l].
  // With TDC, u2_k = -d from k = 1 on, so from x_1 the loop is the disturbance-free
  // x_{k+1} = (A - B K) x_k.
  // For N = 3 the plant, d and x_0 are the original 3-joint case exactly:
  //   A_l = {{1, 1/128, 0}, {0, 1, -1/128}, {0, 0, 1}}, d = {0.8, -1.5, 2.25},
  //   x_0 = {0.02, -0.01, 0.015, 0, 0.05, -0.02};
  // other counts continue the pattern (coupling to the next joint, alternating sign).
  const double s = 1.0 / 16.0;
  double Al[N][N] = {};
  for (int i = 0; i < N; ++i) {
    Al[i][i] = 1.0;
    if (i + 1 < N) Al[i][i + 1] = (i % 2 == 0) ? 0.0078125 : -0.0078125;
  }
  const double b = 1.0 / 16.0;
  const double k1 = 4.0, k2 = 8.0;
  constexpr double kD[3] = {0.8, -1.5, 2.25};
  constexpr double kE0[3] = {0.02, -0.01, 0.015};
  constexpr double kEd0[3] = {0.0, 0.05, -0.02};
  double d[N];
  double x0[2 * N];
  for (int j = 0; j < N; ++j) {
    const double scale = 1.0 + 0.1 * double(j / 3);
    d[j] = kD[j % 3] * scale;
    x0[j] = kE0[j % 3] * scale;
    x0[N + j] = kEd0[j % 3] * scale;
  }
  // q_d = qd_d = 0, V_d = 0: measurement q = -e, qd = -ed
  const OwnedTable<N> t = linear_plant_table<N>(s, b, k1, k2, Al);

  auto plant_step = [&](double* x, const double* u, const double* dist) {
    double nx[2 * N];
    for (int i = 0; i < N; ++i) {
      nx[i] = x[i] + s * x[N + i];
      nx[N + i] = 0.0;
      for (int c2 = 0; c2 < N; ++c2) nx[N + i] += Al[i][c2] * x[N + c2];
      nx[N + i] += b * (u[i] + dist[i]);
    }
    std::copy(nx, nx + 2 * N, x);
  };

  for (bool tdc : {true, false}) {
    Controller<N> c;
    Settings set;
    set.tdc_enabled = tdc;
    REQUIRE(c.init(t.view(), set) == TableError::kOk);
    double x[2 * N];
    std::copy(x0, x0 + 2 * N, x);
    double x_free[2 * N] = {};  // disturbance-free LQ loop, started from x_1
    double max_dev = 0.0, final_err = 0.0;
    for (int k = 0; k < 400; ++k) {
      Measurement<N> m{};
      for (int j = 0; j < N; ++j) {
        m.q_rad[j] = float(-x[j]);
        m.qd_radps[j] = float(-x[N + j]);
      }
      m.timestamp_ns = std::uint64_t(k + 1) * 62500000u;
      const Command<N> cmd = c.tick(m, float(s));
      REQUIRE(cmd.faults == 0u);
      double u[N];
      for (int j = 0; j < N; ++j) u[j] = -double(cmd.V_v[j]);  // u = V_d - V, V_d = 0
      if (tdc && k >= 1)
        for (int j = 0; j < N; ++j) CHECK(cmd.u2_v[j] == Approx(-d[j]).margin(1e-4));
      if (k == 1) std::copy(x, x + 2 * N, x_free);
      if (k >= 1) {
        for (int i = 0; i < 2 * N; ++i) max_dev = std::max(max_dev, std::abs(x[i] - x_free[i]));
        double uf[N];
        const double zero[N] = {};
        for (int j = 0; j < N; ++j) uf[j] = -(k1 * x_free[j] + k2 * x_free[N + j]);
        plant_step(x_free, uf, zero);
      }
      plant_step(x, u, d);
      final_err = 0.0;
      for (int j = 0; j < N; ++j) final_err = std::max(final_err, std::abs(x[j]));
    }
    INFO("N " << N << " tdc " << tdc << " max_dev " << max_dev << " final_err " << final_err);
    if (tdc) {
      CHECK(max_dev < 1e-5);     // follows the disturbance-free loop
      CHECK(final_err < 1e-6);   // and converges like it
    } else {
      CHECK(max_dev > 1e-2);     // without TDC the disturbance shows
      CHECK(final_err > 1e-2);   // steady offset b d / (b k1)
    }
  }
}

TEMPLATE_TEST_CASE("fw tick: |V| <= v_max for random states", "[firmware]", FW_JOINT_COUNTS) {
  constexpr int N = TestType::value;
  const OwnedTable<N> t = make_random_table<N>(50, 5, 3u, 1e-3f, 40.f);
  Controller<N> c;
  REQUIRE(c.init(t.view()) == TableError::kOk);
  std::mt19937 rng(5u);
  std::uniform_real_distribution<float> q(-4.f, 4.f), qd(-20.f, 20.f);
  int saturated = 0;
  for (int k = 0; k < 2000; ++k) {
    Measurement<N> m{};
    for (int j = 0; j < N; ++j) {
      m.q_rad[j] = q(rng);
      m.qd_radps[j] = qd(rng);
    }
    m.timestamp_ns = std::uint64_t(k + 1);
    const Command<N> cmd = c.tick(m, 1e-3f);
    REQUIRE(cmd.faults == 0u);
    bool any = false;
    for (int j = 0; j < N; ++j) {
      REQUIRE(std::abs(cmd.V_v[j]) <= 40.f);
      const float unclamped = cmd.V_d_v[j] - (cmd.u1_v[j] + cmd.u2_v[j]);
      const bool sat = std::abs(unclamped) > 40.f;
      CHECK(((cmd.status & status_voltage_limit(j)) != 0u) == sat);
      if (!sat) CHECK(cmd.V_v[j] == unclamped);
      any = any || sat;
    }
    CHECK((cmd.status & kStatusVoltageLimitAny & ~all_voltage_limits<N>()) == 0u);
    CHECK(cmd.saturated == any);
    saturated += any;
  }
  CHECK(saturated > 100);  // the bound was actually exercised
}

TEMPLATE_TEST_CASE("fw tick: phase wraps at N and reset restarts it", "[firmware]", FW_JOINT_COUNTS) {
  constexpr int N = TestType::value;
  const OwnedTable<N> t = hand_table<N>(4, 1);  // V_d,k = 5 + k shows the phase
  Controller<N> c;
  REQUIRE(c.init(t.view()) == TableError::kOk);
  for (int k = 0; k < 9; ++k) {
    const Command<N> cmd = c.tick(meas<N>(1.f, 0.f, std::uint64_t(k + 1)), 1e-3f);
    CHECK(cmd.phase == std::uint32_t(k % 4));
    for (int j = 0; j < N; ++j) CHECK(cmd.V_d_v[j] == 5.f + float(k % 4));
  }
  c.reset(2u);
  CHECK(c.tick(meas<N>(1.f, 0.f, 1), 1e-3f).phase == 2u);
  CHECK(c.tick(meas<N>(1.f, 0.f, 2), 1e-3f).phase == 3u);
  CHECK(c.tick(meas<N>(1.f, 0.f, 3), 1e-3f).phase == 0u);
}

TEMPLATE_TEST_CASE("fw table: stride > 1 interpolates linearly with wrap; hold holds", "[firmware]",
                   FW_JOINT_COUNTS) {
  constexpr int N = TestType::value;
  for (Interpolation mode : {Interpolation::kLinear, Interpolation::kHold}) {
    OwnedTable<N> t = make_random_table<N>(12, 4, 11u);  // 3 stored steps
    t.header.interpolation = static_cast<std::uint32_t>(mode);
    t.seal();
    Controller<N> c;
    REQUIRE(c.init(t.view()) == TableError::kOk);
    for (std::uint32_t p = 0; p < 12; ++p) {
      TableStep<N> got;
      table_values_at(t.view(), p, got);
      const std::uint32_t s0 = p / 4, s1 = (s0 + 1) % 3;  // 2 -> 0 at the period end
      const double f = mode == Interpolation::kLinear ? (p % 4) / 4.0 : 0.0;
      const TableStep<N>&a = t.steps[s0], &b = t.steps[s1];
      // A_lower's off-diagonal entries (~1e-3) can interpolate to ~1e-6 for the larger
      // counts' random tables, where float32 cancellation is ~1e-10 absolute: an
      // absolute margin there. The 3-joint case keeps its purely relative tolerance.
      constexpr double kAMargin = N == 3 ? 0.0 : 1e-9;
      for (int j = 0; j < N; ++j) {
        CHECK(got.q_d_rad[j] == Approx((1 - f) * a.q_d_rad[j] + f * b.q_d_rad[j]).epsilon(1e-6));
        CHECK(got.qd_d_radps[j] ==
              Approx((1 - f) * a.qd_d_radps[j] + f * b.qd_d_radps[j]).epsilon(1e-6).margin(1e-7));
      }
      for (int i = 0; i < N * 2 * N; ++i)
        CHECK(got.K[i] == Approx((1 - f) * a.K[i] + f * b.K[i]).epsilon(1e-6).margin(1e-4));
      for (int i = 0; i < N * N; ++i) {
        CHECK(got.A_lower[i] ==
              Approx((1 - f) * a.A_lower[i] + f * b.A_lower[i]).epsilon(1e-6).margin(kAMargin));
        CHECK(got.B_lower[i] ==
              Approx((1 - f) * a.B_lower[i] + f * b.B_lower[i]).epsilon(1e-5).margin(1e-9));
        CHECK(got.pinvB_lower[i] ==
              Approx((1 - f) * a.pinvB_lower[i] + f * b.pinvB_lower[i]).epsilon(1e-6).margin(1e-4));
      }
      // The tick's error uses the interpolated q_d and its V_d the interpolated V_d.
      const Command<N> cmd = c.tick(meas<N>(1.f, 0.f, p + 1u), 1e-3f);
      for (int j = 0; j < N; ++j) {
        const double qd_ref = (1 - f) * a.q_d_rad[j] + f * b.q_d_rad[j];
        CHECK(cmd.e_rad[j] == Approx(qd_ref - 1.0).margin(1e-6));
        CHECK(cmd.V_d_v[j] == Approx((1 - f) * a.V_d_v[j] + f * b.V_d_v[j]).margin(1e-5));
      }
    }
  }
}

TEMPLATE_TEST_CASE("fw tick: the error is formed without rounding q_d at the 1-rad scale",
                   "[firmware]", FW_JOINT_COUNTS) {
  constexpr int N = TestType::value;
  // q_d goes from 1.0 to 1.0 + 2^-23 (one ulp) over a stride of 4; at f = 1/4 and
  // q = 1.0 the error is 2^-25. Interpolating q_d first would round 1 + 2^-25 to 1.0
  // and give e = 0; forming (q_d[s] - q) + f * delta first keeps it exactly.
  // The last joint too: the error of every joint goes through the same path.
  OwnedTable<N> t = make_zero_table<N>(8, 4, 1e-3f, 40.f);
  t.steps[0].q_d_rad[0] = 1.f;
  t.steps[1].q_d_rad[0] = 1.f + std::ldexp(1.f, -23);
  t.steps[0].q_d_rad[N - 1] = 1.f;
  t.steps[1].q_d_rad[N - 1] = 1.f + std::ldexp(1.f, -23);
  t.seal();
  Controller<N> c;
  REQUIRE(c.init(t.view()) == TableError::kOk);
  c.tick(meas<N>(1.f, 0.f, 1), 1e-3f);                      // phase 0
  const Command<N> cmd = c.tick(meas<N>(1.f, 0.f, 2), 1e-3f);  // phase 1: f = 1/4
  CHECK(cmd.e_rad[0] == std::ldexp(1.f, -25));
  CHECK(cmd.e_rad[N - 1] == std::ldexp(1.f, -25));
}

TEMPLATE_TEST_CASE("fw tick: TDC off gives u2 = 0 and the status bit", "[firmware]", FW_JOINT_COUNTS) {
  constexpr int N = TestType::value;
  const OwnedTable<N> t = hand_table<N>(4, 1);
  Controller<N> c;
  Settings s;
  s.tdc_enabled = false;
  REQUIRE(c.init(t.view(), s) == TableError::kOk);
  for (int k = 0; k < 6; ++k) {
    const Command<N> cmd = c.tick(meas<N>(0.9f + 0.01f * float(k), 0.5f, std::uint64_t(k + 1)), 1e-3f);
    for (int j = 0; j < N; ++j) {
      CHECK(cmd.u2_v[j] == 0.f);
      CHECK(cmd.V_v[j] == cmd.V_d_v[j] - cmd.u1_v[j]);
    }
    CHECK((cmd.status & kStatusTdcOff) != 0u);
  }
  c.set_tdc_enabled(true);
  const Command<N> on = c.tick(meas<N>(0.95f, 0.2f, 10), 1e-3f);
  for (int j = 0; j < N; ++j) CHECK(on.u2_v[j] != 0.f);
  CHECK((on.status & kStatusTdcOff) == 0u);
}

namespace {

// The table errors init() must give, per joint count; indices into the per-joint
// arrays are the 3-joint case's (R_a_ohm[1], observer_gain[2][1], K[5], A_lower[4]),
// folded into range for fewer joints.
template <int N>
struct BadTables {
  static constexpr int kJ1 = N > 1 ? 1 : 0;
  static constexpr int kJ2 = N > 2 ? 2 : N - 1;
  static constexpr int kK = 5 % (2 * N * N);
  static constexpr int kA = 4 % (N * N);
  struct Case {
    const char* what;
    TableError want;
    void (*mutate)(OwnedTable<N>&);
  };
  static constexpr std::uint32_t other_count() { return N == kMaxJoints ? N - 1u : N + 1u; }
};

}  // namespace

TEMPLATE_TEST_CASE("fw init: rejects each kind of bad table", "[firmware]", FW_JOINT_COUNTS) {
  constexpr int N = TestType::value;
  using B = BadTables<N>;
  using Case = typename B::Case;
  const OwnedTable<N> good = make_random_table<N>(12, 3, 1u);
  const Case cases[] = {
      {"magic", TableError::kBadMagic, [](OwnedTable<N>& t) { t.header.magic ^= 1u; }},
      {"version", TableError::kBadVersion, [](OwnedTable<N>& t) { t.header.format_version = 1u; }},
      {"version 2 (no joint count)", TableError::kBadVersion,
       [](OwnedTable<N>& t) { t.header.format_version = 2u; }},
      {"joint count of another arm", TableError::kJointCountMismatch,
       [](OwnedTable<N>& t) { t.header.joint_count = B::other_count(); }},
      {"joint count 0", TableError::kJointCountMismatch, [](OwnedTable<N>& t) { t.header.joint_count = 0u; }},
      {"joint count 8", TableError::kJointCountMismatch, [](OwnedTable<N>& t) { t.header.joint_count = 8u; }},
      {"joint count huge", TableError::kJointCountMismatch,
       [](OwnedTable<N>& t) { t.header.joint_count = 0x80000003u; }},
      {"estimator kind", TableError::kBadEstimator, [](OwnedTable<N>& t) { t.header.law.disturbance = 3u; }},
      {"current lag kind", TableError::kBadEstimator, [](OwnedTable<N>& t) { t.header.law.current_lag = 3u; }},
      {"delay 2", TableError::kBadEstimator, [](OwnedTable<N>& t) { t.header.law.actuation_delay_steps = 2u; }},
      {"filter beta 0", TableError::kBadEstimator,
       [](OwnedTable<N>& t) {
         t.header.law.disturbance = static_cast<std::uint32_t>(DisturbanceEstimator::kFiltered);
         t.header.law.tde_beta = 0.f;
       }},
      {"lag without resistance", TableError::kBadEstimator,
       [](OwnedTable<N>& t) {
         t.header.law.current_lag = static_cast<std::uint32_t>(CurrentLag::kModel);
         t.header.law.R_a_ohm[B::kJ1] = 0.f;
       }},
      {"observer gain NaN", TableError::kBadEstimator,
       [](OwnedTable<N>& t) { t.header.law.observer_gain[B::kJ2][1] = std::numeric_limits<float>::quiet_NaN(); }},
      {"zero steps", TableError::kZeroSteps, [](OwnedTable<N>& t) { t.header.n_steps = 0u; }},
      {"stride 0", TableError::kBadStride, [](OwnedTable<N>& t) { t.header.stride = 0u; }},
      {"stride not dividing N", TableError::kBadStride, [](OwnedTable<N>& t) { t.header.stride = 5u; }},
      {"n_stored mismatch", TableError::kStoredCountMismatch, [](OwnedTable<N>& t) { t.header.n_stored = 3u; }},
      {"interpolation", TableError::kBadInterpolation, [](OwnedTable<N>& t) { t.header.interpolation = 7u; }},
      {"sigma 0", TableError::kBadSigma, [](OwnedTable<N>& t) { t.header.sigma_s = 0.f; }},
      {"sigma NaN", TableError::kBadSigma,
       [](OwnedTable<N>& t) { t.header.sigma_s = std::numeric_limits<float>::quiet_NaN(); }},
      {"v_max negative", TableError::kBadVoltageLimit, [](OwnedTable<N>& t) { t.header.v_max_v = -1.f; }},
      {"crc", TableError::kCrcMismatch, [](OwnedTable<N>& t) { t.steps[2].K[B::kK] += 1.f; }},
      {"crc field", TableError::kCrcMismatch, [](OwnedTable<N>& t) { t.header.data_crc32 ^= 4u; }},
      {"non-finite data", TableError::kNonFiniteData,
       [](OwnedTable<N>& t) {
         t.steps[1].A_lower[B::kA] = std::numeric_limits<float>::infinity();
         t.seal();
       }},
      {"non-finite data, last joint", TableError::kNonFiniteData,
       [](OwnedTable<N>& t) {
         t.steps[3].B_lower[N * N - 1] = std::numeric_limits<float>::quiet_NaN();
         t.seal();
       }},
  };
  for (const Case& k : cases) {
    INFO("N " << N << ": " << k.what);
    OwnedTable<N> bad = good;
    k.mutate(bad);
    Controller<N> c;
    CHECK(c.init(bad.view()) == k.want);
    CHECK(c.faults() == kFaultInvalidTable);
    const Command<N> cmd = c.tick(meas<N>(0.5f, 0.1f, 1), 1e-3f);
    for (int j = 0; j < N; ++j) CHECK(cmd.V_v[j] == 0.f);
    CHECK(cmd.faults == kFaultInvalidTable);
    c.reset();  // does not clear an invalid table
    CHECK(c.faults() == kFaultInvalidTable);
    CHECK(std::string(table_error_name(k.want)) != "unknown");
    CHECK(c.init(good.view()) == TableError::kOk);  // a good table does
    CHECK(c.ok());
  }
  Controller<N> c;
  CHECK(c.init(GainTable<N>{nullptr, nullptr, nullptr}) == TableError::kNullPointer);
  CHECK(std::string(table_error_name(TableError::kCrcMismatch)) == "crc_mismatch");
}

// Format 4: an arm of up to 3 joints reads the stored increments, so init() refuses a
// table without them or with one that is not fl(next - this) bit for bit; a larger arm
// does not read them.
TEMPLATE_TEST_CASE("fw init: checks the stored increments", "[firmware]", FW_JOINT_COUNTS) {
  constexpr int N = TestType::value;
  const OwnedTable<N> good = make_random_table<N>(12, 3, 2u);
  const GainTable<N> view = good.view();
  Controller<N> c;
  if constexpr (!stores_increments(N)) {
    CHECK(view.increments == nullptr);
    CHECK(c.init(view) == TableError::kOk);
  } else {
    REQUIRE(view.increments != nullptr);
    CHECK(c.init(view) == TableError::kOk);
    CHECK(c.init(GainTable<N>{view.header, view.steps, "no increments"}) == TableError::kBadIncrements);
    CHECK(c.faults() == kFaultInvalidTable);
    CHECK(std::string(table_error_name(TableError::kBadIncrements)) == "bad_increments");
    std::vector<TableStep<N>> inc(view.increments, view.increments + good.steps.size());
    const auto refused = [&](const char* what, auto edit) {
      INFO("N " << N << ": " << what);
      std::vector<TableStep<N>> bad = inc;
      edit(bad);
      CHECK(c.init(GainTable<N>{view.header, view.steps, "bad", bad.data()}) == TableError::kBadIncrements);
    };
    refused("one value off by an ulp", [](auto& d) { d[1].K[2 * N - 1] = std::nextafter(d[1].K[2 * N - 1], 1e30f); });
    refused("the last one (wrapping to the first step) off",
            [](auto& d) { d.back().B_lower[N * N - 1] = d.back().B_lower[N * N - 1] * 2.f + 1.f; });
    CHECK(c.init(GainTable<N>{view.header, view.steps, "good", inc.data()}) == TableError::kOk);
    // a value equal in steps 0 and 1: its increment is +0, and -0 is not that
    OwnedTable<N> flat = good;
    flat.steps[1].V_d_v[N - 1] = flat.steps[0].V_d_v[N - 1];
    flat.seal();
    const GainTable<N> fv = flat.view();
    REQUIRE(std::signbit(fv.increments[0].V_d_v[N - 1]) == false);
    std::vector<TableStep<N>> signed_zero(fv.increments, fv.increments + flat.steps.size());
    signed_zero[0].V_d_v[N - 1] = -0.f;
    CHECK(c.init(GainTable<N>{fv.header, fv.steps, "-0", signed_zero.data()}) == TableError::kBadIncrements);
    CHECK(c.init(fv) == TableError::kOk);
  }
}

// A motor that turns against its joint (gear ratio r < 0, the PUMA 560's joints 1 and 3) has a
// negative joint-side back-EMF constant K_b / r; the current-lag law uses it signed.
TEMPLATE_TEST_CASE("fw init: accepts a current-lag table with a negative K_b / r", "[firmware]", FW_JOINT_COUNTS) {
  constexpr int N = TestType::value;
  OwnedTable<N> t = make_random_table<N>(12, 3, 1u);
  t.header.law = testing::valid_law_variant<N>(DisturbanceEstimator::kObserver, CurrentLag::kModel, 0u);
  t.header.law.K_b_over_r[0] = -t.header.law.K_b_over_r[0];
  t.seal();
  Controller<N> c;
  REQUIRE(c.init(t.view()) == TableError::kOk);
  const Command<N> cmd = c.tick(meas<N>(0.5f, 0.1f, 1), 1e-3f);
  CHECK(cmd.faults == 0u);
  for (int j = 0; j < N; ++j) CHECK(std::isfinite(cmd.V_v[j]));
}

namespace {

// init() on a table whose header says another joint count: refused with
// kJointCountMismatch, and tick() then commands 0 V with kFaultInvalidTable, however
// good the rest of the table is (and a good table of the right count recovers).
template <int N>
void check_refused_count(const GainTable<N>& table, const GainTable<N>& good) {
  Controller<N> c;
  CHECK(c.init(table) == TableError::kJointCountMismatch);
  CHECK(c.faults() == kFaultInvalidTable);
  CHECK_FALSE(c.ok());
  for (std::uint64_t k = 0; k < 3; ++k) {
    const Command<N> cmd = c.tick(meas<N>(0.5f, 0.1f, k + 1u), 1e-3f);
    for (int j = 0; j < N; ++j) CHECK(cmd.V_v[j] == 0.f);
    CHECK(cmd.faults == kFaultInvalidTable);
  }
  c.reset();
  CHECK(c.faults() == kFaultInvalidTable);
  // A controller that was running is stopped by it too.
  Controller<N> running;
  REQUIRE(running.init(good) == TableError::kOk);
  REQUIRE(running.tick(meas<N>(0.9f, 0.f, 1u), 1e-3f).faults == 0u);
  CHECK(running.init(table) == TableError::kJointCountMismatch);
  const Command<N> off = running.tick(meas<N>(0.9f, 0.f, 2u), 1e-3f);
  for (int j = 0; j < N; ++j) CHECK(off.V_v[j] == 0.f);
  CHECK(off.faults == kFaultInvalidTable);
  CHECK(running.init(good) == TableError::kOk);
  CHECK(running.ok());
  CHECK(std::string(table_error_name(TableError::kJointCountMismatch)) == "joint_count_mismatch");
}

}  // namespace

TEST_CASE("fw init: refuses a table made for another joint count", "[firmware]") {
  const OwnedTable<3> good3 = make_random_table<3>(12, 3, 1u);
  SECTION("a Controller<3> and a 3-joint table whose header says 4") {
    OwnedTable<3> t = good3;
    t.header.joint_count = 4u;
    check_refused_count<3>(t.view(), good3.view());
  }
  SECTION("a Controller<3> reading the header of a real 4-joint table") {
    // A 4-joint table's header as the 3-joint core reads it from flash: the fields up
    // to joint_count have the same layout in every format-3 header.
    const OwnedTable<4> t4 = make_random_table<4>(12, 3, 1u);
    static_assert(sizeof(TableHeader<4>) > sizeof(TableHeader<3>));
    TableHeader<3> h3{};
    std::memcpy(&h3, &t4.header, sizeof h3);
    REQUIRE(h3.joint_count == 4u);
    check_refused_count<3>(GainTable<3>{&h3, good3.steps.data(), "four"}, good3.view());
  }
  SECTION("a Controller<6> and a 6-joint table marked 3") {
    const OwnedTable<6> good6 = make_random_table<6>(12, 3, 1u);
    OwnedTable<6> t = good6;
    t.header.joint_count = 3u;
    check_refused_count<6>(t.view(), good6.view());
  }
  SECTION("a Controller<3> reading the header of a real 6-joint table") {
    const OwnedTable<6> t6 = make_random_table<6>(12, 3, 1u);
    TableHeader<3> h3{};
    std::memcpy(&h3, &t6.header, sizeof h3);
    REQUIRE(h3.joint_count == 6u);
    check_refused_count<3>(GainTable<3>{&h3, good3.steps.data(), "six"}, good3.view());
  }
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
  CHECK(kFaultNonFiniteCommand == 0x100u);
  CHECK(kFaultCurrentMissing == 0x200u);
  CHECK(kFaultBusConflict == 0x400u);
  CHECK(kFaultFollowingError == 0x800u);
  CHECK(kFaultPositionLimit == 0x1000u);
  CHECK(std::string(fault_name(kFaultFollowingError)) == "following_error");
  CHECK(static_cast<int>(TableError::kCrcMismatch) == 10);
  CHECK(static_cast<int>(TableError::kBadEstimator) == 12);
  CHECK(static_cast<int>(TableError::kJointCountMismatch) == 13);
  CHECK(std::string(fault_name(kFaultStaleMeasurement)) == "stale_measurement");
  CHECK(std::string(table_error_name(TableError::kJointCountMismatch)) == "joint_count_mismatch");
  // Status word: bit j is motor j's voltage limit (j < kMaxJoints), then TDC off.
  for (int j = 0; j < kMaxJoints; ++j) CHECK(status_voltage_limit(j) == (1u << j));
  CHECK(kStatusVoltageLimitAny == 0x7Fu);
  CHECK(kStatusTdcOff == 0x100u);
  CHECK(kStatusPredicted == 0x200u);
  CHECK((kStatusVoltageLimitAny & kStatusTdcOff) == 0u);
  CHECK(static_cast<int>(TableError::kBadIncrements) == 14);
  CHECK(kTableFormatVersion == 4u);  // 4: the stored increments (table.hpp)
}

namespace {

// Runs a few good ticks, then `bad` (which must fault with `want`), then checks the
// fault latches (0 V on good input) until reset(), and that reset restarts the TDC
// history (the first tick after reset equals the first tick of a fresh controller).
template <int N, class Bad>
void check_latch(std::uint32_t want, Bad bad, Settings s = Settings{}) {
  const OwnedTable<N> t = hand_table<N>(4, 1);
  Controller<N> c;
  REQUIRE(c.init(t.view(), s) == TableError::kOk);
  std::uint64_t ts = 1000;
  for (int k = 0; k < 3; ++k) REQUIRE(c.tick(meas<N>(0.9f, 0.5f, ts += 1000), 1e-3f).faults == 0u);
  const Command<N> f = bad(c, ts);
  CHECK(f.faults == want);
  CHECK(c.faults() == want);
  for (int j = 0; j < N; ++j) CHECK(f.V_v[j] == 0.f);
  for (int k = 0; k < 5; ++k) {
    const Command<N> g = c.tick(meas<N>(0.9f, 0.5f, ts += 1000), 1e-3f);
    CHECK(g.faults == want);
    for (int j = 0; j < N; ++j) CHECK(g.V_v[j] == 0.f);
  }
  c.reset();
  CHECK(c.ok());
  Controller<N> fresh;
  REQUIRE(fresh.init(t.view(), s) == TableError::kOk);
  const Command<N> r = c.tick(meas<N>(0.9f, 0.5f, 5), 1e-3f);  // timestamps may restart
  const Command<N> w = fresh.tick(meas<N>(0.9f, 0.5f, 5), 1e-3f);
  CHECK(r.faults == 0u);
  for (int j = 0; j < N; ++j) {
    CHECK(r.u2_v[j] == w.u2_v[j]);
    CHECK(r.V_v[j] == w.V_v[j]);
  }
}

}  // namespace

TEMPLATE_TEST_CASE("fw faults: non-finite measurement latches until reset", "[firmware]", FW_JOINT_COUNTS) {
  constexpr int N = TestType::value;
  for (float badv : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    // The last joint's velocity (joint 2 for N = 3), then the first joint's position.
    check_latch<N>(kFaultNonFiniteMeasurement, [badv](Controller<N>& c, std::uint64_t& ts) {
      Measurement<N> m = meas<N>(0.9f, 0.5f, ts += 1000);
      m.qd_radps[N - 1] = badv;
      return c.tick(m, 1e-3f);
    });
    check_latch<N>(kFaultNonFiniteMeasurement, [badv](Controller<N>& c, std::uint64_t& ts) {
      Measurement<N> m = meas<N>(0.9f, 0.5f, ts += 1000);
      m.q_rad[0] = -badv;
      return c.tick(m, 1e-3f);
    });
  }
}

TEMPLATE_TEST_CASE("fw faults: stale measurement latches until reset", "[firmware]", FW_JOINT_COUNTS) {
  constexpr int N = TestType::value;
  check_latch<N>(kFaultStaleMeasurement,
                 [](Controller<N>& c, std::uint64_t& ts) { return c.tick(meas<N>(0.9f, 0.5f, ts), 1e-3f); });
}

TEMPLATE_TEST_CASE("fw faults: missed deadline latches; tolerance is a setting", "[firmware]",
                   FW_JOINT_COUNTS) {
  constexpr int N = TestType::value;
  Settings s;
  s.deadline_tolerance_s = 2e-4f;
  check_latch<N>(kFaultDeadlineMissed,
                 [](Controller<N>& c, std::uint64_t& ts) {
                   return c.tick(meas<N>(0.9f, 0.5f, ts += 1000), 1.25e-3f);
                 },
                 s);
  check_latch<N>(kFaultNonFinitePeriod, [](Controller<N>& c, std::uint64_t& ts) {
    return c.tick(meas<N>(0.9f, 0.5f, ts += 1000), std::numeric_limits<float>::quiet_NaN());
  });
  // Within tolerance: no fault.
  const OwnedTable<N> t = hand_table<N>(4, 1);
  Controller<N> c;
  REQUIRE(c.init(t.view(), s) == TableError::kOk);
  c.tick(meas<N>(1.f, 0.f, 1), 1e-3f);
  CHECK(c.tick(meas<N>(1.f, 0.f, 2), 1.19e-3f).faults == 0u);
  // check_deadline = false ignores the period (offline replay).
  Settings off;
  off.check_deadline = false;
  REQUIRE(c.init(t.view(), off) == TableError::kOk);
  c.tick(meas<N>(1.f, 0.f, 1), 1e-3f);
  CHECK(c.tick(meas<N>(1.f, 0.f, 2), 1.f).faults == 0u);
}

TEMPLATE_TEST_CASE("fw faults: missing feedback and explicit latch", "[firmware]", FW_JOINT_COUNTS) {
  constexpr int N = TestType::value;
  check_latch<N>(kFaultFeedbackMissing,
                 [](Controller<N>& c, std::uint64_t&) { return c.tick_without_measurement(); });
  check_latch<N>(kFaultHalError, [](Controller<N>& c, std::uint64_t& ts) {
    c.latch_fault(kFaultHalError);
    return c.tick(meas<N>(0.9f, 0.5f, ts += 1000), 1e-3f);
  });
}

TEMPLATE_TEST_CASE("fw predict: lost readings are predicted from the model for up to max_predicted_ticks",
                   "[firmware]", FW_JOINT_COUNTS) {
  constexpr int N = TestType::value;
  // The linear plant of the TDC case above, whose model the table holds exactly: with
  // a constant disturbance the one-step prediction is the true state, so a run with
  // lost readings must follow the run without them, and the estimate must be held.
  const double s = 1.0 / 16.0, b = 1.0 / 16.0, k1 = 4.0, k2 = 8.0;
  double Al[N][N] = {};
  for (int i = 0; i < N; ++i) {
    Al[i][i] = 1.0;
    if (i + 1 < N) Al[i][i + 1] = (i % 2 == 0) ? 0.0078125 : -0.0078125;
  }
  double d[N], x0[2 * N];
  for (int j = 0; j < N; ++j) {
    d[j] = 0.8 - 0.3 * j;
    x0[j] = 0.02 - 0.005 * j;
    x0[N + j] = 0.01 * (j % 2 == 0 ? 1 : -1);
  }
  const OwnedTable<N> t = linear_plant_table<N>(s, b, k1, k2, Al);
  auto plant_step = [&](double* x, const double* u) {
    double nx[2 * N];
    for (int i = 0; i < N; ++i) {
      nx[i] = x[i] + s * x[N + i];
      nx[N + i] = b * (u[i] + d[i]);
      for (int c2 = 0; c2 < N; ++c2) nx[N + i] += Al[i][c2] * x[N + c2];
    }
    std::copy(nx, nx + 2 * N, x);
  };
  // missing(k): the joints whose reading is lost at tick k.
  auto run = [&](auto missing, std::vector<Command<N>>& out) {
    Controller<N> c;
    Settings set;
    set.max_predicted_ticks = 3u;
    REQUIRE(c.init(t.view(), set) == TableError::kOk);
    double x[2 * N];
    std::copy(x0, x0 + 2 * N, x);
    for (int k = 0; k < 120; ++k) {
      Measurement<N> m{};
      m.missing_joints = missing(k);
      for (int j = 0; j < N; ++j) {
        const bool lost = (m.missing_joints & (1u << j)) != 0u;
        m.q_rad[j] = lost ? 123.f : float(-x[j]);  // a lost reading's values are not used
        m.qd_radps[j] = lost ? -7.f : float(-x[N + j]);
      }
      m.timestamp_ns = std::uint64_t(k + 1) * 62500000u;
      const Command<N> cmd = c.tick(m, float(s));
      out.push_back(cmd);
      if (cmd.faults != 0u) return;
      double u[N];
      for (int j = 0; j < N; ++j) u[j] = -double(cmd.V_v[j]);
      plant_step(x, u);
    }
  };
  std::vector<Command<N>> ref, lossy, burst;
  run([](int) { return 0u; }, ref);
  const std::uint32_t all = (1u << N) - 1u;
  // The last joint lost on 3 ticks in a row, every joint on 2 (a lost SYNC), then one.
  run([&](int k) {
    if (k >= 30 && k < 33) return 1u << (N - 1);
    if (k == 60 || k == 61 || k == 90) return all;
    return 0u;
  }, lossy);
  REQUIRE(lossy.size() == ref.size());
  for (std::size_t k = 0; k < ref.size(); ++k) {
    INFO("tick " << k);
    CHECK(lossy[k].faults == 0u);
    const bool predicted = (k >= 30 && k < 33) || k == 60 || k == 61 || k == 90;
    CHECK(((lossy[k].status & kStatusPredicted) != 0u) == predicted);
    for (int j = 0; j < N; ++j) {
      CHECK(lossy[k].V_v[j] == Approx(ref[k].V_v[j]).margin(1e-4));
      CHECK(lossy[k].e_rad[j] == Approx(ref[k].e_rad[j]).margin(1e-6));
      // the estimate is held on a predicted tick: u2 as on the tick before
      if (predicted) CHECK(lossy[k].u2_v[j] == Approx(lossy[k - 1].u2_v[j]).margin(1e-4));
    }
  }
  // Four in a row: the fourth latches feedback_missing and commands 0 V.
  run([&](int k) { return (k >= 40 && k < 44) ? 1u : 0u; }, burst);
  REQUIRE(burst.size() == 44u);
  CHECK(burst[42].faults == 0u);
  CHECK(burst[43].faults == kFaultFeedbackMissing);
  for (int j = 0; j < N; ++j) CHECK(burst[43].V_v[j] == 0.f);
  // Nothing to predict from on the very first tick; and max_predicted_ticks = 0 is the
  // old rule: the first missing reading latches.
  Controller<N> c;
  Settings set;
  set.max_predicted_ticks = 3u;
  REQUIRE(c.init(t.view(), set) == TableError::kOk);
  Measurement<N> m0 = meas<N>(0.f, 0.f, 1000);
  m0.missing_joints = 1u;
  CHECK(c.tick(m0, float(s)).faults == kFaultFeedbackMissing);
  REQUIRE(c.init(t.view(), Settings{}) == TableError::kOk);
  CHECK(c.tick(meas<N>(0.f, 0.f, 1000), float(s)).faults == 0u);
  Measurement<N> m1 = meas<N>(0.f, 0.f, 2000);
  m1.missing_joints = 1u;
  CHECK(c.tick(m1, float(s)).faults == kFaultFeedbackMissing);
}

TEMPLATE_TEST_CASE("fw supervision: the following-error window latches after its time, not before", "[firmware]",
                   FW_JOINT_COUNTS) {
  constexpr int N = TestType::value;
  const OwnedTable<N> t = hand_table<N>(4, 1);  // q_d = 1 rad on every joint, sigma 1 ms
  Controller<N> c;
  REQUIRE(c.init(t.view()) == TableError::kOk);
  Supervision<N> sv;
  sv.following_error_rad = 0.1f;
  sv.following_error_time_s = 0.005f;  // 5 ticks outside the window are allowed
  REQUIRE(c.set_supervision(sv));
  std::uint64_t ts = 0;
  // Inside the window (e = 0.05 rad): never.
  for (int k = 0; k < 20; ++k) REQUIRE(c.tick(meas<N>(0.95f, 0.f, ts += 1000), 1e-3f).faults == 0u);
  // Outside on the last joint only: 5 ticks pass, the 6th latches, 0 V.
  for (int k = 0; k < 5; ++k) {
    Measurement<N> m = meas<N>(0.95f, 0.f, ts += 1000);
    m.q_rad[N - 1] = 0.5f;
    REQUIRE(c.tick(m, 1e-3f).faults == 0u);
  }
  // Back inside restarts the count.
  REQUIRE(c.tick(meas<N>(0.95f, 0.f, ts += 1000), 1e-3f).faults == 0u);
  for (int k = 0; k < 5; ++k) {
    Measurement<N> m = meas<N>(0.95f, 0.f, ts += 1000);
    m.q_rad[N - 1] = 1.5f;  // the other sign
    REQUIRE(c.tick(m, 1e-3f).faults == 0u);
  }
  Measurement<N> m = meas<N>(0.95f, 0.f, ts += 1000);
  m.q_rad[N - 1] = 1.5f;
  const Command<N> f = c.tick(m, 1e-3f);
  CHECK(f.faults == kFaultFollowingError);
  for (int j = 0; j < N; ++j) CHECK(f.V_v[j] == 0.f);
  CHECK(c.tick(meas<N>(1.f, 0.f, ts += 1000), 1e-3f).faults == kFaultFollowingError);  // latched
  c.reset();
  CHECK(c.tick(meas<N>(1.f, 0.f, ts += 1000), 1e-3f).faults == 0u);
}

TEMPLATE_TEST_CASE("fw supervision: a position outside the joint limits latches before the law runs", "[firmware]",
                   FW_JOINT_COUNTS) {
  constexpr int N = TestType::value;
  Supervision<N> sv;
  sv.position_limits = true;
  for (int j = 0; j < N; ++j) {
    sv.q_min_rad[j] = 0.f;
    sv.q_max_rad[j] = 2.f;
  }
  check_latch<N>(kFaultPositionLimit, [sv](Controller<N>& c, std::uint64_t& ts) {
    REQUIRE(c.set_supervision(sv));
    Measurement<N> m = meas<N>(0.9f, 0.5f, ts += 1000);
    m.q_rad[N - 1] = 2.01f;
    return c.tick(m, 1e-3f);
  });
  check_latch<N>(kFaultPositionLimit, [sv](Controller<N>& c, std::uint64_t& ts) {
    REQUIRE(c.set_supervision(sv));
    Measurement<N> m = meas<N>(0.9f, 0.5f, ts += 1000);
    m.q_rad[0] = -0.01f;
    return c.tick(m, 1e-3f);
  });
  // Bad settings are refused and change nothing.
  const OwnedTable<N> t = hand_table<N>(4, 1);
  Controller<N> c;
  Supervision<N> early;
  early.following_error_rad = 0.1f;
  CHECK_FALSE(c.set_supervision(early));  // before init(): no sigma to count ticks with
  REQUIRE(c.init(t.view()) == TableError::kOk);
  Supervision<N> bad = sv;
  bad.q_min_rad[0] = 3.f;  // min > max
  CHECK_FALSE(c.set_supervision(bad));
  bad = sv;
  bad.following_error_rad = std::numeric_limits<float>::quiet_NaN();
  CHECK_FALSE(c.set_supervision(bad));
  bad = sv;
  bad.following_error_time_s = -1.f;
  CHECK_FALSE(c.set_supervision(bad));
  CHECK_FALSE(c.supervision().position_limits);
  Measurement<N> far = meas<N>(50.f, 0.f, 1000);
  CHECK(c.tick(far, 1e-3f).faults == 0u);  // supervision off by default
}

TEMPLATE_TEST_CASE("fw faults: tick before init commands 0 V", "[firmware]", FW_JOINT_COUNTS) {
  constexpr int N = TestType::value;
  Controller<N> c;
  CHECK(c.faults() == kFaultNotInitialized);
  const Command<N> cmd = c.tick(meas<N>(0.5f, 0.f, 1), 1e-3f);
  CHECK(cmd.faults == kFaultNotInitialized);
  for (int j = 0; j < N; ++j) CHECK(cmd.V_v[j] == 0.f);
  c.reset();
  CHECK(c.faults() == kFaultNotInitialized);
}

TEST_CASE("fw joints: with_joint_count maps a run-time count to its instantiation, and refuses others",
          "[firmware]") {
  for (int n = repetita::fw::kMinJoints; n <= repetita::fw::kMaxJoints; ++n) {
    const int states = repetita::fw::with_joint_count(
        n, [](auto count) { return Controller<decltype(count)::value>::kStates; }, [] { return -1; });
    CHECK(states == 2 * n);
  }
  for (int n : {0, 8, -1, 100}) {
    bool refused = false;
    const int got = repetita::fw::with_joint_count(
        n, [](auto count) { return decltype(count)::value; }, [&] {
          refused = true;
          return -1;
        });
    CHECK(refused);
    CHECK(got == -1);
  }
}

TEST_CASE("fw crc32: the table-driven CRC is CRC-32/IEEE (check value) and equals the bitwise definition",
          "[firmware]") {
  const char check[] = "123456789";
  CHECK(repetita::fw::crc32(check, 9) == 0xCBF43926u);  // the catalogued check value of CRC-32
  CHECK(repetita::fw::crc32(check, 0) == 0u);
  std::mt19937 rng(17);
  std::vector<unsigned char> data(4099);
  for (auto& b : data) b = static_cast<unsigned char>(rng());
  std::uint32_t bitwise = 0xFFFFFFFFu;  // reflected, poly 0xEDB88320, one bit at a time
  for (unsigned char byte : data) {
    bitwise ^= byte;
    for (int b = 0; b < 8; ++b) bitwise = (bitwise >> 1) ^ (0xEDB88320u & (0u - (bitwise & 1u)));
  }
  CHECK(repetita::fw::crc32(data.data(), data.size()) == ~bitwise);
  // In pieces: crc32_update continues a running CRC.
  const std::uint32_t first = repetita::fw::crc32_update(0u, data.data(), 1000);
  CHECK(repetita::fw::crc32_update(first, data.data() + 1000, data.size() - 1000) == ~bitwise);
}
