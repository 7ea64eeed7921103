// The desired trajectory of a controller configuration (gains/*.toml, [trajectory]),
// periodic with period_s. The gain generator builds the table along it; the robot-sim
// measures the plant's truth error against it (as SIL does against the table's q_d).
#pragma once

#include "repetita/model/toml_fields.hpp"

#include <Eigen/Core>

#include <string>

namespace repetita::trajectory {

using Vec3 = Eigen::Vector3d;

// q_d,j(t) = offset_j + amplitude_j cos(omega_j t + phase_j), with analytic derivatives.
struct Trajectory {
  double period_s = 20.0;
  Vec3 offset_rad = Vec3::Zero();
  Vec3 amplitude_rad = Vec3::Ones();
  Vec3 omega_radps = Vec3::Constant(0.1 * 3.14159265358979323846);  // eq. (41)
  Vec3 phase_rad = Vec3::Zero();

  Vec3 q(double t_s) const;
  Vec3 qd(double t_s) const;
  Vec3 qdd(double t_s) const;
};

// Reads the [trajectory] table of a configuration file (`top` is its top level).
// Throws ConfigError ("<file>: trajectory.<key>: expected ..., got ...") on bad input.
Trajectory read(const config::Fields& top);

// The trajectory sampled every sigma_s: period_s > 0 and a whole number (>= 2, at most
// 1e7) of sigma_s, and every joint repeats every period_s (omega_j period_s / (2 pi)
// whole; any omega if the amplitude is 0). Throws ConfigError naming `file` and the key.
void validate(const Trajectory& tr, double sigma_s, const std::string& file);

// N = period_s / sigma_s (validate() has checked it is whole); step k is at t = k sigma_s.
int n_steps(const Trajectory& tr, double sigma_s);

}  // namespace repetita::trajectory
