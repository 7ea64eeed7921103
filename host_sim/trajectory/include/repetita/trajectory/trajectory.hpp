// The desired trajectory of a controller configuration (gains/*.toml, [trajectory]),
// periodic with period_s. The gain generator builds the table along it; the robot-sim
// measures the plant's truth error against it (as SIL does against the table's q_d).
// One implementation of every kind (docs/trajectories.md):
//   cosine   q_d,j = offset_j + amplitude_j cos(omega_j t + phase_j) (eq. 41; the default)
//   fourier  finite Fourier series (Swevers et al. 1997), analytic derivatives
//   spline   periodic cubic spline through waypoints (GSL cspline-periodic): q, qd, qdd
//            continuous across every knot and across the wrap
//   csv      sampled positions over one period (a CSV file), fitted by the same spline
// A template on the joint count N (the robot's), instantiated for REPETITA_HOST_JOINT_COUNTS.
#pragma once

#include "repetita/model/robot.hpp"
#include "repetita/model/toml_fields.hpp"

#include <Eigen/Core>

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace repetita::trajectory {

using model::Vec;

enum class Kind { kCosine, kFourier, kSpline, kCsv };
const char* to_string(Kind k);  // "cosine" | "fourier" | "spline" | "csv"

// q_j(t) = q0_j + sum_{l=1..L_j} a_jl/(omega_f l) sin(omega_f l t) - b_jl/(omega_f l) cos(omega_f l t).
struct FourierSeries {
  double omega_f_radps = 0.0;
  std::vector<double> q0_rad;               // per joint
  std::vector<std::vector<double>> a_radps;  // [joint][l - 1]
  std::vector<std::vector<double>> b_radps;  // [joint][l - 1], same length as a of the joint
};

// A periodic cubic spline per joint through knots t_0 < ... < t_{n-1} in [0, period),
// wrapping from t_{n-1} to t_0 + period (gsl_interp_cspline_periodic: q, qd, qdd
// continuous everywhere). Copies share the immutable GSL state.
class PeriodicSpline {
 public:
  // At least kMinKnots knots; knot_q_rad[j][i] is joint j at t_s[i]. The caller checks
  // the times (read() does, naming the key); throws std::invalid_argument otherwise.
  PeriodicSpline(std::vector<double> t_s, std::vector<std::vector<double>> knot_q_rad, double period_s);
  PeriodicSpline() = default;

  static constexpr int kMinKnots = 3;

  bool empty() const { return gsl_ == nullptr; }
  int joints() const { return static_cast<int>(knot_q_.size()); }
  double period_s() const { return period_s_; }
  const std::vector<double>& knot_t_s() const { return t_; }
  const std::vector<std::vector<double>>& knot_q_rad() const { return knot_q_; }

  // Derivative `deriv` (0, 1, 2) of joint j at t (any t: reduced into [t_0, t_0 + period)).
  double eval(int joint, int deriv, double t_s) const;
  // The same at t_0 + period exactly, from the last piece: the left limit at the wrap.
  double eval_wrap_end(int joint, int deriv) const;

 private:
  struct Gsl;
  std::vector<double> t_;
  std::vector<std::vector<double>> knot_q_;
  double period_s_ = 0.0;
  std::shared_ptr<const Gsl> gsl_;
};

template <int N>
struct Trajectory {
  Kind kind = Kind::kCosine;
  double period_s = 20.0;

  // kCosine. Defaults: the paper's q_d = cos(0.1 pi t) on every joint, eq. (41).
  Vec<N> offset_rad = Vec<N>::Zero();
  Vec<N> amplitude_rad = Vec<N>::Ones();
  Vec<N> omega_radps = Vec<N>::Constant(0.1 * 3.14159265358979323846);  // eq. (41)
  Vec<N> phase_rad = Vec<N>::Zero();

  FourierSeries fourier;   // kFourier
  PeriodicSpline spline;   // kSpline, kCsv
  std::string csv_file;    // kCsv: the file, resolved against the config's directory

  // Feasibility (generator): |V_d| <= max_feedforward_share v_max_v on every joint, so
  // feedback keeps the rest of the voltage range. Not part of the trajectory itself.
  double max_feedforward_share = 0.8;

  Vec<N> q(double t_s) const;
  Vec<N> qd(double t_s) const;
  Vec<N> qdd(double t_s) const;
  // q, qd and qdd at once, the same values as the three calls (a cosine's cos is shared
  // by q and qdd).
  void sample(double t_s, Vec<N>& q_out, Vec<N>& qd_out, Vec<N>& qdd_out) const;

  // Derivative `deriv` (0, 1, 2) just before and just after the wrap: cosine and
  // Fourier the formula at t = period_s and at t = 0; splines the last piece at its end
  // t_0 + period_s and the first piece at t_0 (their wrap is at the first knot). The
  // wrap check compares the two.
  struct Wrap {
    Vec<N> before, after;
    double t_s = 0.0;  // where the wrap is, in [0, period_s)
  };
  Wrap wrap(int deriv) const;
};

// Reads the [trajectory] table of a configuration file (`top` is its top level); a csv
// file is resolved against the directory of top.file(). Throws ConfigError
// ("<file>: trajectory.<key>: expected ..., got ..."; "<csv>:<line>: ..." for the CSV)
// on bad input, including waypoint times not strictly increasing or outside
// [0, period_s), fewer than PeriodicSpline::kMinKnots, arrays not of the robot's joint
// count, non-finite numbers, CSV ends that do not meet within end_tolerance_rad.
template <int N>
Trajectory<N> read(const config::Fields& top);

// The trajectory sampled every sigma_s: period_s > 0 and a whole number (>= 2, at most
// 1e7) of sigma_s, and every joint repeats every period_s (cosine: omega_j period_s /
// (2 pi) whole, any omega if the amplitude is 0; Fourier: omega_f period_s / (2 pi) a
// whole number >= 1). Throws ConfigError naming `file` and the key.
template <int N>
void validate(const Trajectory<N>& tr, double sigma_s, const std::string& file);

// N = period_s / sigma_s (validate() has checked it is whole); step k is at t = k sigma_s.
template <int N>
int n_steps(const Trajectory<N>& tr, double sigma_s);

// What the sampled trajectory does against the robot's limits and at the wrap, per joint.
struct JointReport {
  double q_min_rad = 0.0, q_min_t_s = 0.0;
  double q_max_rad = 0.0, q_max_t_s = 0.0;
  double qd_max_abs_radps = 0.0, qd_max_t_s = 0.0;
  double qdd_max_abs_radps2 = 0.0;
  // |x(wrap^-) - x(wrap^+)| for q, qd, qdd (Trajectory::wrap).
  std::array<double, 3> wrap_jump{};
};

struct FeasibilityReport {
  std::vector<JointReport> joints;
  std::vector<std::string> failures;  // one line each: file, joint, time, quantity
};

// Relative tolerance of the wrap check: |x(T^-) - x(0)| <= kWrapTol max(1, max_k |x_k|).
inline constexpr double kWrapTol = 1e-9;

// Checks the trajectory sampled at t = k sigma_s (k = 0..N-1) against `limits` (joint
// position range, |qd| bound) and the periodicity of q, qd, qdd at the wrap. The worst
// violation of each joint and quantity becomes one line of `failures`, e.g.
// "<file>: trajectory: expected q_d <= q_max_rad = 1.5 rad (robot file) on joint 2, got 1.7 rad at t = 3.2 s".
template <int N>
FeasibilityReport check_feasibility(const Trajectory<N>& tr, double sigma_s,
                                    const std::array<model::JointLimits, N>& limits, const std::string& file);

// The same check fed with samples the caller computes anyway (the generator): add() every
// step k = 0..N-1 in order with q, qd, qdd at t = k sigma_s (Trajectory::sample), then
// report(); the result is check_feasibility's.
template <int N>
class FeasibilityCheck {
 public:
  FeasibilityCheck();
  void add(int k, double t_s, const Vec<N>& q, const Vec<N>& qd, const Vec<N>& qdd);
  FeasibilityReport report(const Trajectory<N>& tr, const std::array<model::JointLimits, N>& limits,
                           const std::string& file) const;

 private:
  std::vector<JointReport> joints_;
  std::array<double, N> scale_q_{}, scale_qd_{}, scale_qdd_{};
};

#define REPETITA_TRAJECTORY_EXTERN(n)                                                                  \
  extern template struct Trajectory<n>;                                                                \
  extern template Trajectory<n> read<n>(const config::Fields&);                                        \
  extern template void validate<n>(const Trajectory<n>&, double, const std::string&);                  \
  extern template int n_steps<n>(const Trajectory<n>&, double);                                        \
  extern template FeasibilityReport check_feasibility<n>(const Trajectory<n>&, double,                 \
                                                         const std::array<model::JointLimits, n>&, const std::string&); \
  extern template class FeasibilityCheck<n>;
REPETITA_HOST_JOINT_COUNTS(REPETITA_TRAJECTORY_EXTERN)
#undef REPETITA_TRAJECTORY_EXTERN

}  // namespace repetita::trajectory
