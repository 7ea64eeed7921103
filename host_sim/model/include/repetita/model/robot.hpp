// The robot + DC-motor model of the paper (eqs. 1-5), in double, for any joint count J.
// One library, used by the gain generator (nominal parameters) and by the true-plant
// simulator (true parameters). Two rigid-body models sit behind one interface: the
// paper arm's closed form (J = 3 with the paper's geometry; docs/derivation.md) and the
// general serial chain (any J, from DH rows or a URDF; docs/dynamics.md). Both are
// checked against Orocos KDL in tests.
#pragma once

#include "repetita/model/arm.hpp"

#include <Eigen/Core>

#include <array>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

namespace repetita::model {

template <int J>
class ChainDynamics;  // chain.hpp

template <int J>
struct RobotParams {
  static constexpr int kJoints = J;
  std::string file;                      // the robot file it was read from (messages)
  std::vector<std::string> sources;      // every file read: the robot file, its URDF, its motors file
  std::array<DhRow, J> dh{};             // DH-form files (the closed form reads them)
  std::array<LinkInertia, J> links{};    // in each link's frame
  std::array<Motor, J> motors{};
  std::array<JointLimits, J> limits{};   // not scaled by nominal(): geometry, not a parameter
  double g_mps2 = 9.8;
  // true: D, C, g come from the paper arm's closed form (a 3-link DH file with the
  // paper's geometry: joint 1 vertical, joints 2 and 3 parallel and horizontal);
  // false: from the general chain below.
  bool closed_form = false;
  std::shared_ptr<const ChainDynamics<J>> chain;  // the general model (shared, immutable)
  // What the loader accepted but a user should see (file and link named), e.g. an
  // inertia tensor that violates the triangle inequality. Tools print them to stderr.
  std::vector<std::string> warnings;

  // The controller's nominal model: every mass, centre of mass, inertia and motor
  // parameter scaled by `scale` (docs/design.md §2.8); frames, limits and g stay exact.
  RobotParams nominal(double scale) const;
};

// The joint count a robot file describes (its [[link]] tables, or the joints of its
// URDF chain). Throws ConfigError naming the file on bad input.
int robot_joint_count(const std::string& path);

// Reads gains/robot/*.toml: the DH form ([[link]] + [[motor]] or motors = "file") or
// the URDF form (urdf, base_link, tip_link, motors). Throws ConfigError naming file and
// key on bad input, and when the file's joint count is not J.
template <int J>
RobotParams<J> load_robot(const std::string& path);

// Calls f(std::integral_constant<int, J>{}) for the J that equals `joints`, one of
// REPETITA_HOST_JOINT_COUNTS; throws ConfigError naming `what` for any other count.
// Host tools use it to pick their template instance from the robot file at run time.
[[noreturn]] void unsupported_joint_count(const std::string& what, int joints);
template <class F>
decltype(auto) with_joint_count(const std::string& what, int joints, F&& f) {
#define REPETITA_JOINT_CASE(n) \
  if (joints == (n)) return f(std::integral_constant<int, (n)>{});
  REPETITA_HOST_JOINT_COUNTS(REPETITA_JOINT_CASE)
#undef REPETITA_JOINT_CASE
  unsupported_joint_count(what, joints);
}

// Rigid-body terms of the arm alone.
template <int J>
struct RigidBodyTerms {
  Mat<J> D;  // inertia matrix
  Mat<J> C;  // Christoffel factorisation: dD/dt - 2 C is skew-symmetric
  Vec<J> g;  // gravity torques
};
// D, C and g at one state in one pass (the hot path of the plant and the generator).
template <int J>
RigidBodyTerms<J> rigid_body_terms(const RobotParams<J>& p, const Vec<J>& q, const Vec<J>& qd);
// The true plant's hot path, for D qdd = rhs - (C qd + g): subtracts C qd + g from
// `rhs` and returns D, from one pass over the model (the chain's recursive Newton-Euler
// gives C qd + g at once; the closed form computes C qd without forming C, in fewer
// operations than D, C, g below: the same terms up to rounding, robot.cpp).
template <int J>
Mat<J> inertia_subtracting_bias(const RobotParams<J>& p, const Vec<J>& q, const Vec<J>& qd, Vec<J>& rhs);
// The same for the paper's arm (p.closed_form), with the sums of parameters that do not
// depend on the state formed once: the plant keeps one (1.6 M evaluations a 40 s run).
class ClosedFormArm {
 public:
  explicit ClosedFormArm(const RobotParams<3>& p);
  Mat3 inertia_subtracting_bias(const Vec3& q, const Vec3& qd, Vec3& rhs) const;

 private:
  double a2_, u2_, y2_, u3_, y3_, m2_, m3_, m2z2_, m3z3_, m3a2_, g_, g_m3_;
  double d00_, d11_, d22_;  // parameter-only parts of D00, D11 and D22 (= D12's)
  // A link's inertia about its joint axis z0 as it turns (rot_z0, rot_z0_dt in robot.cpp),
  // with 2 Ixy and 2 (Ixx - Iyy) formed once; s, c: sin and cos of the link's angle.
  struct LinkRotation {
    double xx, yy, xy2, xz, yz, dt;
    explicit LinkRotation(const Mat3& I)
        : xx(I(0, 0)), yy(I(1, 1)), xy2(2.0 * I(0, 1)), xz(I(0, 2)), yz(I(1, 2)), dt(2.0 * (I(0, 0) - I(1, 1))) {}
    double rot(double s, double c) const { return xx * s * s + yy * c * c + xy2 * s * c; }
    double rot_dt(double s, double c) const { return dt * s * c + xy2 * (c * c - s * s); }
  };
  LinkRotation i2_, i3_;  // links 2 and 3
};
template <int J>
Mat<J> D(const RobotParams<J>& p, const Vec<J>& q);
template <int J>
Mat<J> C(const RobotParams<J>& p, const Vec<J>& q, const Vec<J>& qd);
template <int J>
Vec<J> g(const RobotParams<J>& p, const Vec<J>& q);
// Potential energy of the links [J] (heights from the base); g(q) = dP/dq.
template <int J>
double potential_energy(const RobotParams<J>& p, const Vec<J>& q);

// Voltage-level terms of eq. (2): M qdd + N qd + W + xi = V.
template <int J>
Mat<J> M(const RobotParams<J>& p, const Vec<J>& q);                    // eq. (3)
template <int J>
Mat<J> N(const RobotParams<J>& p, const Vec<J>& q, const Vec<J>& qd);  // eq. (4)
template <int J>
Vec<J> W(const RobotParams<J>& p, const Vec<J>& q);                    // eq. (5)

// M, N and W at one point, the same values as the three calls (the paper arm's closed
// form evaluates its geometry and inertia terms once instead of three times).
template <int J>
struct VoltageTerms {
  Mat<J> M, N;
  Vec<J> W;
};
template <int J>
VoltageTerms<J> voltage_terms(const RobotParams<J>& p, const Vec<J>& q, const Vec<J>& qd);

#define REPETITA_MODEL_EXTERN(n)                                                                      \
  extern template struct RobotParams<n>;                                                              \
  extern template RobotParams<n> load_robot<n>(const std::string&);                                   \
  extern template RigidBodyTerms<n> rigid_body_terms<n>(const RobotParams<n>&, const Vec<n>&, const Vec<n>&); \
  extern template Mat<n> D<n>(const RobotParams<n>&, const Vec<n>&);                                  \
  extern template Mat<n> inertia_subtracting_bias<n>(const RobotParams<n>&, const Vec<n>&, const Vec<n>&, Vec<n>&); \
  extern template Mat<n> C<n>(const RobotParams<n>&, const Vec<n>&, const Vec<n>&);                   \
  extern template Vec<n> g<n>(const RobotParams<n>&, const Vec<n>&);                                  \
  extern template double potential_energy<n>(const RobotParams<n>&, const Vec<n>&);                   \
  extern template Mat<n> M<n>(const RobotParams<n>&, const Vec<n>&);                                  \
  extern template Mat<n> N<n>(const RobotParams<n>&, const Vec<n>&, const Vec<n>&);                   \
  extern template Vec<n> W<n>(const RobotParams<n>&, const Vec<n>&);                                  \
  extern template VoltageTerms<n> voltage_terms<n>(const RobotParams<n>&, const Vec<n>&, const Vec<n>&);
REPETITA_HOST_JOINT_COUNTS(REPETITA_MODEL_EXTERN)
#undef REPETITA_MODEL_EXTERN

}  // namespace repetita::model
