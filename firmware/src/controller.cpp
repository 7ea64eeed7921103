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
  phase_ = phase % n_steps_;
  have_history_ = false;
  last_timestamp_ns_ = 0u;
  for (float& v : x_prev_) v = 0.f;
  for (float& v : u_prev_) v = 0.f;
}

void Controller::enter_safe_state(std::uint32_t fault_bits) {
  faults_ |= fault_bits;
  have_history_ = false;
}

void Controller::latch_fault(std::uint32_t fault_bits) { enter_safe_state(fault_bits); }

Command Controller::safe_command() const {
  Command c{};  // every voltage and diagnostic 0
  c.phase = phase_;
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

  std::uint32_t bad = kFaultNone;
  if (!all_finite(m.q_rad, kJoints) || !all_finite(m.qd_radps, kJoints))
    bad |= kFaultNonFiniteMeasurement;
  if (have_history_) {
    if (m.timestamp_ns <= last_timestamp_ns_) bad |= kFaultStaleMeasurement;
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

  const std::uint32_t k = phase_;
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
  const Vec3 xv = xk.tail<kJoints>();

  // (32)
  const Vec3 u1 = -(CMap36(cur.K) * xk);

  if (!have_history_) {
    // x_{-1} = x_0, u_{-1} = 0; step -1 of the periodic table is phase k-1 mod N.
    TableStep prev;
    table_values_at(GainTable{header_, steps_, nullptr}, (k == 0u) ? n_steps_ - 1u : k - 1u,
                    prev);
    for (int i = 0; i < kStates; ++i) x_prev_[i] = x[i];
    for (int i = 0; i < kJoints; ++i) u_prev_[i] = 0.f;
    for (int i = 0; i < kJoints * kJoints; ++i) {
      A_lower_prev_[i] = prev.A_lower[i];
      B_lower_prev_[i] = prev.B_lower[i];
    }
  }

  // (25), velocity rows only: pinv(B_k) = [0, Mh_k/sigma].
  Vec3 u2 = Vec3::Zero();
  if (settings_.tdc_enabled) {
    const Vec3 xv_prev = Eigen::Map<const Vec6>(x_prev_).tail<kJoints>();
    const Vec3 predicted = CMap3(A_lower_prev_) * xv_prev + CMap3(B_lower_prev_) * CMapV3(u_prev_);
    u2 = CMap3(cur.pinvB_lower) * (predicted - xv);
  }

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
  for (int j = 0; j < kJoints; ++j) {
    const float V_d = cur.V_d_v[j];
    const float V_unclamped = V_d - u(j);
    float V = V_unclamped;
    if (V > v_max_v_) V = v_max_v_;
    if (V < -v_max_v_) V = -v_max_v_;
    const bool clamped = V != V_unclamped;
    // Errata 9: the history keeps the input really applied, or the TDC term winds up.
    u_applied[j] = clamped ? V_d - V : u(j);
    if (clamped) status |= (kStatusVoltageLimitJoint0 << j);
    c.V_v[j] = V;
    c.V_d_v[j] = V_d;
    c.u1_v[j] = u1(j);
    c.u2_v[j] = u2(j);
    c.e_rad[j] = x[j];
    c.ed_radps[j] = x[kJoints + j];
  }
  c.status = status;
  c.saturated = (status & (kStatusVoltageLimitJoint0 | kStatusVoltageLimitJoint1 |
                           kStatusVoltageLimitJoint2)) != 0u;
  c.faults = faults_;

  for (int i = 0; i < kStates; ++i) x_prev_[i] = x[i];
  for (int j = 0; j < kJoints; ++j) u_prev_[j] = u_applied[j];
  for (int i = 0; i < kJoints * kJoints; ++i) {
    A_lower_prev_[i] = cur.A_lower[i];
    B_lower_prev_[i] = cur.B_lower[i];
  }
  have_history_ = true;
  last_timestamp_ns_ = m.timestamp_ns;
  phase_ = (k + 1u == n_steps_) ? 0u : k + 1u;
  return c;
}

}  // namespace repetita::fw
