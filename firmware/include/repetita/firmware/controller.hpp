// The controller core: the discrete LQ repetitive controller with the robust
// time-delay term, one tick per sampling period (docs/design.md §1; paper eqs. (15),
// (25), (32), (36) and (18), with docs/design.md §2.1 and §2.9).
//
// Firmware rules: float32 only, fixed-size state, no heap (EIGEN_NO_MALLOC inside),
// no exceptions, no OS header. The same source runs in the Linux controller process,
// the SIL runner and the MCU image. The public API uses plain float arrays (no Eigen
// types), so callers do not need the firmware's Eigen configuration.
//
// Controller<N> is a template on the joint count (repetita/firmware/joints.hpp). One
// tick is a short sequence of components, each owning its state (law/*.hpp):
//   TableCursor          phase k -> the table step at k, read in place (each value
//                        interpolated where the law uses it: only what the variant
//                        reads) and the tracking error x_k = [q_d - q; qd_d - qd] (15)
//   DisturbanceEstimate  u2's bracket of (25) from x_k and the input that acted over
//                        [k-1, k] (the paper's estimate, its filtered form, or the
//                        position observer)
//   CurrentLagInversion  the armature current now (measured or modelled), for the
//                        L_a/R_a lag inversion
//   LateDrivePrediction  for a drive that applies V_k at k+1: x^_{k+1|k}, table at k+1
//   then u1 = -K x (32), u2 = pinv(B) d (25), V = sat(V_d - u1 - u2) (18), and the
//   input that was really applied goes into InputHistory for (25) at k+1 (the (36)
//   form: u_{k-1} is the whole applied input, after the clamp).
// The variant is chosen once, at init(), from the table header: init() picks the
// instantiation of the law for it, so tick() has no variant flags in its arithmetic.
// After init()/reset(): x_{-1} = x_0, u_{-1} = 0 (paper, after eq. 36), with the
// table at phase N-1 standing for step -1 (the trajectory is periodic).
#pragma once

#include <cstdint>

#include "repetita/firmware/faults.hpp"
#include "repetita/firmware/joints.hpp"
#include "repetita/firmware/law/current_lag.hpp"
#include "repetita/firmware/law/disturbance.hpp"
#include "repetita/firmware/law/input_history.hpp"
#include "repetita/firmware/law/table_cursor.hpp"
#include "repetita/firmware/table.hpp"
#include "repetita/hal/status.hpp"

namespace repetita::fw {

// The measurement the core consumes is the HAL's encoder sample.
template <int N>
using Measurement = repetita::hal::EncoderSample<N>;

struct Settings {
  bool tdc_enabled = true;          // false: u2 = 0 (the paper's Simulation 3)
  float deadline_tolerance_s = 0.f; // fault when measured period > sigma + this
  bool check_deadline = true;       // false: ignore the measured period (offline replay)
  // A joint whose reading is missing (Measurement::missing_joints) is predicted for up
  // to this many consecutive ticks (status kStatusPredicted); one more latches
  // kFaultFeedbackMissing. 0: the first missing reading latches it.
  std::uint32_t max_predicted_ticks = 0u;
};

// Motion supervision (CiA 402 style), checked every tick; off by default so a replay
// of the paper's cases is unchanged. Following error: |q_d,j - q_j| above
// `following_error_rad` on more than floor(following_error_time_s / sigma) consecutive
// ticks latches kFaultFollowingError. Position limits: a measured q_j outside
// [q_min_rad[j], q_max_rad[j]] latches kFaultPositionLimit before the law runs.
template <int N>
struct Supervision {
  float following_error_rad = 0.f;     // window; 0 = not checked
  float following_error_time_s = 0.f;  // how long the error may stay outside it
  bool position_limits = false;
  float q_min_rad[N] = {};
  float q_max_rad[N] = {};
};

// What one tick commands, plus the diagnostics the SIL trace records.
template <int N>
struct Command {
  static constexpr int kJoints = N;
  float V_v[N];              // voltage to apply (0 on every motor while faulted)
  float V_d_v[N];            // feed-forward V_d,k from the table
  float u1_v[N];             // DLQ term -K_k x_k (32)
  float u2_v[N];             // time-delay term (25); 0 when TDC is off
  float e_rad[N];            // q_d - q
  float ed_radps[N];         // qd_d - qd
  std::uint32_t phase;       // k mod N used by this tick
  std::uint32_t faults;      // latched Fault bits (0 = running)
  std::uint32_t status;      // StatusBit flags of this tick
  bool saturated;            // any motor clamped this tick (a voltage-limit status bit)
};

template <int N>
class Controller {
 public:
  static constexpr int kJoints = N;
  static constexpr int kStates = states_of(N);

  Controller() = default;

  // Validates `table` (header, joint count, counts, stride, interpolation, sigma, v_max,
  // law variant, CRC32, finite data). On success resets the controller to phase 0 and
  // returns kOk. On failure latches kFaultInvalidTable (cleared only by a later
  // successful init) and returns why; tick() then commands 0 V. The table data must
  // outlive the Controller.
  TableError init(const GainTable<N>& table, const Settings& settings = Settings{});

  // One control period. `measured_period_s` is the time since the previous tick as
  // the tick source measured it (unchecked on the first tick after init/reset).
  // Joints flagged in m.missing_joints are predicted (Settings::max_predicted_ticks).
  Command<N> tick(const Measurement<N>& m, float measured_period_s);

  // No measurement arrived this period (e.g. CAN feedback timeout): latches
  // kFaultFeedbackMissing and commands 0 V.
  Command<N> tick_without_measurement();

  // Latches `fault_bits` (e.g. kFaultHalError from the loop) and goes to the safe state.
  void latch_fault(std::uint32_t fault_bits);

  // Clears every latched fault except an invalid table, restarts the phase at
  // `phase` (mod N) and the time-delay history (x_{-1} = x_0, u_{-1} = 0 again, so the
  // term does not kick on stale history).
  void reset(std::uint32_t phase = 0u);

  void set_tdc_enabled(bool on) { settings_.tdc_enabled = on; }

  // Sets the motion supervision; false (and nothing changed) if a value is not finite,
  // the window or time is negative, or a joint's q_min > q_max. Call after init().
  bool set_supervision(const Supervision<N>& s);
  const Supervision<N>& supervision() const { return supervision_; }

  // Everything tick() carries from one period to the next, by component. Exposed so
  // that the gain generator can probe tick() as the linear map it is (its stability
  // check runs this very law, not a copy) and so tests can inspect it.
  struct State {
    std::uint32_t phase = 0u;              // phase index of the NEXT tick
    bool started = false;                  // false: next tick starts the history (x_{-1} = x_0)
    std::uint64_t last_timestamp_ns = 0u;  // the previous sample's, for the staleness check
    DisturbanceEstimate<N> disturbance{};
    CurrentLagInversion<N> current_lag{};
    InputHistory<N> inputs{};
    // No table values: the model of step k-1 that (25) reads is the table's at phase
    // k-1, read in place by the tick like the step at k.

    // Calls f(float* values, int count) for every carried value that is state of the
    // chosen variant (a value the variant never writes is left out: it would show as a
    // spurious eigenvalue 1 in the loop check).
    template <class F>
    void visit_loop_state(F&& f) {
      disturbance.visit_loop_state(f);
      inputs.visit_loop_state(f);
      current_lag.visit_loop_state(f);
    }
  };
  const State& state() const { return s_; }
  void set_state(const State& s) { s_ = s; }

  std::uint32_t faults() const { return faults_; }
  bool ok() const { return faults_ == kFaultNone; }
  std::uint32_t phase() const { return s_.phase; }
  std::uint32_t n_steps() const { return cursor_.n_steps(); }
  float sigma_s() const { return sigma_s_; }
  float v_max_v() const { return v_max_v_; }
  const Settings& settings() const { return settings_; }
  const TableCursor<N>& cursor() const { return cursor_; }

 private:
  // The law for one variant, chosen at init() (firmware/src/controller_impl.hpp).
  // It writes every field of `c` (the caller's result object: no Command is zeroed or
  // copied on the way out, ~250 instructions per tick on the M4F).
  using Law = void (Controller::*)(const Measurement<N>&, std::uint32_t predicted, Command<N>& c);
  template <DisturbanceEstimator D, CurrentLag L, bool kLateDrive>
  void law(const Measurement<N>& m, std::uint32_t predicted, Command<N>& c);
  bool may_predict(std::uint32_t missing);
  static Law law_for(const LawVariant<N>& v);
  template <CurrentLag L>
  void predict_late_drive(const typename TableCursor<N>::Ref& now, const float (&u2_k)[N], const float (&qd_now)[N],
                          float (&x_fb)[kStates], float (&i_now)[N]) const;

  Command<N> safe_command() const;  // the one "all off" path: 0 V, current fault word
  void write_safe_command(Command<N>& c) const;  // the same, into c
  void enter_safe_state(std::uint32_t fault_bits);
  std::uint32_t sample_faults(const Measurement<N>& m, float measured_period_s) const;
  std::uint32_t period_faults(float measured_period_s) const;
  bool following_error_exceeded(const Command<N>& c);

  TableCursor<N> cursor_{};
  const LawVariant<N>* variant_ = nullptr;
  Law law_ = nullptr;
  Settings settings_{};
  float sigma_s_ = 0.f;
  float v_max_v_ = 0.f;
  // Derived at init() / set_supervision(), so that the tick tests one value each:
  float period_ok_max_s_ = 0.f;   // sigma + deadline tolerance (FLT_MAX if that is +inf)
  bool needs_current_ = false;    // the table's law reads the measured current
  bool following_error_on_ = false;  // supervision_.following_error_rad > 0
  std::uint32_t faults_ = kFaultNotInitialized;
  State s_{};
  Supervision<N> supervision_{};
  std::uint32_t following_error_ticks_allowed_ = 0u;
  std::uint32_t ticks_outside_window_[N] = {};  // consecutive, per joint
  std::uint32_t predicted_in_a_row_[N] = {};    // consecutive predicted ticks, per joint
  bool predicting_ = false;                      // some count above is not 0
};

// Table values at phase p (0 <= p < N), interpolated per the header; exposed for
// tests and tools. `out` receives every field.
template <int N>
void table_values_at(const GainTable<N>& table, std::uint32_t phase, TableStep<N>& out);

// Every count is instantiated in the library, one object file each (firmware/CMakeLists.txt).
#define REPETITA_FW_EXTERN(n)                     \
  extern template class Controller<n>;            \
  extern template void table_values_at<n>(const GainTable<n>&, std::uint32_t, TableStep<n>&);
REPETITA_FW_EXTERN(1)
REPETITA_FW_EXTERN(2)
REPETITA_FW_EXTERN(3)
REPETITA_FW_EXTERN(4)
REPETITA_FW_EXTERN(5)
REPETITA_FW_EXTERN(6)
REPETITA_FW_EXTERN(7)
#undef REPETITA_FW_EXTERN

}  // namespace repetita::fw
