// Controller core; see controller.hpp for the law and the rules.
//
// Numerics (why the code looks like this):
// - Built with -ffp-contract=off and EIGEN_DONT_VECTORIZE (firmware/CMakeLists.txt):
//   no fused multiply-add contraction and no SIMD reductions, so the host (x86-64 SSE)
//   and the Cortex-M4F (VFP, which has VFMA) evaluate the same float32 operations in
//   the same order and give bit-identical commands. Eigen's unrolled fixed-size
//   products then follow one scalar evaluation order on both.
// - The tracking error: q is ~1 rad, so float32 q_d and q carry ~6e-8 rad of
//   representation error each, and the errors we care about are ~1e-5 rad. The
//   subtraction q_d - q of two float32 values within a factor 2 of each other is
//   exact (Sterbenz), so the only loss is the measurement's own rounding. What must
//   be avoided is forming an interpolated q_d at the 1-rad scale first: we compute
//   e = (q_d[s] - q) + f * (q_d[s+1] - q_d[s]), where the first difference is exact
//   and the interpolation increment is rounded at the scale of the error, not of q.
#include "repetita/firmware/controller.hpp"

#include <Eigen/Core>
#include <cmath>
#include <cstddef>

#include "repetita/firmware/crc32.hpp"

namespace repetita::fw {
namespace {

using Vec3 = Eigen::Matrix<float, kJoints, 1>;
using Vec6 = Eigen::Matrix<float, kStates, 1>;
using Mat3 = Eigen::Matrix<float, kJoints, kJoints, Eigen::RowMajor>;
using Mat36 = Eigen::Matrix<float, kJoints, kStates, Eigen::RowMajor>;
using CMap3 = Eigen::Map<const Mat3>;
using CMap36 = Eigen::Map<const Mat36>;
using CMapV3 = Eigen::Map<const Vec3>;

// Where phase p falls between stored steps: s, the next stored step (wrapping from the
// last stored entry to the first, the trajectory is periodic) and the fraction f.
struct Bracket {
  std::uint32_t s0;
  std::uint32_t s1;
  float f;  // in [0, 1); exactly 0 on stored steps and for kHold
};

Bracket bracket(std::uint32_t phase, std::uint32_t stride, std::uint32_t n_stored, bool linear) {
  Bracket b{};
  b.s0 = phase / stride;
  const std::uint32_t r = phase % stride;
  b.s1 = (b.s0 + 1u == n_stored) ? 0u : b.s0 + 1u;
  b.f = (linear && r != 0u) ? static_cast<float>(r) / static_cast<float>(stride) : 0.f;
  return b;
}

template <std::size_t n>
void lerp(const float (&a)[n], const float (&b)[n], float f, float (&out)[n]) {
  for (std::size_t i = 0; i < n; ++i) out[i] = (f == 0.f) ? a[i] : a[i] + f * (b[i] - a[i]);
}

void interpolate(const TableStep& a, const TableStep& b, float f, TableStep& out) {
  lerp(a.q_d_rad, b.q_d_rad, f, out.q_d_rad);
  lerp(a.qd_d_radps, b.qd_d_radps, f, out.qd_d_radps);
  lerp(a.K, b.K, f, out.K);
  lerp(a.V_d_v, b.V_d_v, f, out.V_d_v);
  lerp(a.pinvB_lower, b.pinvB_lower, f, out.pinvB_lower);
  lerp(a.A_lower, b.A_lower, f, out.A_lower);
  lerp(a.B_lower, b.B_lower, f, out.B_lower);
}

// e = (ref[s0] - meas) + f * (ref[s1] - ref[s0]); see the file comment.
void error_of(const float (&a)[kJoints], const float (&b)[kJoints], float f,
              const float (&meas)[kJoints], float* out) {
  for (int j = 0; j < kJoints; ++j) {
    const float base = a[j] - meas[j];
    out[j] = (f == 0.f) ? base : base + f * (b[j] - a[j]);
  }
}

bool all_finite(const float* p, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(p[i])) return false;
  return true;
}

// The nominal armature circuit over one period with V held (docs/derivation.md §11.2):
// i' = a i + (1 - a) (V - K_b/r qd) / R_a.
float advance_current(const EstimatorParams& e, int j, float i, float V, float qd) {
  const float a = e.lag_decay[j];
  return a * i + (1.f - a) * (V - e.K_b_over_r[j] * qd) / e.R_a_ohm[j];
}

bool valid_estimator(const EstimatorParams& e) {
  if (e.estimator > static_cast<std::uint32_t>(Estimator::kObserver)) return false;
  if (e.current_lag > static_cast<std::uint32_t>(CurrentLag::kMeasured)) return false;
  if (e.actuation_delay_steps > 1u) return false;
  if (!all_finite(&e.tde_beta, 1) || !all_finite(&e.observer_gain[0][0], 3 * kJoints) ||
      !all_finite(e.lag_decay, kJoints) || !all_finite(e.lag_gain, kJoints) ||
      !all_finite(e.R_a_ohm, kJoints) || !all_finite(e.K_b_over_r, kJoints))
    return false;
  if (e.estimator == static_cast<std::uint32_t>(Estimator::kFiltered) &&
      !(e.tde_beta > 0.f && e.tde_beta <= 1.f))
    return false;
  if (e.current_lag != static_cast<std::uint32_t>(CurrentLag::kNone)) {
    for (int j = 0; j < kJoints; ++j) {
      if (!(e.lag_decay[j] >= 0.f && e.lag_decay[j] < 1.f) || !(e.lag_gain[j] >= 0.f) ||
          !(e.R_a_ohm[j] > 0.f) || !(e.K_b_over_r[j] >= 0.f))
        return false;
    }
  }
  return true;
}

TableError validate(const GainTable& t) {
  if (t.header == nullptr || t.steps == nullptr) return TableError::kNullPointer;
  const TableHeader& h = *t.header;
  if (h.magic != kTableMagic) return TableError::kBadMagic;
  if (h.format_version != kTableFormatVersion) return TableError::kBadVersion;
  if (h.n_steps == 0u) return TableError::kZeroSteps;
  if (h.stride == 0u || h.n_steps % h.stride != 0u) return TableError::kBadStride;
  if (h.n_stored != h.n_steps / h.stride) return TableError::kStoredCountMismatch;
  if (h.interpolation != static_cast<std::uint32_t>(Interpolation::kHold) &&
      h.interpolation != static_cast<std::uint32_t>(Interpolation::kLinear))
    return TableError::kBadInterpolation;
  if (!std::isfinite(h.sigma_s) || !(h.sigma_s > 0.f)) return TableError::kBadSigma;
  if (!std::isfinite(h.v_max_v) || !(h.v_max_v > 0.f)) return TableError::kBadVoltageLimit;
  if (!valid_estimator(h.estimator)) return TableError::kBadEstimator;
  if (crc32(t.steps, sizeof(TableStep) * h.n_stored) != h.data_crc32)
    return TableError::kCrcMismatch;
  for (std::uint32_t i = 0; i < h.n_stored; ++i) {
    const TableStep& s = t.steps[i];
    if (!all_finite(s.q_d_rad, kJoints) || !all_finite(s.qd_d_radps, kJoints) ||
        !all_finite(s.K, kJoints * kStates) || !all_finite(s.V_d_v, kJoints) ||
        !all_finite(s.pinvB_lower, kJoints * kJoints) ||
        !all_finite(s.A_lower, kJoints * kJoints) || !all_finite(s.B_lower, kJoints * kJoints))
      return TableError::kNonFiniteData;
  }
  return TableError::kOk;
}

}  // namespace

const char* table_error_name(TableError e) {
  switch (e) {
    case TableError::kOk: return "ok";
    case TableError::kNullPointer: return "null_pointer";
    case TableError::kBadMagic: return "bad_magic";
    case TableError::kBadVersion: return "bad_version";
    case TableError::kZeroSteps: return "zero_steps";
    case TableError::kBadStride: return "bad_stride";
    case TableError::kStoredCountMismatch: return "stored_count_mismatch";
    case TableError::kBadInterpolation: return "bad_interpolation";
    case TableError::kBadSigma: return "bad_sigma";
    case TableError::kBadVoltageLimit: return "bad_voltage_limit";
    case TableError::kCrcMismatch: return "crc_mismatch";
    case TableError::kNonFiniteData: return "non_finite_data";
    case TableError::kBadEstimator: return "bad_estimator";
  }
  return "unknown";
}

const char* fault_name(std::uint32_t fault_bit) {
  switch (fault_bit) {
    case kFaultNone: return "none";
    case kFaultInvalidTable: return "invalid_table";
    case kFaultNotInitialized: return "not_initialized";
    case kFaultNonFiniteMeasurement: return "non_finite_measurement";
    case kFaultStaleMeasurement: return "stale_measurement";
    case kFaultDeadlineMissed: return "deadline_missed";
    case kFaultFeedbackMissing: return "feedback_missing";
    case kFaultHalError: return "hal_error";
    case kFaultNonFinitePeriod: return "non_finite_period";
    case kFaultNonFiniteCommand: return "non_finite_command";
    case kFaultCurrentMissing: return "current_missing";
    default: return "unknown";
  }
}

void table_values_at(const GainTable& table, std::uint32_t phase, TableStep& out) {
  const TableHeader& h = *table.header;
  const Bracket b = bracket(phase % h.n_steps, h.stride, h.n_stored,
                            h.interpolation == static_cast<std::uint32_t>(Interpolation::kLinear));
  interpolate(table.steps[b.s0], table.steps[b.s1], b.f, out);
}

TableError Controller::init(const GainTable& table, const Settings& settings) {
  settings_ = settings;
  const TableError err = validate(table);
  if (err != TableError::kOk) {
    header_ = nullptr;
    steps_ = nullptr;
    n_steps_ = 0u;
    faults_ = kFaultInvalidTable;  // replaces every other fault: nothing can run
    return err;
  }
  header_ = table.header;
  steps_ = table.steps;
  n_steps_ = header_->n_steps;
  stride_ = header_->stride;
  n_stored_ = header_->n_stored;
  linear_ = header_->interpolation == static_cast<std::uint32_t>(Interpolation::kLinear);
  sigma_s_ = header_->sigma_s;
  v_max_v_ = header_->v_max_v;
  est_ = header_->estimator;
  faults_ = kFaultNone;
  reset(0u);
  return TableError::kOk;
}

void Controller::reset(std::uint32_t phase) {
  faults_ &= kFaultInvalidTable;  // a bad table needs a good init(), not a reset
  if (header_ == nullptr) {
    faults_ |= (faults_ == kFaultNone) ? kFaultNotInitialized : kFaultNone;
    return;
  }
  h_ = History{};
  h_.phase = phase % n_steps_;
}

void Controller::enter_safe_state(std::uint32_t fault_bits) {
  faults_ |= fault_bits;
  h_.have = false;
}

void Controller::latch_fault(std::uint32_t fault_bits) { enter_safe_state(fault_bits); }

Command Controller::safe_command() const {
  Command c{};  // every voltage and diagnostic 0
  c.phase = h_.phase;
  c.faults = faults_;
  c.status = settings_.tdc_enabled ? kStatusNone : kStatusTdcOff;
  return c;
}

Command Controller::tick_without_measurement() {
  enter_safe_state(kFaultFeedbackMissing);
  return safe_command();
}

Command Controller::tick(const Measurement& m, float measured_period_s) {
  if (faults_ != kFaultNone) return safe_command();

  const bool observer = est_.estimator == static_cast<std::uint32_t>(Estimator::kObserver);
  const bool filtered = est_.estimator == static_cast<std::uint32_t>(Estimator::kFiltered);
  const bool delayed = est_.actuation_delay_steps == 1u;
  const std::uint32_t lag = est_.current_lag;
  const bool lag_model = lag == static_cast<std::uint32_t>(CurrentLag::kModel);
  const bool lag_measured = lag == static_cast<std::uint32_t>(CurrentLag::kMeasured);
  const bool lag_inverted = lag_model || lag_measured;

  std::uint32_t bad = kFaultNone;
  if (!all_finite(m.q_rad, kJoints) || !all_finite(m.qd_radps, kJoints))
    bad |= kFaultNonFiniteMeasurement;
  if (lag_measured && (!m.has_current || !all_finite(m.i_a, kJoints))) bad |= kFaultCurrentMissing;
  if (h_.have) {
    if (m.timestamp_ns <= h_.last_timestamp_ns) bad |= kFaultStaleMeasurement;
    if (settings_.check_deadline) {
      if (!std::isfinite(measured_period_s) || measured_period_s < 0.f)
        bad |= kFaultNonFinitePeriod;
      else if (measured_period_s > sigma_s_ + settings_.deadline_tolerance_s)
        bad |= kFaultDeadlineMissed;
    }
  }
  if (bad != kFaultNone) {
    enter_safe_state(bad);
    return safe_command();
  }

  // Table values at the measurement's phase k.
  const std::uint32_t k = h_.phase;
  const std::uint32_t k_next = (k + 1u == n_steps_) ? 0u : k + 1u;
  const Bracket b = bracket(k, stride_, n_stored_, linear_);
  const TableStep& s0 = steps_[b.s0];
  const TableStep& s1 = steps_[b.s1];
  TableStep cur;
  interpolate(s0, s1, b.f, cur);

  Command c{};
  c.phase = k;
  float x[kStates];
  error_of(s0.q_d_rad, s1.q_d_rad, b.f, m.q_rad, x);
  error_of(s0.qd_d_radps, s1.qd_d_radps, b.f, m.qd_radps, x + kJoints);
  const Eigen::Map<const Vec6> xk(x);

  if (!h_.have) {
    // x_{-1} = x_0, u_{-1} = 0; step -1 of the periodic table is phase k-1 mod N. The
    // drives held 0 V until now, so the modelled current starts at its 0 V value.
    TableStep prev;
    table_values_at(GainTable{header_, steps_, nullptr}, (k == 0u) ? n_steps_ - 1u : k - 1u,
                    prev);
    for (int i = 0; i < kStates; ++i) h_.x_prev[i] = x[i];
    for (int i = 0; i < kStates; ++i) h_.x_hat[i] = x[i];
    for (int j = 0; j < kJoints; ++j) {
      h_.u_prev[j] = h_.u_prev2[j] = h_.V_prev[j] = h_.V_prev2[j] = h_.d_v[j] = 0.f;
      h_.i_hat[j] = lag_model ? -est_.K_b_over_r[j] * m.qd_radps[j] / est_.R_a_ohm[j] : 0.f;
    }
    for (int i = 0; i < kJoints * kJoints; ++i) {
      h_.A_lower_prev[i] = prev.A_lower[i];
      h_.B_lower_prev[i] = prev.B_lower[i];
    }
  }
  const CMap3 A_prev(h_.A_lower_prev);
  const CMap3 B_prev(h_.B_lower_prev);
  // The input that acted over [k-1, k]: a one-period-late drive applied u_{k-2}.
  const CMapV3 a_prev(delayed ? h_.u_prev2 : h_.u_prev);
  const float* V_acted = delayed ? h_.V_prev2 : h_.V_prev;

  // The state fed back and the disturbance term d (velocity units; u2 = pinvB d).
  float x_fb[kStates];
  Vec3 d = Vec3::Zero();
  if (observer) {
    Eigen::Map<Vec6> xh(h_.x_hat);
    Eigen::Map<Vec3> dv(h_.d_v);  // d = -w^: the disturbance with the sign of (25)
    const Vec3 e_pred = xh.head<kJoints>() + sigma_s_ * xh.tail<kJoints>();
    const Vec3 v_pred = A_prev * xh.tail<kJoints>() + B_prev * a_prev - dv;
    for (int j = 0; j < kJoints; ++j) {
      const float nu = x[j] - e_pred(j);  // position innovation; the measured qd is not used
      xh(j) = e_pred(j) + est_.observer_gain[j][0] * nu;
      xh(kJoints + j) = v_pred(j) + est_.observer_gain[j][1] * nu;
      dv(j) = dv(j) - est_.observer_gain[j][2] * nu;
    }
    for (int i = 0; i < kStates; ++i) x_fb[i] = h_.x_hat[i];
    if (settings_.tdc_enabled) d = dv;
  } else {
    for (int i = 0; i < kStates; ++i) x_fb[i] = x[i];
    if (settings_.tdc_enabled) {
      // (25), velocity rows only: pinv(B_k) = [0, Mh_k/sigma].
      const Vec3 xv_prev = Eigen::Map<const Vec6>(h_.x_prev).tail<kJoints>();
      const Vec3 raw = A_prev * xv_prev + B_prev * a_prev - xk.tail<kJoints>();
      Eigen::Map<Vec3> dv(h_.d_v);
      if (filtered) dv += est_.tde_beta * (raw - dv);
      else dv = raw;
      d = dv;
    }
  }
  // Joint velocity now, as the estimator sees it (back-EMF of the current model).
  float qd_now[kJoints];
  for (int j = 0; j < kJoints; ++j) qd_now[j] = observer ? cur.qd_d_radps[j] - x_fb[kJoints + j] : m.qd_radps[j];
  // Armature current now: measured, or the nominal circuit advanced over [k-1, k].
  float i_now[kJoints] = {};
  for (int j = 0; j < kJoints; ++j) {
    if (lag_measured) i_now[j] = m.i_a[j];
    if (lag_model) {
      h_.i_hat[j] = advance_current(est_, j, h_.i_hat[j], V_acted[j], qd_now[j]);
      i_now[j] = h_.i_hat[j];
    }
  }

  // One period late: the command acts from k+1, so feed back the prediction
  // x^_{k+1|k} = A_k x^_k + B_k (a_k - u2_k) and read the table at k+1.
  const Vec3 u2_k = CMap3(cur.pinvB_lower) * d;
  TableStep next;
  const TableStep* cmd = &cur;
  if (delayed) {
    const Vec3 ev = Eigen::Map<const Vec6>(x_fb).tail<kJoints>();
    const Vec3 v_next = CMap3(cur.A_lower) * ev + CMap3(cur.B_lower) * (CMapV3(h_.u_prev) - u2_k);
    for (int j = 0; j < kJoints; ++j) {
      x_fb[j] = x_fb[j] + sigma_s_ * ev(j);
      x_fb[kJoints + j] = v_next(j);
      // The current at k+1: V_{k-1} acts over [k, k+1].
      if (lag_inverted) i_now[j] = advance_current(est_, j, i_now[j], h_.V_prev[j], qd_now[j]);
    }
    table_values_at(GainTable{header_, steps_, nullptr}, k_next, next);
    cmd = &next;
  }

  // (32) and (25) at the command's phase.
  const Vec3 u1 = -(CMap36(cmd->K) * Eigen::Map<const Vec6>(x_fb));
  const Vec3 u2 = delayed ? Vec3(CMap3(cmd->pinvB_lower) * d) : u2_k;

  const Vec3 u = u1 + u2;
  // A finite but absurd measurement (say q = -1.9e36 rad from a corrupted sample) or
  // table entry overflows float32 to inf in K x or the TDC term, and inf - inf is NaN,
  // which the clamp below would pass to the motor (NaN compares false). Found by
  // fuzzing (tests/fuzz/regressions/gain_table/): fault and command 0 V instead.
  if (!all_finite(u.data(), kJoints)) {
    enter_safe_state(kFaultNonFiniteCommand);
    return safe_command();
  }
  std::uint32_t status = settings_.tdc_enabled ? kStatusNone : kStatusTdcOff;
  float u_applied[kJoints];
  float V_sent[kJoints];
  for (int j = 0; j < kJoints; ++j) {
    const float V_d = cmd->V_d_v[j];
    const float V_star = V_d - u(j);  // what the current-free model asks for (18)
    float V_unclamped = V_star;
    const float g = est_.lag_gain[j];
    float V_eff = 0.f;
    if (lag_inverted) {
      V_eff = est_.R_a_ohm[j] * i_now[j] + est_.K_b_over_r[j] * qd_now[j];
      V_unclamped = V_star + g * (V_star - V_eff);
    }
    float V = V_unclamped;
    if (V > v_max_v_) V = v_max_v_;
    if (V < -v_max_v_) V = -v_max_v_;
    const bool clamped = V != V_unclamped;
    // Errata 9: the history keeps the input really applied, or the TDC term winds up;
    // with the lag inverted, the effective voltage that V gives.
    const float V_star_applied = !clamped ? V_star : (lag_inverted ? (V + g * V_eff) / (1.f + g) : V);
    u_applied[j] = clamped ? V_d - V_star_applied : u(j);
    if (clamped) status |= (kStatusVoltageLimitJoint0 << j);
    V_sent[j] = V;
    c.V_v[j] = V;
    c.V_d_v[j] = V_d;
    c.u1_v[j] = u1(j);
    c.u2_v[j] = u2(j);
    c.e_rad[j] = x[j];
    c.ed_radps[j] = x[kJoints + j];
  }
  if (!all_finite(V_sent, kJoints)) {
    enter_safe_state(kFaultNonFiniteCommand);
    return safe_command();
  }
  c.status = status;
  c.saturated = (status & (kStatusVoltageLimitJoint0 | kStatusVoltageLimitJoint1 |
                           kStatusVoltageLimitJoint2)) != 0u;
  c.faults = faults_;

  for (int i = 0; i < kStates; ++i) h_.x_prev[i] = x[i];
  for (int j = 0; j < kJoints; ++j) {
    h_.u_prev2[j] = h_.u_prev[j];
    h_.u_prev[j] = u_applied[j];
    h_.V_prev2[j] = h_.V_prev[j];
    h_.V_prev[j] = V_sent[j];
  }
  for (int i = 0; i < kJoints * kJoints; ++i) {
    h_.A_lower_prev[i] = cur.A_lower[i];
    h_.B_lower_prev[i] = cur.B_lower[i];
  }
  h_.have = true;
  h_.last_timestamp_ns = m.timestamp_ns;
  h_.phase = k_next;
  return c;
}

}  // namespace repetita::fw
