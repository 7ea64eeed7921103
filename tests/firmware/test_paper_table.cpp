// The generated paper_95 table (tools/gaingen) with this core: init accepts it, and on
// the table's OWN linearised error plant x_{k+1} = A_k x_k + B_k (u_k + d) (16) the
// closed loop converges and the time-delay term removes a constant matched
// disturbance. Checks the generator's and the core's sign and layout conventions
// agree; the true nonlinear plant is the SIL runner's business.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "repetita/firmware/controller.hpp"
#include "repetita/tables/paper_95.hpp"

using namespace repetita::fw;

namespace {

// The paper's arm: 3 joints; the generated table is a GainTable<3>.
constexpr int kJoints = 3;
constexpr int kStates = states_of(kJoints);
static_assert(std::is_same_v<std::remove_cv_t<decltype(repetita::tables::paper_95)>, GainTable<kJoints>>,
              "paper_95 is the 3-joint arm's table");

struct Run {
  double max_err_late;  // max |e| over the second period
  double max_u2_miss;   // max |u2 + d| over the second period (TDC on)
  bool faulted;
};

Run run(bool tdc, const double (&d)[kJoints], double e0) {
  const GainTable<kJoints>& t = repetita::tables::paper_95;
  REQUIRE(t.header->joint_count == static_cast<std::uint32_t>(kJoints));
  Controller<kJoints> c;
  Settings s;
  s.tdc_enabled = tdc;
  REQUIRE(c.init(t, s) == TableError::kOk);
  const std::uint32_t N = t.header->n_steps;
  const double sigma = t.header->sigma_s;
  double x[kStates] = {e0, -e0, e0, 0, 0, 0};
  Run r{0, 0, false};
  for (std::uint32_t k = 0; k < 2 * N; ++k) {
    TableStep<kJoints> st;
    table_values_at(t, k % N, st);
    Measurement<kJoints> m{};
    for (int j = 0; j < kJoints; ++j) {
      m.q_rad[j] = static_cast<float>(double(st.q_d_rad[j]) - x[j]);
      m.qd_radps[j] = static_cast<float>(double(st.qd_d_radps[j]) - x[kJoints + j]);
    }
    m.timestamp_ns = std::uint64_t(k + 1) * 1000000u;
    const Command<kJoints> cmd = c.tick(m, t.header->sigma_s);
    r.faulted = r.faulted || cmd.faults != 0u;
    double u[kJoints];
    for (int j = 0; j < kJoints; ++j) u[j] = double(cmd.V_d_v[j]) - double(cmd.V_v[j]);
    if (k >= N)
      for (int j = 0; j < kJoints; ++j) {
        r.max_err_late = std::max(r.max_err_late, std::abs(x[j]));
        if (tdc) r.max_u2_miss = std::max(r.max_u2_miss, std::abs(double(cmd.u2_v[j]) + d[j]));
      }
    double nx[kStates];
    for (int i = 0; i < kJoints; ++i) {
      nx[i] = x[i] + sigma * x[kJoints + i];
      nx[kJoints + i] = 0.0;
      for (int c2 = 0; c2 < kJoints; ++c2)
        nx[kJoints + i] += double(st.A_lower[i * kJoints + c2]) * x[kJoints + c2] +
                           double(st.B_lower[i * kJoints + c2]) * (u[c2] + d[c2]);
    }
    std::copy(nx, nx + kStates, x);
  }
  return r;
}

}  // namespace

TEST_CASE("fw paper_95: closed loop on the table's linear plant; TDC removes d",
          "[firmware][paper]") {
  const double d[kJoints] = {2.0, -3.0, 1.5};  // volts, matched
  const Run on = run(true, d, 0.01);
  const Run off = run(false, d, 0.01);
  INFO("TDC on: max late error " << on.max_err_late << " rad, max |u2 + d| "
       << on.max_u2_miss << " V; TDC off: " << off.max_err_late << " rad");
  CHECK_FALSE(on.faulted);
  CHECK_FALSE(off.faulted);
  CHECK(on.max_err_late < 1e-5);                  // converged, disturbance removed
  CHECK(on.max_u2_miss < 1e-2);                   // u2 estimates -d
  CHECK(off.max_err_late > 20 * on.max_err_late); // without TDC d shows
}
