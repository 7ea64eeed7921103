#include "repetita/trajectory/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace repetita::trajectory {

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

[[noreturn]] void fail(const std::string& file, const std::string& key, const std::string& expected,
                       const std::string& got) {
  throw config::ConfigError(file + ": " + key + ": expected " + expected + ", got " + got);
}

Vec3 vec3_or(const config::Fields& f, const char* key, const Vec3& dflt) {
  return f.has(key) ? f.vec3(key) : dflt;
}

}  // namespace

Vec3 Trajectory::q(double t_s) const {
  Vec3 out;
  for (int j = 0; j < 3; ++j) out(j) = offset_rad(j) + amplitude_rad(j) * std::cos(omega_radps(j) * t_s + phase_rad(j));
  return out;
}

Vec3 Trajectory::qd(double t_s) const {
  Vec3 out;
  for (int j = 0; j < 3; ++j) out(j) = -amplitude_rad(j) * omega_radps(j) * std::sin(omega_radps(j) * t_s + phase_rad(j));
  return out;
}

Vec3 Trajectory::qdd(double t_s) const {
  Vec3 out;
  for (int j = 0; j < 3; ++j) {
    out(j) = -amplitude_rad(j) * omega_radps(j) * omega_radps(j) * std::cos(omega_radps(j) * t_s + phase_rad(j));
  }
  return out;
}

Trajectory read(const config::Fields& top) {
  Trajectory out;
  const config::Fields traj = top.table("trajectory");
  traj.only({"period_s", "offset_rad", "amplitude_rad", "omega_radps", "phase_rad"});
  out.period_s = traj.positive("period_s");
  // Defaults: the paper's q_d = cos(0.1 pi t) on every joint, eq. (41).
  const Trajectory paper;
  out.offset_rad = vec3_or(traj, "offset_rad", paper.offset_rad);
  out.amplitude_rad = vec3_or(traj, "amplitude_rad", paper.amplitude_rad);
  out.omega_radps = vec3_or(traj, "omega_radps", paper.omega_radps);
  out.phase_rad = vec3_or(traj, "phase_rad", paper.phase_rad);
  return out;
}

void validate(const Trajectory& tr, double sigma_s, const std::string& file) {
  if (!(tr.period_s > 0.0) || !std::isfinite(tr.period_s)) {
    fail(file, "trajectory.period_s", "a number > 0", num(tr.period_s));
  }

  // Period a whole number of sampling periods (docs/design.md §2.4), within 1e-9 relative.
  const double steps = tr.period_s / sigma_s;
  const double n = std::round(steps);
  if (n < 2.0 || std::abs(steps - n) > 1e-9 * n) {
    fail(file, "trajectory.period_s",
         "a whole number (>= 2) of sigma_s = " + num(sigma_s) + " s", num(tr.period_s) + " s = " + num(steps) + " steps");
  }
  if (n > 10'000'000.0) fail(file, "trajectory.period_s", "at most 1e7 steps of sigma_s", num(n) + " steps");

  // The trajectory must repeat with period_s: omega_j T / (2 pi) whole (any omega if
  // the amplitude is 0).
  for (int j = 0; j < 3; ++j) {
    if (tr.amplitude_rad(j) == 0.0) continue;
    const double cycles = tr.omega_radps(j) * tr.period_s / (2.0 * kPi);
    const double c = std::round(cycles);
    if (!std::isfinite(cycles) || std::abs(cycles - c) > 1e-9 * std::max(1.0, std::abs(c))) {
      fail(file, "trajectory.omega_radps",
           "omega[" + std::to_string(j) + "] * period_s / (2 pi) a whole number (the trajectory must repeat every period_s)",
           num(tr.omega_radps(j)) + " rad/s (" + num(cycles) + " cycles per period)");
    }
  }
}

int n_steps(const Trajectory& tr, double sigma_s) { return static_cast<int>(std::llround(tr.period_s / sigma_s)); }

}  // namespace repetita::trajectory
