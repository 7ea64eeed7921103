// The controller core: the discrete LQ repetitive controller with the robust
// time-delay term, one tick per sampling period (DESIGN.md, "The control law in one
// screen"; paper eqs. (25), (32), (36) with DESIGN errata 1 and 9).
//
// Firmware rules: float32 only, fixed-size state, no heap (EIGEN_NO_MALLOC inside),
// no exceptions, no OS header. The same source runs in the Linux controller process,
// the SIL runner and the MCU image. The public API uses plain float arrays (no Eigen
// types), so callers do not need the firmware's Eigen configuration.
//
// Per tick k (phase p = k mod N, table values at p interpolated when stride > 1):
//   x_k  = [q_d - q; qd_d - qd]                         tracking error (6)
//   u1_k = -K_k x_k                                     DLQ term (32)
//   u2_k = Mh_k/sigma * (-xv_k + A_lower_{k-1} xv_{k-1} + B_lower_{k-1} u_{k-1})
//          only the velocity rows of (25): pinv(B_k) = [0, Mh_k/sigma] and the
//          lower-left block of A_{k-1} is 0; u_{k-1} is the APPLIED input
//          V_d,k-1 - V_{k-1} after clamping (errata 1 and 9)
//   V_k  = clamp(V_d,k - (u1_k + u2_k), +-v_max)        (18)
// After init()/reset(): x_{-1} = x_0, u_{-1} = 0 (paper, after eq. 36), with the
// table at phase N-1 standing for step -1 (the trajectory is periodic).
//
// Variants beyond the paper (TableHeader::estimator, docs/derivation.md §11), chosen
// offline in the controller TOML; the paper's law is estimator = kPaper, no current
// lag, no delay, and gives bit-identical commands to the law above:
//   kFiltered   d_k = d_{k-1} + beta (d_raw,k - d_{k-1}), d_raw the bracket of (25)
//   kObserver   x^ and w^ from the position error: predict e^ + sigma ed^,
//               A_lower ed^ + B_lower a_{k-1} + w^, w^; correct with gains l * (e - e^-)
//   delay 1     the drive applies V_k at k+1: feed back x^_{k+1|k} = A_k x^_k +
//               B_k (a_k - u2_k) with the table at phase k+1
//   current lag V = V* + g (V* - (R_a i + K_b/r qd)): inverts the nominal L_a/R_a lag
//               over one period, i measured or from the nominal circuit model
#pragma once

#include <cstdint>

#include "repetita/firmware/faults.hpp"
#include "repetita/firmware/table.hpp"
#include "repetita/hal/status.hpp"

namespace repetita::fw {

static_assert(kJoints == repetita::hal::kJoints, "firmware and HAL joint counts differ");

// The measurement the core consumes is the HAL's encoder sample.
using Measurement = repetita::hal::EncoderSample;

struct Settings {
  bool tdc_enabled = true;          // false: u2 = 0 (the paper's Simulation 3)
  float deadline_tolerance_s = 0.f; // fault when measured period > sigma + this
  bool check_deadline = true;       // false: ignore the measured period (offline replay)
};

// What one tick commands, plus the diagnostics the SIL trace records.
struct Command {
  float V_v[kJoints];        // voltage to apply (0 on every motor while faulted)
  float V_d_v[kJoints];      // feed-forward V_d,k from the table
  float u1_v[kJoints];       // DLQ term -K_k x_k (32)
  float u2_v[kJoints];       // time-delay term (25); 0 when TDC is off
  float e_rad[kJoints];      // q_d - q
  float ed_radps[kJoints];   // qd_d - qd
  std::uint32_t phase;       // k mod N used by this tick
  std::uint32_t faults;      // latched Fault bits (0 = running)
  std::uint32_t status;      // StatusBit flags of this tick
  bool saturated;            // any motor clamped this tick (same as status bits 0..2)
};

class Controller {
 public:
  Controller() = default;

  // Validates `table` (header, counts, stride, interpolation, sigma, v_max, CRC32,
  // finite data). On success resets the controller to phase 0 and returns kOk. On
  // failure latches kFaultInvalidTable (cleared only by a later successful init) and
  // returns why; tick() then commands 0 V. The table data must outlive the Controller.
  TableError init(const GainTable& table, const Settings& settings = Settings{});

  // One control period. `measured_period_s` is the time since the previous tick as
  // the tick source measured it (unchecked on the first tick after init/reset).
  Command tick(const Measurement& m, float measured_period_s);

  // No measurement arrived this period (e.g. CAN feedback timeout): latches
  // kFaultFeedbackMissing and commands 0 V.
  Command tick_without_measurement();

  // Latches `fault_bits` (e.g. kFaultHalError from the loop) and goes to the safe state.
  void latch_fault(std::uint32_t fault_bits);

  // Clears every latched fault except an invalid table, restarts the phase at
  // `phase` (mod N) and the time-delay history (x_{-1} = x_0, u_{-1} = 0 again, so the
  // term does not kick on stale history).
  void reset(std::uint32_t phase = 0u);

  void set_tdc_enabled(bool on) { settings_.tdc_enabled = on; }

  // Everything tick() carries from one period to the next. Exposed so that the gain
  // generator can probe tick() as the linear map it is (its stability check runs this
  // very law, not a copy) and so tests can inspect it.
  struct History {
    std::uint32_t phase;            // phase index of the NEXT tick
    bool have;                      // false: next tick uses x_{-1} = x_0, u_{-1} = 0
    std::uint64_t last_timestamp_ns;
    float x_prev[kStates];          // x_{k-1} (the measured error; kObserver: unused)
    float u_prev[kJoints];          // applied u_{k-1} = V_d - V*_{k-1} (current-free sense)
    float u_prev2[kJoints];         // u_{k-2}: what a one-period-late drive applied over [k-1, k]
    float V_prev[kJoints];          // V_{k-1} sent to the drive
    float V_prev2[kJoints];         // V_{k-2}
    float d_v[kJoints];             // disturbance term in velocity units: u2 = pinvB d_v
    float x_hat[kStates];           // kObserver: estimated error state
    float i_hat[kJoints];           // CurrentLag::kModel: estimated armature current
    float A_lower_prev[kJoints * kJoints];  // table A_lower at k-1
    float B_lower_prev[kJoints * kJoints];  // table B_lower at k-1
  };
  const History& history() const { return h_; }
  void set_history(const History& h) { h_ = h; }

  std::uint32_t faults() const { return faults_; }
  bool ok() const { return faults_ == kFaultNone; }
  std::uint32_t phase() const { return h_.phase; }
  std::uint32_t n_steps() const { return n_steps_; }
  float sigma_s() const { return sigma_s_; }
  float v_max_v() const { return v_max_v_; }
  const Settings& settings() const { return settings_; }

 private:
  Command safe_command() const;  // the one "all off" path: 0 V, current fault word
  void enter_safe_state(std::uint32_t fault_bits);

  const TableHeader* header_ = nullptr;
  const TableStep* steps_ = nullptr;
  Settings settings_{};
  std::uint32_t n_steps_ = 0u;
  std::uint32_t stride_ = 1u;
  std::uint32_t n_stored_ = 0u;
  bool linear_ = true;
  float sigma_s_ = 0.f;
  float v_max_v_ = 0.f;

  EstimatorParams est_{};

  // State between ticks: fixed-size.
  std::uint32_t faults_ = kFaultNotInitialized;
  History h_{};
};

// Table values at phase p (0 <= p < N), interpolated per the header; exposed for
// tests and tools. `out` receives every field.
void table_values_at(const GainTable& table, std::uint32_t phase, TableStep& out);

}  // namespace repetita::fw
