// Controller<N>: the definitions, included once per joint count by the generated
// controller_<N>.cpp (firmware/CMakeLists.txt). See controller.hpp for the law.
//
// Numerics (why the code looks like this):
// - Built with -ffp-contract=off and EIGEN_DONT_VECTORIZE (firmware/CMakeLists.txt):
//   no fused multiply-add contraction and no SIMD reductions, so the host (x86-64 SSE)
//   and the Cortex-M4F (VFP, which has VFMA) evaluate the same float32 operations in
//   the same order and give bit-identical commands. Eigen's unrolled fixed-size
//   products then follow one scalar evaluation order on both.
// - The variants are template arguments of law(); the arithmetic of each is the same
//   sequence of float operations it was as one function with flags, so the commands
//   are bit-identical to it (tests/sil/data/voltage-fingerprints.txt).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>

#include "law/current_lag.inl"
#include "law/disturbance.inl"
#include "law/eigen_types.hpp"
#include "law/table_cursor.inl"
#include "repetita/firmware/controller.hpp"
#include "repetita/firmware/crc32.hpp"

namespace repetita::fw {
namespace detail {

inline bool all_finite(const float* p, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(p[i])) return false;
  return true;
}

// The same test for the tick's few values, without a branch per value: v - v is +0 for a
// finite v and NaN for an infinite or NaN one, so the sum is NaN exactly when some value
// is not finite (the core is built without -ffinite-math-only, which would fold v - v).
template <int n>
REPETITA_FW_INLINE bool all_finite_n(const float* p) {
  float s = p[0] - p[0];
  for (int i = 1; i < n; ++i) s = s + (p[i] - p[i]);
  return s == s;
}
// Two arrays, one test (the measurement's q and qd).
template <int n>
REPETITA_FW_INLINE bool all_finite_n(const float* p, const float* q) {
  float s = p[0] - p[0];
  for (int i = 1; i < n; ++i) s = s + (p[i] - p[i]);
  for (int i = 0; i < n; ++i) s = s + (q[i] - q[i]);
  return s == s;
}

template <int N>
bool valid_variant(const LawVariant<N>& v) {
  if (v.disturbance > static_cast<std::uint32_t>(DisturbanceEstimator::kObserver)) return false;
  if (v.current_lag > static_cast<std::uint32_t>(CurrentLag::kMeasured)) return false;
  if (v.actuation_delay_steps > 1u) return false;
  if (!all_finite(&v.tde_beta, 1) || !all_finite(&v.observer_gain[0][0], 3 * N) ||
      !all_finite(v.lag_decay, N) || !all_finite(v.lag_inversion_gain, N) ||
      !all_finite(v.R_a_ohm, N) || !all_finite(v.K_b_over_r, N))
    return false;
  if (v.disturbance == static_cast<std::uint32_t>(DisturbanceEstimator::kFiltered) &&
      !(v.tde_beta > 0.f && v.tde_beta <= 1.f))
    return false;
  if (v.current_lag != static_cast<std::uint32_t>(CurrentLag::kNone)) {
    for (int j = 0; j < N; ++j) {
      if (!(v.lag_decay[j] >= 0.f && v.lag_decay[j] < 1.f) || !(v.lag_inversion_gain[j] >= 0.f) ||
          !(v.R_a_ohm[j] > 0.f))  // K_b / r is signed: a motor may turn against its joint (r < 0)
        return false;
    }
  }
  return true;
}

template <int N>
TableError validate(const GainTable<N>& t) {
  static_assert(sizeof(TableStep<N>) == table_step_floats(N) * sizeof(float), "TableStep must be unpadded float32");
  if (t.header == nullptr || t.steps == nullptr) return TableError::kNullPointer;
  const TableHeader<N>& h = *t.header;
  if (h.magic != kTableMagic) return TableError::kBadMagic;
  if (h.format_version != kTableFormatVersion) return TableError::kBadVersion;
  if (h.joint_count != static_cast<std::uint32_t>(N)) return TableError::kJointCountMismatch;
  if (h.n_steps == 0u) return TableError::kZeroSteps;
  if (h.stride == 0u || h.n_steps % h.stride != 0u) return TableError::kBadStride;
  if (h.n_stored != h.n_steps / h.stride) return TableError::kStoredCountMismatch;
  if (h.interpolation != static_cast<std::uint32_t>(Interpolation::kHold) &&
      h.interpolation != static_cast<std::uint32_t>(Interpolation::kLinear))
    return TableError::kBadInterpolation;
  if (!std::isfinite(h.sigma_s) || !(h.sigma_s > 0.f)) return TableError::kBadSigma;
  if (!std::isfinite(h.v_max_v) || !(h.v_max_v > 0.f)) return TableError::kBadVoltageLimit;
  if (!valid_variant(h.law)) return TableError::kBadEstimator;
  if (crc32(t.steps, sizeof(TableStep<N>) * h.n_stored) != h.data_crc32) return TableError::kCrcMismatch;
  constexpr std::size_t n = static_cast<std::size_t>(N);
  for (std::uint32_t i = 0; i < h.n_stored; ++i) {
    const TableStep<N>& s = t.steps[i];
    if (!all_finite(s.q_d_rad, n) || !all_finite(s.qd_d_radps, n) || !all_finite(s.K, n * 2u * n) ||
        !all_finite(s.V_d_v, n) || !all_finite(s.pinvB_lower, n * n) || !all_finite(s.A_lower, n * n) ||
        !all_finite(s.B_lower, n * n))
      return TableError::kNonFiniteData;
  }
  if constexpr (stores_increments(N)) {
    // The law reads these instead of subtracting: each must be that float32 difference,
    // bit for bit (-0 included), so that the commands are those of the stored steps.
    if (t.increments == nullptr) return TableError::kBadIncrements;
    for (std::uint32_t i = 0; i < h.n_stored; ++i) {
      TableStep<N> d;
      table_increment(t.steps, h.n_stored, i, d);
      if (std::memcmp(&d, &t.increments[i], sizeof d) != 0) return TableError::kBadIncrements;
    }
  }
  return TableError::kOk;
}

}  // namespace detail

template <int N>
void table_values_at(const GainTable<N>& table, std::uint32_t phase, TableStep<N>& out) {
  TableCursor<N> cursor;
  cursor.attach(*table.header, table.steps, table.increments);
  cursor.step_at(phase % table.header->n_steps, out);
}

template <int N>
typename Controller<N>::Law Controller<N>::law_for(const LawVariant<N>& v) {
  using D = DisturbanceEstimator;
  using L = CurrentLag;
  // One entry per variant: [disturbance][current lag][late drive].
  static constexpr Law kLaws[3][3][2] = {
      {{&Controller::law<D::kPaper, L::kNone, false>, &Controller::law<D::kPaper, L::kNone, true>},
       {&Controller::law<D::kPaper, L::kModel, false>, &Controller::law<D::kPaper, L::kModel, true>},
       {&Controller::law<D::kPaper, L::kMeasured, false>, &Controller::law<D::kPaper, L::kMeasured, true>}},
      {{&Controller::law<D::kFiltered, L::kNone, false>, &Controller::law<D::kFiltered, L::kNone, true>},
       {&Controller::law<D::kFiltered, L::kModel, false>, &Controller::law<D::kFiltered, L::kModel, true>},
       {&Controller::law<D::kFiltered, L::kMeasured, false>, &Controller::law<D::kFiltered, L::kMeasured, true>}},
      {{&Controller::law<D::kObserver, L::kNone, false>, &Controller::law<D::kObserver, L::kNone, true>},
       {&Controller::law<D::kObserver, L::kModel, false>, &Controller::law<D::kObserver, L::kModel, true>},
       {&Controller::law<D::kObserver, L::kMeasured, false>, &Controller::law<D::kObserver, L::kMeasured, true>}},
  };
  return kLaws[v.disturbance][v.current_lag][v.actuation_delay_steps];  // validated at init()
}

template <int N>
TableError Controller<N>::init(const GainTable<N>& table, const Settings& settings) {
  settings_ = settings;
  const TableError err = detail::validate(table);
  if (err != TableError::kOk) {
    cursor_.detach();
    variant_ = nullptr;
    law_ = nullptr;
    needs_current_ = false;
    s_ = State{};  // nothing may point at the table init() was given before
    faults_ = kFaultInvalidTable;  // replaces every other fault: nothing can run
    return err;
  }
  const TableHeader<N>& h = *table.header;
  cursor_.attach(h, table.steps, table.increments);
  variant_ = &h.law;
  law_ = law_for(h.law);
  sigma_s_ = h.sigma_s;
  v_max_v_ = h.v_max_v;
  needs_current_ = h.law.current_lag == static_cast<std::uint32_t>(CurrentLag::kMeasured);
  {
    const float max = sigma_s_ + settings_.deadline_tolerance_s;  // NaN stays NaN: period_faults() decides
    period_ok_max_s_ = (max > std::numeric_limits<float>::max()) ? std::numeric_limits<float>::max() : max;
  }
  faults_ = kFaultNone;
  reset(0u);
  return TableError::kOk;
}

template <int N>
void Controller<N>::reset(std::uint32_t phase) {
  faults_ &= kFaultInvalidTable;  // a bad table needs a good init(), not a reset
  if (variant_ == nullptr) {
    faults_ |= (faults_ == kFaultNone) ? kFaultNotInitialized : kFaultNone;
    return;
  }
  s_ = State{};
  for (std::uint32_t& n : ticks_outside_window_) n = 0u;
  for (std::uint32_t& n : predicted_in_a_row_) n = 0u;
  predicting_ = false;
  s_.phase = phase % cursor_.n_steps();
  s_.disturbance.configure(*variant_);
  s_.current_lag.configure(*variant_);
  s_.inputs.configure(variant_->actuation_delay_steps == 1u, static_cast<CurrentLag>(variant_->current_lag));
}

template <int N>
bool Controller<N>::set_supervision(const Supervision<N>& v) {
  if (!std::isfinite(v.following_error_rad) || !std::isfinite(v.following_error_time_s) ||
      v.following_error_rad < 0.f || v.following_error_time_s < 0.f)
    return false;
  if (v.position_limits) {
    for (int j = 0; j < N; ++j) {
      if (!std::isfinite(v.q_min_rad[j]) || !std::isfinite(v.q_max_rad[j]) || v.q_min_rad[j] > v.q_max_rad[j])
        return false;
    }
  }
  if (!(sigma_s_ > 0.f)) return false;  // init() first: the time is counted in ticks
  const float ticks = v.following_error_time_s / sigma_s_;
  if (!(ticks < 4.0e9f)) return false;
  supervision_ = v;
  following_error_on_ = v.following_error_rad > 0.f;
  // floor, with a little slack so that 0.2 s / 1 ms is 200 ticks, not 199.
  following_error_ticks_allowed_ = static_cast<std::uint32_t>(ticks + 1e-3f);
  for (std::uint32_t& n : ticks_outside_window_) n = 0u;
  return true;
}

// CiA 402 following-error window on the tick's e = q_d - q.
template <int N>
REPETITA_FW_COLD bool Controller<N>::following_error_exceeded(const Command<N>& c) {
  bool exceeded = false;
  for (int j = 0; j < N; ++j) {
    if (std::fabs(c.e_rad[j]) > supervision_.following_error_rad) {
      if (++ticks_outside_window_[j] > following_error_ticks_allowed_) exceeded = true;
    } else {
      ticks_outside_window_[j] = 0u;
    }
  }
  return exceeded;
}

template <int N>
void Controller<N>::enter_safe_state(std::uint32_t fault_bits) {
  faults_ |= fault_bits;
  s_.started = false;
}

template <int N>
void Controller<N>::latch_fault(std::uint32_t fault_bits) {
  enter_safe_state(fault_bits);
}

template <int N>
REPETITA_FW_COLD void Controller<N>::write_safe_command(Command<N>& c) const {
  c = Command<N>{};  // every voltage and diagnostic 0
  c.phase = s_.phase;
  c.faults = faults_;
  c.status = settings_.tdc_enabled ? kStatusNone : kStatusTdcOff;
}

template <int N>
Command<N> Controller<N>::safe_command() const {
  Command<N> c;
  write_safe_command(c);
  return c;
}

template <int N>
Command<N> Controller<N>::tick_without_measurement() {
  enter_safe_state(kFaultFeedbackMissing);
  return safe_command();
}

template <int N>
REPETITA_FW_INLINE std::uint32_t Controller<N>::sample_faults(const Measurement<N>& m, float measured_period_s) const {
  std::uint32_t bad = kFaultNone;
  if (!detail::all_finite_n<N>(m.q_rad, m.qd_radps)) bad |= kFaultNonFiniteMeasurement;
  if (needs_current_ && (!m.has_current || !detail::all_finite(m.i_a, N))) bad |= kFaultCurrentMissing;
  if (supervision_.position_limits) {
    for (int j = 0; j < N; ++j) {
      // written so that a NaN (already a fault above) does not also count as a limit
      if (m.q_rad[j] < supervision_.q_min_rad[j] || m.q_rad[j] > supervision_.q_max_rad[j]) bad |= kFaultPositionLimit;
    }
  }
  if (s_.started) {
    if (m.timestamp_ns <= s_.last_timestamp_ns) bad |= kFaultStaleMeasurement;
    // One test for the usual period in [0, sigma + tolerance] (finite: period_ok_max_s_
    // is); any other (NaN, negative, late, a NaN limit) is sorted out of line.
    if (settings_.check_deadline && !(measured_period_s >= 0.f && measured_period_s <= period_ok_max_s_))
      bad |= period_faults(measured_period_s);
  }
  return bad;
}

template <int N>
REPETITA_FW_COLD std::uint32_t Controller<N>::period_faults(float measured_period_s) const {
  if (!std::isfinite(measured_period_s) || measured_period_s < 0.f) return kFaultNonFinitePeriod;
  if (measured_period_s > sigma_s_ + settings_.deadline_tolerance_s) return kFaultDeadlineMissed;
  return kFaultNone;
}

// Counts the consecutive predicted ticks per joint; false when a joint would exceed
// max_predicted_ticks, or nothing can be predicted from (no previous tick, or a law that
// needs the measured current, which a lost frame did not bring either).
template <int N>
REPETITA_FW_COLD bool Controller<N>::may_predict(std::uint32_t missing) {
  if (missing == 0u) {
    if (predicting_) {
      for (std::uint32_t& n : predicted_in_a_row_) n = 0u;
      predicting_ = false;
    }
    return true;
  }
  if (!s_.started || needs_current_) return false;
  bool ok = true;
  for (int j = 0; j < N; ++j) {
    if ((missing & (1u << j)) == 0u) predicted_in_a_row_[j] = 0u;
    else if (++predicted_in_a_row_[j] > settings_.max_predicted_ticks) ok = false;
  }
  predicting_ = true;
  return ok;
}

// One object, c, is returned on every path, so it is built in the caller's result (NRVO);
// the law fills every field of it.
template <int N>
Command<N> Controller<N>::tick(const Measurement<N>& m, float measured_period_s) {
  Command<N> c;
  if (faults_ != kFaultNone) {
    write_safe_command(c);
    return c;
  }
  const std::uint32_t missing = m.missing_joints & ((1u << N) - 1u);
  if ((missing != 0u || predicting_) && !may_predict(missing)) {
    enter_safe_state(kFaultFeedbackMissing);
    write_safe_command(c);
    return c;
  }
  const std::uint32_t bad = sample_faults(m, measured_period_s);
  if (bad != kFaultNone) {
    enter_safe_state(bad);
    write_safe_command(c);
    return c;
  }
  (this->*law_)(m, missing, c);
  if (following_error_on_ && c.faults == kFaultNone && following_error_exceeded(c)) {
    enter_safe_state(kFaultFollowingError);
    write_safe_command(c);
  }
  return c;
}

// For a drive that applies each command one period late (docs/derivation.md §11): the
// state at k+1 predicted from the nominal model, x^_{k+1|k} = A_k x^_k + B_k (u_{k-1} -
// u2_k) (u_{k-1} is what the drive applies over [k, k+1]), and the current at k+1 likewise.
template <int N>
template <CurrentLag L>
REPETITA_FW_INLINE void Controller<N>::predict_late_drive(const typename TableCursor<N>::Ref& now,
                                                         const float (&u2_k)[N], const float (&qd_now)[N],
                                                         float (&x_fb)[kStates], float (&i_now)[N]) const {
  float ev[N], w[N], v_next[N];
  for (int j = 0; j < N; ++j) {
    ev[j] = x_fb[N + j];
    w[j] = s_.inputs.last_input()[j] - u2_k[j];
  }
  detail::model_step<N>(now, ev, w, v_next);
  for (int j = 0; j < N; ++j) {
    x_fb[j] = x_fb[j] + sigma_s_ * ev[j];
    x_fb[N + j] = v_next[j];
    if constexpr (L != CurrentLag::kNone)  // V_{k-1} acts over [k, k+1]
      i_now[j] = s_.current_lag.advance(j, i_now[j], s_.inputs.last_voltage()[j], qd_now[j]);
  }
}

// One period of the law for one variant. Reads (15) -> (25) -> lag -> prediction ->
// (32) -> (25) -> (18) -> history for (25) at k+1. The table is read in place
// (TableCursor::Ref): each value the variant uses is interpolated where it is used, in
// the float operations of an interpolated copy, and the products sum in Eigen's order
// (detail::mat_vec), so the commands are the bits of the law on copied steps.
template <int N>
template <DisturbanceEstimator D, CurrentLag L, bool kLateDrive>
void Controller<N>::law(const Measurement<N>& m, std::uint32_t predicted, Command<N>& c) {
  using Ref = typename TableCursor<N>::Ref;
  using Lerp = detail::Lerp<N>;
  const std::uint32_t k = s_.phase;

  // (15) the table step at phase k and the tracking error x_k against it; step k-1, whose
  // model (25) reads (phase N-1 for step -1: the trajectory is periodic).
  Ref now, before;
  cursor_.refs(k, now, before);
  float x[kStates];
  TableCursor<N>::tracking_error(now, m, x);
  const float(&acted)[N] = s_.inputs.template acted_input<kLateDrive>();
  if (predicted != 0u)  // lost readings: may_predict() has checked the history exists
    s_.disturbance.template predict<D>(predicted, before, acted, sigma_s_, x);
  if (!s_.started) {  // x_{-1} = x_0, u_{-1} = 0
    s_.disturbance.start(x);
    s_.inputs.start();
    s_.current_lag.start(m.qd_radps);
  }

  // (25) the disturbance estimate from the model of step k-1 and the input that acted
  // over [k-1, k], and the state to feed back (x_k, or the observer's x^_k).
  float d[N];
  s_.disturbance.template update<D>(x, before, acted, sigma_s_, settings_.tdc_enabled, d);
  const float* x_fb = s_.disturbance.template fed_back<D>(x);

  // The joint velocity as the estimate sees it (only the lag inversion reads it: the
  // measured one, or qd_d(k) minus the estimated or predicted error), and the armature
  // current now.
  float qd_now[N];
  float i_now[N];
  if constexpr (L != CurrentLag::kNone) {
    const Lerp qd_d{now.a->qd_d_radps, now.b->qd_d_radps, now.f};
    for (int j = 0; j < N; ++j) {
      const bool estimated = D == DisturbanceEstimator::kObserver || (predicted & (1u << j)) != 0u;
      qd_now[j] = estimated ? qd_d[j] - x_fb[N + j] : m.qd_radps[j];
    }
  }
  s_.current_lag.template current_now<L>(m, s_.inputs.template acted_voltage<kLateDrive>(), qd_now, i_now);

  // A late drive applies this command from k+1: the one-step prediction x^_{k+1|k} and
  // the table at k+1; the command's table step is k+1 then.
  float u2_k[N];
  detail::lerp_mat_vec<N, N>(Lerp{now.a->pinvB_lower, now.b->pinvB_lower, now.f}, d, u2_k);
  Ref command_step = now;
  float x_late[kStates];  // a late drive feeds back x^_{k+1|k}
  if constexpr (kLateDrive) {
    for (int i = 0; i < kStates; ++i) x_late[i] = x_fb[i];
    predict_late_drive<L>(now, u2_k, qd_now, x_late, i_now);
    x_fb = x_late;
    command_step = cursor_.ref(cursor_.next(k));
  }

  // (32) u1 = -K x and (25) u2 = pinv(B) d at the command's phase.
  float u1[N];
  float u2[N];
  float u[N];
  detail::lerp_mat_vec<N, kStates>(Lerp{command_step.a->K, command_step.b->K, command_step.f}, x_fb, u1);
  if constexpr (kLateDrive)
    detail::lerp_mat_vec<N, N>(Lerp{command_step.a->pinvB_lower, command_step.b->pinvB_lower, command_step.f}, d, u2);
  for (int j = 0; j < N; ++j) {
    u1[j] = -u1[j];
    if constexpr (!kLateDrive) u2[j] = u2_k[j];
    u[j] = u1[j] + u2[j];
  }
  // A finite but absurd measurement (say q = -1.9e36 rad from a corrupted sample) or
  // table entry overflows float32 to inf in K x or the TDC term, and inf - inf is NaN,
  // which the clamp below would pass to the motor (NaN compares false). Found by
  // fuzzing (tests/fuzz/regressions/gain_table/): fault and command 0 V instead.
  if (!detail::all_finite_n<N>(u)) {
    enter_safe_state(kFaultNonFiniteCommand);
    write_safe_command(c);
    return;
  }

  // (18) V = sat(V_d - u, +-v_max), or with the lag inverted V = V* + c (V* - V_eff)
  // clamped; the history keeps the input really applied (docs/design.md §2.9, or the TDC
  // term winds up; with the lag inverted, the effective voltage that the clamped V gives).
  c.phase = k;  // every field of c is written below
  std::uint32_t status = settings_.tdc_enabled ? kStatusNone : kStatusTdcOff;
  const Lerp V_d_at{command_step.a->V_d_v, command_step.b->V_d_v, command_step.f};
  float u_applied[N];
  float V_sent[N];
  for (int j = 0; j < N; ++j) {
    const float V_d = V_d_at[j];
    const float V_star = V_d - u[j];  // what the current-free model asks for
    float V_eff = 0.f;
    float V_unclamped = V_star;
    if constexpr (L != CurrentLag::kNone) {
      V_eff = s_.current_lag.effective_voltage(j, i_now[j], qd_now[j]);
      V_unclamped = s_.current_lag.inverted(j, V_star, V_eff);
    }
    float V = V_unclamped;
    if (V > v_max_v_) V = v_max_v_;
    if (V < -v_max_v_) V = -v_max_v_;
    const bool clamped = V != V_unclamped;
    float V_star_applied = V;
    if constexpr (L != CurrentLag::kNone) V_star_applied = s_.current_lag.realised(j, V, V_eff);
    u_applied[j] = clamped ? V_d - V_star_applied : u[j];
    if (clamped) status |= status_voltage_limit(j);
    V_sent[j] = V;
    c.V_v[j] = V;
    c.V_d_v[j] = V_d;
    c.u1_v[j] = u1[j];
    c.u2_v[j] = u2[j];
    c.e_rad[j] = x[j];
    c.ed_radps[j] = x[N + j];
  }
  // Without the lag inversion V is finite here already, so the test is left out: u is
  // finite (tested above), V_d = a + f d is never NaN (a finite, d = fl(b - a) finite or
  // +-inf, f in (0, 1), or f = -0 with d = +0 on a stored step), so V_d - u is not NaN
  // and the clamp makes it finite. The inversion's terms (V_eff) may not be.
  if constexpr (L != CurrentLag::kNone) {
    if (!detail::all_finite_n<N>(V_sent)) {
      enter_safe_state(kFaultNonFiniteCommand);
      write_safe_command(c);
      return;
    }
  }
  if (predicted != 0u) status |= kStatusPredicted;
  c.status = status;
  c.saturated = (status & kStatusVoltageLimitAny) != 0u;
  c.faults = faults_;

  // For (25) at k+1: x_k (the observer carries its own x^ instead) and the input really
  // applied; the model of step k is the table's at phase k.
  if constexpr (D != DisturbanceEstimator::kObserver) s_.disturbance.remember(x);
  s_.inputs.template push<kLateDrive, L>(u_applied, V_sent);
  s_.started = true;
  s_.last_timestamp_ns = m.timestamp_ns;
  s_.phase = cursor_.next(k);
}

}  // namespace repetita::fw

// Explicit instantiation of the core for joint count `n` (one object file per count).
#define REPETITA_FW_INSTANTIATE(n)                                                              \
  namespace repetita::fw {                                                                      \
  template class TableCursor<n>;                                                                \
  template class CurrentLagInversion<n>;                                                        \
  template class Controller<n>;                                                                 \
  template void table_values_at<n>(const GainTable<n>&, std::uint32_t, TableStep<n>&);           \
  }
