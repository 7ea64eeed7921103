// The true plant: an arm (true parameters) driven by one DC motor per joint, with a
// disturbance voltage, a fixed-step RK4 integrator and a measurement model. A template
// on the joint count N, instantiated for REPETITA_HOST_JOINT_COUNTS.
//
// Motor i (SI units, diagonal motor matrices; docs/derivation.md "True plant"):
//   circuit        L_a di/dt + R_a i + K_b qd / r = V + xi        (inductance modelled)
//                  i = (V + xi - K_b qd / r) / R_a                 (inductance neglected)
//   torque balance K_m i = (J_m / r) qdd + (B_m / r) qd + r (D qdd + C qd + g)
// With the inductance neglected this is exactly eq. (2), M qdd + N qd + W = V + xi,
// i.e. the paper's xi of eq. (1) is minus the xi_v passed here (the disturbance is
// "given to the input of each motor", so it is added to V). docs/design.md §2.5 and §2.7.
#pragma once

#include "repetita/model/robot.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <random>
#include <vector>

namespace repetita::sim {

using model::Mat;
using model::Vec;

struct PlantOptions {
  // false: armature current algebraic (the paper's cases); true: current is a state
  // integrated with L_a from the true parameters (the realistic cases).
  bool inductance = false;
  // RK4 sub-steps per step() call; with one step() per control period sigma the
  // default makes the integration step sigma/10.
  int substeps = 10;
  // Motor circuits open (bridge off): no current, so no motor torque and no back-EMF
  // damping; V and xi are ignored. For energy checks and drive-off faults.
  bool open_circuit = false;
  // True L_a = inductance_scale * the robot file's L_a (real inductance varies with
  // current and temperature; the realistic cases sweep it). Only with inductance.
  double inductance_scale = 1.0;
  // 0: the drive applies each command at once (the paper). 1: it applies it at the next
  // SYNC, one period late, as synchronous CANopen PDOs do; step() then applies the V of
  // the previous call (0 V before the first) and keeps this one for the next.
  int actuation_delay_steps = 0;
  // Coulomb friction (the motors' coulomb_pos_Nm / coulomb_neg_Nm, motor side) is
  // regularised as c tanh(omega_m / band) over this motor-side speed band [rad/s]: a
  // smooth term RK4 can integrate (stiff: its time constant needs small sub-steps,
  // docs/dynamics.md). Not used when every motor's Coulomb friction is zero.
  double coulomb_band_radps = 0.01;
};

template <int N>
struct State {
  Vec<N> q_rad = Vec<N>::Zero();
  Vec<N> qd_radps = Vec<N>::Zero();
  Vec<N> i_a = Vec<N>::Zero();  // armature current; a state only with inductance
};

template <int N>
class Plant {
 public:
  // Throws std::invalid_argument for substeps < 1, non-finite initial state, or
  // inductance requested with some L_a <= 0, inductance_scale not finite and > 0, or
  // actuation_delay_steps not 0 or 1. With inductance the initial current is
  // the zero-voltage steady state i = -K_b qd0 / (r R_a).
  Plant(model::RobotParams<N> true_params, PlantOptions options, const Vec<N>& q0_rad, const Vec<N>& qd0_radps);

  // Advances by dt_s with the applied voltage and xi_v held constant (zero-order hold),
  // in options.substeps RK4 steps. The applied voltage is V_v, or with
  // actuation_delay_steps = 1 the previous call's V_v. Throws std::invalid_argument if
  // dt_s is not > 0.
  void step(const Vec<N>& V_v, const Vec<N>& xi_v, double dt_s);

  const State<N>& state() const { return x_; }
  double time_s() const { return t_s_; }
  // Armature current now (the state with inductance, else algebraic with the input of
  // the last step; zero before the first step and with open circuits).
  Vec<N> current_a() const;
  // Joint acceleration at the current state for the given input (the model's qdd).
  Vec<N> acceleration(const Vec<N>& V_v, const Vec<N>& xi_v) const;
  // Mechanical energy: links (kinetic + potential) plus rotor kinetic energy [J].
  double energy_j() const;

  const model::RobotParams<N>& params() const { return p_; }
  const PlantOptions& options() const { return opt_; }

 private:
  struct Deriv {
    Vec<N> qdd, di;  // dq/dt is the stage state's qd
  };
  Vec<N> drive(const Vec<N>& u_v) const;
  Deriv derivative(const State<N>& x, const Vec<N>& u_v, const Vec<N>& drive_nm) const;
  Vec<N> current(const State<N>& x, const Vec<N>& u_v) const;
  Vec<N> coulomb_joint_torque(const Vec<N>& qd) const;

  model::RobotParams<N> p_;
  PlantOptions opt_;
  State<N> x_;
  double t_s_ = 0.0;
  Vec<N> last_u_v_ = Vec<N>::Zero();
  Vec<N> pending_V_v_ = Vec<N>::Zero();  // the command a delayed drive applies next
  Vec<N> Kb_over_r_, Km_over_r_, Jm_over_r2_, Bm_over_r2_, Ra_, La_;
  Vec<N> Km_over_rRa_, damping_;  // see Plant::drive
  Vec<N> coulomb_pos_, coulomb_neg_, r_;
  bool coulomb_ = false;  // some motor has Coulomb friction
  std::shared_ptr<const model::ClosedFormArm> closed_form_;  // the paper's arm: its terms precomputed
};

// Piecewise-constant disturbance voltage (docs/design.md §2.5): per motor, level n (held on
// [n hold_s, (n+1) hold_s)) is uniform in [-amplitude_v, amplitude_v). Levels come from
// std::mt19937_64(seed) in order n = 0, 1, ...; motors 0, 1, 2 take consecutive draws.
// A 64-bit draw x maps to u = (x >> 11) * 2^-53 in [0, 1) (exact in double, the same on
// every platform, unlike std::uniform_real_distribution), level = amplitude (2u - 1).
template <int N>
class DisturbanceGenerator {
 public:
  // Throws std::invalid_argument for amplitude_v < 0 or hold_s <= 0 (or non-finite).
  DisturbanceGenerator(std::uint64_t seed, double amplitude_v, double hold_s);

  // The disturbance at time t_s >= 0. The level index is floor(t_s / hold_s) with a
  // relative tolerance of 1e-9, so t = k * sigma that is a boundary up to round-off
  // already gets the new level.
  Vec<N> at(double t_s);
  std::size_t level_index(double t_s) const;

  double amplitude_v() const { return amplitude_v_; }
  double hold_s() const { return hold_s_; }

 private:
  std::mt19937_64 rng_;
  double amplitude_v_;
  double hold_s_;
  std::vector<Vec<N>> levels_;
};

// The kinds of sensing, the same for every joint count.
struct MeasurementKinds {
  enum class Position { exact, encoder };
  enum class Velocity { exact, backward_difference };
};

template <int N>
struct MeasurementOptions : MeasurementKinds {
  Position position = Position::exact;
  // Encoder counts per JOINT revolution, per joint, used with Position::encoder. A
  // motor-shaft encoder of n counts per motor revolution gives n / r per joint
  // revolution (the scenario loader does that conversion).
  std::array<long long, N> counts_per_rev{};
  Velocity velocity = Velocity::exact;
  // The drives also report the measured armature current (Plant::current_a()).
  bool current = false;
};

template <int N>
struct Measurement {
  double t_s = 0.0;
  Vec<N> q_rad = Vec<N>::Zero();     // exact, or counts * 2 pi / counts_per_rev
  Vec<N> qd_radps = Vec<N>::Zero();  // exact, or backward difference of q_rad
  std::array<long long, N> counts{};  // encoder counts (0 with exact position)
  Vec<N> i_a = Vec<N>::Zero();       // armature current, when MeasurementOptions::current
};

// What the controller sees. Call measure() once per control period, in time order:
// the backward difference uses the previous call's q_rad and t_s; the first call
// (no previous sample) reports qd = 0 rather than the exact velocity.
template <int N>
class MeasurementModel {
 public:
  // Throws std::invalid_argument if the encoder is selected with a counts_per_rev <= 0.
  explicit MeasurementModel(MeasurementOptions<N> options);
  Measurement<N> measure(const Plant<N>& plant);

  // The encoder reading of angle q_rad: the nearest count, halves away from zero.
  static long long counts(double q_rad, long long counts_per_rev);

  const MeasurementOptions<N>& options() const { return opt_; }

 private:
  MeasurementOptions<N> opt_;
  bool have_previous_ = false;
  Measurement<N> previous_;
};

#define REPETITA_PLANT_EXTERN(n)               \
  extern template class Plant<n>;               \
  extern template class DisturbanceGenerator<n>; \
  extern template class MeasurementModel<n>;
REPETITA_HOST_JOINT_COUNTS(REPETITA_PLANT_EXTERN)
#undef REPETITA_PLANT_EXTERN

}  // namespace repetita::sim
