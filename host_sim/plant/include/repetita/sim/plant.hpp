// The true plant: the paper's arm (true parameters) driven by three DC motors, with a
// disturbance voltage, a fixed-step RK4 integrator and a measurement model.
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
#include <random>
#include <vector>

namespace repetita::sim {

using model::Mat3;
using model::Vec3;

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
};

struct State {
  Vec3 q_rad = Vec3::Zero();
  Vec3 qd_radps = Vec3::Zero();
  Vec3 i_a = Vec3::Zero();  // armature current; a state only with inductance
};

class Plant {
 public:
  // Throws std::invalid_argument for substeps < 1, non-finite initial state, or
  // inductance requested with some L_a <= 0, inductance_scale not finite and > 0, or
  // actuation_delay_steps not 0 or 1. With inductance the initial current is
  // the zero-voltage steady state i = -K_b qd0 / (r R_a).
  Plant(model::RobotParams true_params, PlantOptions options, const Vec3& q0_rad, const Vec3& qd0_radps);

  // Advances by dt_s with the applied voltage and xi_v held constant (zero-order hold),
  // in options.substeps RK4 steps. The applied voltage is V_v, or with
  // actuation_delay_steps = 1 the previous call's V_v. Throws std::invalid_argument if
  // dt_s is not > 0.
  void step(const Vec3& V_v, const Vec3& xi_v, double dt_s);

  const State& state() const { return x_; }
  double time_s() const { return t_s_; }
  // Armature current now (the state with inductance, else algebraic with the input of
  // the last step; zero before the first step and with open circuits).
  Vec3 current_a() const;
  // Joint acceleration at the current state for the given input (the model's qdd).
  Vec3 acceleration(const Vec3& V_v, const Vec3& xi_v) const;
  // Mechanical energy: links (kinetic + potential) plus rotor kinetic energy [J].
  double energy_j() const;

  const model::RobotParams& params() const { return p_; }
  const PlantOptions& options() const { return opt_; }

 private:
  struct Deriv {
    Vec3 qd, qdd, di;
  };
  Deriv derivative(const State& x, const Vec3& u_v) const;
  Vec3 current(const State& x, const Vec3& u_v) const;

  model::RobotParams p_;
  PlantOptions opt_;
  State x_;
  double t_s_ = 0.0;
  Vec3 last_u_v_ = Vec3::Zero();
  Vec3 pending_V_v_ = Vec3::Zero();  // the command a delayed drive applies next
  Vec3 Kb_over_r_, Km_over_r_, Jm_over_r2_, Bm_over_r2_, Ra_, La_;
};

// Piecewise-constant disturbance voltage (docs/design.md §2.5): per motor, level n (held on
// [n hold_s, (n+1) hold_s)) is uniform in [-amplitude_v, amplitude_v). Levels come from
// std::mt19937_64(seed) in order n = 0, 1, ...; motors 0, 1, 2 take consecutive draws.
// A 64-bit draw x maps to u = (x >> 11) * 2^-53 in [0, 1) (exact in double, the same on
// every platform, unlike std::uniform_real_distribution), level = amplitude (2u - 1).
class DisturbanceGenerator {
 public:
  // Throws std::invalid_argument for amplitude_v < 0 or hold_s <= 0 (or non-finite).
  DisturbanceGenerator(std::uint64_t seed, double amplitude_v, double hold_s);

  // The disturbance at time t_s >= 0. The level index is floor(t_s / hold_s) with a
  // relative tolerance of 1e-9, so t = k * sigma that is a boundary up to round-off
  // already gets the new level.
  Vec3 at(double t_s);
  std::size_t level_index(double t_s) const;

  double amplitude_v() const { return amplitude_v_; }
  double hold_s() const { return hold_s_; }

 private:
  std::mt19937_64 rng_;
  double amplitude_v_;
  double hold_s_;
  std::vector<Vec3> levels_;
};

struct MeasurementOptions {
  enum class Position { exact, encoder };
  enum class Velocity { exact, backward_difference };
  Position position = Position::exact;
  // Encoder counts per JOINT revolution, per joint, used with Position::encoder. A
  // motor-shaft encoder of n counts per motor revolution gives n / r per joint
  // revolution (the scenario loader does that conversion).
  std::array<long long, 3> counts_per_rev{};
  Velocity velocity = Velocity::exact;
  // The drives also report the measured armature current (Plant::current_a()).
  bool current = false;
};

struct Measurement {
  double t_s = 0.0;
  Vec3 q_rad = Vec3::Zero();     // exact, or counts * 2 pi / counts_per_rev
  Vec3 qd_radps = Vec3::Zero();  // exact, or backward difference of q_rad
  std::array<long long, 3> counts{};  // encoder counts (0 with exact position)
  Vec3 i_a = Vec3::Zero();       // armature current, when MeasurementOptions::current
};

// What the controller sees. Call measure() once per control period, in time order:
// the backward difference uses the previous call's q_rad and t_s; the first call
// (no previous sample) reports qd = 0 rather than the exact velocity.
class MeasurementModel {
 public:
  // Throws std::invalid_argument if the encoder is selected with a counts_per_rev <= 0.
  explicit MeasurementModel(MeasurementOptions options);
  Measurement measure(const Plant& plant);

  // The encoder reading of angle q_rad: the nearest count, halves away from zero.
  static long long counts(double q_rad, long long counts_per_rev);

  const MeasurementOptions& options() const { return opt_; }

 private:
  MeasurementOptions opt_;
  bool have_previous_ = false;
  Measurement previous_;
};

}  // namespace repetita::sim
