// The robot + DC-motor model of the paper (eqs. 1-5 and the appendix), in double.
// One library, used by the gain generator (nominal parameters) and by the true-plant
// simulator (true parameters). Closed form; checked against Orocos KDL in tests.
#pragma once

#include <Eigen/Core>

#include <array>
#include <limits>
#include <string>

namespace repetita::model {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

inline constexpr int kJoints = 3;

// Standard Denavit-Hartenberg row; the joint angle theta_i is q_i.
struct DhRow {
  double d_m = 0.0;
  double a_m = 0.0;
  double alpha_rad = 0.0;
};

struct LinkInertia {
  double mass_kg = 0.0;
  Vec3 com_m = Vec3::Zero();          // centre of mass in frame i (Table 2: x_i, y_i, z_i)
  Mat3 inertia_kgm2 = Mat3::Zero();   // about the centre of mass, axes of frame i (eq. 40)
};

// One permanent-magnet DC servo motor with its gear (Table 3), SI units.
struct Motor {
  double K_b = 0.0;  // back-EMF constant [V s/rad]
  double K_m = 0.0;  // torque constant [N m/A] (not in Table 3: K_m = K_b, docs/design.md §2.3)
  double J_m = 0.0;  // rotor inertia [kg m^2]
  double B_m = 0.0;  // viscous damping [N m s/rad]
  double r = 0.0;    // gear ratio, joint speed / motor speed
  double R_a = 0.0;  // armature resistance [ohm]
  double L_a = 0.0;  // armature inductance [H]
};

// Optional limits of one joint ([[link]] q_min_rad, q_max_rad, qd_max_radps): the
// gain generator checks the desired trajectory against them. Absent = no limit.
struct JointLimits {
  double q_min_rad = -std::numeric_limits<double>::infinity();
  double q_max_rad = std::numeric_limits<double>::infinity();
  double qd_max_radps = std::numeric_limits<double>::infinity();  // on |qd|
};

struct RobotParams {
  std::array<DhRow, kJoints> dh{};
  std::array<LinkInertia, kJoints> links{};
  std::array<Motor, kJoints> motors{};
  std::array<JointLimits, kJoints> limits{};  // not scaled by nominal(): geometry, not a parameter
  double g_mps2 = 9.8;

  // The controller's nominal model: every parameter of Tables 2 and 3 and K_m scaled
  // by `scale` (docs/design.md §2.8); DH lengths and g stay exact.
  RobotParams nominal(double scale) const;
};

// Reads gains/robot/*.toml. Throws ConfigError naming file and key on bad input.
RobotParams load_robot(const std::string& path);

// Rigid-body terms of the arm alone (appendix, corrected: docs/derivation.md).
Mat3 D(const RobotParams& p, const Vec3& q);                   // inertia matrix
Mat3 C(const RobotParams& p, const Vec3& q, const Vec3& qd);   // Christoffel factorisation
Vec3 g(const RobotParams& p, const Vec3& q);                   // gravity torques
// Potential energy of the links [J] (heights from the base, z_0 up); g(q) = dP/dq.
double potential_energy(const RobotParams& p, const Vec3& q);

// D, C and g at one state in one pass (the hot path of the plant and integrators).
struct RigidBodyTerms {
  Mat3 D;
  Mat3 C;
  Vec3 g;
};
RigidBodyTerms rigid_body_terms(const RobotParams& p, const Vec3& q, const Vec3& qd);

// Voltage-level terms of eq. (2): M qdd + N qd + W + xi = V.
Mat3 M(const RobotParams& p, const Vec3& q);                   // eq. (3)
Mat3 N(const RobotParams& p, const Vec3& q, const Vec3& qd);   // eq. (4)
Vec3 W(const RobotParams& p, const Vec3& q);                   // eq. (5)

}  // namespace repetita::model
