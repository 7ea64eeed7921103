// Controller configuration (gains/*.toml): the nominal robot, the periodic desired
// trajectory, the sampling period, Q/R and the Riccati variant, and the table layout.
// Everything the gain generator needs; nothing else. See gains/paper-95.toml for the
// file format (documented in its header comment).
#pragma once

#include "repetita/firmware/table.hpp"
#include "repetita/model/robot.hpp"
#include "repetita/model/toml_fields.hpp"
#include "repetita/trajectory/trajectory.hpp"

#include <Eigen/Core>

#include <string>

namespace repetita::gaingen {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Mat63 = Eigen::Matrix<double, 6, 3>;
using Mat36 = Eigen::Matrix<double, 3, 6>;

using config::ConfigError;

// The joint count of the host chain (model, generator, SIL): the paper arm's closed-form
// model's. The firmware types are instantiated for it.
inline constexpr int kJoints = model::kJoints;
using TableHeader = fw::TableHeader<kJoints>;
using TableStep = fw::TableStep<kJoints>;
using GainTable = fw::GainTable<kJoints>;
using LawVariant = fw::LawVariant<kJoints>;

using Trajectory = trajectory::Trajectory;  // [trajectory], host_sim/trajectory

enum class Riccati {
  kPaperForward,  // eqs. (34)-(35) as printed: forward in k from p_{-1} = 0
  kPeriodic,      // standard periodic LQR: backward recursion iterated over periods
};
const char* to_string(Riccati r);  // "paper-forward" | "periodic"

// [estimator]: the variant of the law (fw::LawVariant; docs/derivation.md §11).
// Absent: the paper's law.
struct EstimatorConfig {
  fw::DisturbanceEstimator tde = fw::DisturbanceEstimator::kPaper;
  double tde_bandwidth_hz = 0.0;       // kFiltered: low-pass corner, beta = 1 - exp(-2 pi f sigma)
  double observer_bandwidth_hz = 0.0;  // kObserver: all three poles at exp(-2 pi f sigma)
  fw::CurrentLag current_lag = fw::CurrentLag::kNone;
  int actuation_delay_steps = 0;       // 1: the drives apply each command one period late
};
const char* to_string(fw::DisturbanceEstimator e);   // "paper" | "filtered" | "observer"
const char* to_string(fw::CurrentLag c);  // "none" | "model" | "measured"

struct ControllerConfig {
  std::string file;        // the config path as given (used in error messages)
  std::string name;        // file stem, e.g. "paper-95"; becomes GainTable::name
  std::string robot_file;  // [nominal] robot, resolved against the config's directory
  double nominal_scale = 1.0;
  model::RobotParams nominal;  // the robot file's parameters scaled by nominal_scale

  Trajectory trajectory;
  double sigma_s = 0.001;
  double v_max_v = 40.0;

  Riccati riccati = Riccati::kPaperForward;
  Mat6 Q = Mat6::Identity();
  Mat3 R = Mat3::Identity();
  double periodicity_tol = 1e-9;  // relative K change between successive periods
  int max_periods = 100;          // give up (ConfigError on lqr.max_periods) after this

  int stride = 1;
  fw::Interpolation interpolation = fw::Interpolation::kLinear;

  EstimatorConfig estimator;

  // N = period_s / sigma_s (validate() has checked it is whole).
  int n_steps() const;
};

// Parses and validates a controller configuration. Throws ConfigError
// ("<file>: <key>: expected ..., got ...") on any bad input.
ControllerConfig load_controller_config(const std::string& path);

// The checks load_controller_config applies, callable again after a caller edits a
// config in memory (generate() calls it): period a whole number of sigma, stride
// divides N, omega periodic with period_s, Q symmetric PSD, R symmetric PD, ...
void validate(const ControllerConfig& cfg);

// A canonical text of everything that determines the table (numbers as hex floats,
// the nominal robot included). Its CRC32 is TableHeader::config_hash, so comments or
// formatting in the TOML do not change the hash, but any effective value does.
std::string canonical_text(const ControllerConfig& cfg);

}  // namespace repetita::gaingen
