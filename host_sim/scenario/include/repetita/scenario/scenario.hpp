// A simulation scenario (gains/sim*.toml): which controller configuration (table),
// which true robot, initial state, duration, disturbance, plant and measurement model,
// TDC on/off, and the paper's reported figures for the results table. Read by the SIL
// runner and by the robot-sim process, so both run the same case.
#pragma once

#include "repetita/sim/plant.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <string>

namespace repetita::scenario {

struct PaperReference {
  std::string figure;                                    // e.g. "Fig. 5"
  std::optional<Eigen::Vector3d> max_abs_error_rad;      // per joint, as the paper reports
  std::optional<double> final_error_norm_rad;            // set-point cases: bound at the end
};

struct Scenario {
  std::string name;                  // e.g. "sim2"
  std::string file;                  // the scenario file as given
  std::string description;
  std::string controller_config;     // path of the controller TOML (resolved against `file`)
  std::string true_robot;            // path of the true robot TOML (resolved)
  double true_scale = 1.0;           // true plant = robot file scaled (1 = as written)
  double duration_s = 0.0;
  bool tdc = true;                   // time-delay controller on (eq. 25); off = Simulation 3

  bool start_on_trajectory = true;   // q(0) = q_d(0), qd(0) = qd_d(0)
  Eigen::Vector3d q0_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d qd0_radps = Eigen::Vector3d::Zero();

  sim::PlantOptions plant;           // [plant]: inductance (docs/design.md §2.7), RK4 sub-steps

  std::uint64_t disturbance_seed = 1;
  double disturbance_amplitude_v = 4.0;   // docs/design.md §2.5
  double disturbance_hold_s = 2.0;

  sim::MeasurementOptions measurement;    // [measurement]: exact or encoder q, exact or differenced qd

  PaperReference paper;
};

// Throws repetita::config::ConfigError naming file and key on bad input.
Scenario load_scenario(const std::string& path);

}  // namespace repetita::scenario
