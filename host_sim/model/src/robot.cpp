// The robot model for any joint count: the closed-form dynamics of the paper's 3-joint
// articulated arm (appendix, corrected; the derivation and the list of corrections are
// in docs/derivation.md), the general chain behind the same interface, the
// voltage-level terms M, N, W of eqs. (1)-(5), and the robot TOML loader.
#include "repetita/model/robot.hpp"

#include "repetita/model/chain.hpp"
#include "repetita/model/toml_fields.hpp"
#include "repetita/model/urdf_chain.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <filesystem>
#include <cmath>
#include <optional>
#include <random>
#include <sstream>
#include <stdexcept>

namespace repetita::model {

namespace {

using config::ConfigError;
using config::Fields;

constexpr double kPi = 3.14159265358979323846;

std::string num(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

// Shorthands for one configuration q (only q2, q3 enter: joint 1 is vertical).
struct Geometry {
  double s2, c2, s23, c23, s3, c3;
  // Link i centre-of-mass distances: u_i = a_i + x_i along x_i, y_i across it.
  double u2, y2, u3, y3, a2;
  // rho: horizontal distance of the COM from joint axis 1 projected on x_1;
  // sigma: height of the COM above joint 2 (along y_1 = z_0); kappa3, tau3: the same
  // for link 3's COM measured from joint 3.
  double rho2, sigma2, rho3, sigma3, kappa3, tau3;
};

Geometry geometry(const RobotParams<3>& p, const Vec3& q) {
  Geometry G{};
  G.s2 = std::sin(q(1));
  G.c2 = std::cos(q(1));
  G.s23 = std::sin(q(1) + q(2));
  G.c23 = std::cos(q(1) + q(2));
  G.s3 = std::sin(q(2));
  G.c3 = std::cos(q(2));
  G.a2 = p.dh[1].a_m;
  G.u2 = p.dh[1].a_m + p.links[1].com_m(0);
  G.y2 = p.links[1].com_m(1);
  G.u3 = p.dh[2].a_m + p.links[2].com_m(0);
  G.y3 = p.links[2].com_m(1);
  G.rho2 = G.c2 * G.u2 - G.s2 * G.y2;
  G.sigma2 = G.s2 * G.u2 + G.c2 * G.y2;
  G.kappa3 = G.c23 * G.u3 - G.s23 * G.y3;
  G.tau3 = G.s23 * G.u3 + G.c23 * G.y3;
  G.rho3 = G.a2 * G.c2 + G.kappa3;
  G.sigma3 = G.a2 * G.s2 + G.tau3;
  return G;
}

// Inertia of a link about z_0 from its rotational part, for a link whose frame is
// rotated by angle t about z_1 (z_0 = y_1): z_0 in link axes is (sin t, cos t, 0).
double rot_z0(const Mat3& I, double s, double c) {
  return I(0, 0) * s * s + I(1, 1) * c * c + 2.0 * I(0, 1) * s * c;
}
double rot_z0_dt(const Mat3& I, double s, double c) {  // d/dt of rot_z0
  return 2.0 * (I(0, 0) - I(1, 1)) * s * c + 2.0 * I(0, 1) * (c * c - s * s);
}

// D and its partial derivatives with respect to q2 and q3 (dD/dq1 = 0).
struct InertiaTerms {
  Mat3 D, dD2, dD3;
};

InertiaTerms inertia_terms(const RobotParams<3>& p, const Geometry& G) {
  const auto& L1 = p.links[0];
  const auto& L2 = p.links[1];
  const auto& L3 = p.links[2];
  const double m1 = L1.mass_kg, m2 = L2.mass_kg, m3 = L3.mass_kg;
  const double x1 = L1.com_m(0), z1 = L1.com_m(2), z2 = L2.com_m(2), z3 = L3.com_m(2);
  const Mat3& I1 = L1.inertia_kgm2;
  const Mat3& I2 = L2.inertia_kgm2;
  const Mat3& I3 = L3.inertia_kgm2;
  // Link-3 terms of joint-2/3 coupling: u3 cos q3 - y3 sin q3 and its derivative.
  const double e3 = G.u3 * G.c3 - G.y3 * G.s3;
  const double e3_3 = -(G.u3 * G.s3 + G.y3 * G.c3);

  InertiaTerms t;
  Mat3& D = t.D;
  D(0, 0) = I1(1, 1) + m1 * (x1 * x1 + z1 * z1)
          + rot_z0(I2, G.s2, G.c2) + m2 * (G.rho2 * G.rho2 + z2 * z2)
          + rot_z0(I3, G.s23, G.c23) + m3 * (G.rho3 * G.rho3 + z3 * z3);
  D(0, 1) = I2(0, 2) * G.s2 + I2(1, 2) * G.c2 - m2 * z2 * G.sigma2
          + I3(0, 2) * G.s23 + I3(1, 2) * G.c23 - m3 * z3 * G.sigma3;
  D(0, 2) = I3(0, 2) * G.s23 + I3(1, 2) * G.c23 - m3 * z3 * G.tau3;
  D(1, 1) = I2(2, 2) + m2 * (G.u2 * G.u2 + G.y2 * G.y2)
          + I3(2, 2) + m3 * (G.a2 * G.a2 + G.u3 * G.u3 + G.y3 * G.y3 + 2.0 * G.a2 * e3);
  D(1, 2) = I3(2, 2) + m3 * (G.u3 * G.u3 + G.y3 * G.y3 + G.a2 * e3);
  D(2, 2) = I3(2, 2) + m3 * (G.u3 * G.u3 + G.y3 * G.y3);
  D(1, 0) = D(0, 1);
  D(2, 0) = D(0, 2);
  D(2, 1) = D(1, 2);

  // d/dq2 and d/dq3. Useful identities: d rho2/dq2 = -sigma2, d sigma2/dq2 = rho2,
  // d rho3/dq2 = -sigma3, d sigma3/dq2 = rho3, d rho3/dq3 = -tau3, d tau3/dq = kappa3.
  const double d13_dq = I3(0, 2) * G.c23 - I3(1, 2) * G.s23 - m3 * z3 * G.kappa3;
  Mat3& A = t.dD2;
  A.setZero();
  A(0, 0) = rot_z0_dt(I2, G.s2, G.c2) - 2.0 * m2 * G.rho2 * G.sigma2
          + rot_z0_dt(I3, G.s23, G.c23) - 2.0 * m3 * G.rho3 * G.sigma3;
  A(0, 1) = I2(0, 2) * G.c2 - I2(1, 2) * G.s2 - m2 * z2 * G.rho2
          + I3(0, 2) * G.c23 - I3(1, 2) * G.s23 - m3 * z3 * G.rho3;
  A(0, 2) = d13_dq;
  A(1, 0) = A(0, 1);
  A(2, 0) = A(0, 2);
  Mat3& B = t.dD3;
  B.setZero();
  B(0, 0) = rot_z0_dt(I3, G.s23, G.c23) - 2.0 * m3 * G.rho3 * G.tau3;
  B(0, 1) = d13_dq;
  B(0, 2) = d13_dq;
  B(1, 1) = 2.0 * m3 * G.a2 * e3_3;
  B(1, 2) = m3 * G.a2 * e3_3;
  B(1, 0) = B(0, 1);
  B(2, 0) = B(0, 2);
  B(2, 1) = B(1, 2);
  return t;
}

Mat3 christoffel(const InertiaTerms& t, const Vec3& qd) {
  // Christoffel symbols of the first kind, c_ijk = (dD_kj/dq_i + dD_ki/dq_j - dD_ij/dq_k)/2,
  // C_kj = sum_i c_ijk qd_i, with dD/dq1 = 0. Entry by entry (docs/derivation.md):
  const Mat3& A = t.dD2;  // dD/dq2
  const Mat3& B = t.dD3;  // dD/dq3
  const double qd1 = qd(0), qd2 = qd(1), qd3 = qd(2);
  Mat3 c;
  c(0, 0) = 0.5 * (A(0, 0) * qd2 + B(0, 0) * qd3);
  c(0, 1) = 0.5 * A(0, 0) * qd1 + A(0, 1) * qd2 + 0.5 * (B(0, 1) + A(0, 2)) * qd3;
  c(0, 2) = 0.5 * B(0, 0) * qd1 + 0.5 * (A(0, 2) + B(0, 1)) * qd2 + B(0, 2) * qd3;
  c(1, 0) = -0.5 * A(0, 0) * qd1 + 0.5 * (B(0, 1) - A(0, 2)) * qd3;
  c(1, 1) = 0.5 * (A(1, 1) * qd2 + B(1, 1) * qd3);
  c(1, 2) = 0.5 * (B(0, 1) - A(0, 2)) * qd1 + 0.5 * B(1, 1) * qd2 + (B(1, 2) - 0.5 * A(2, 2)) * qd3;
  c(2, 0) = -0.5 * B(0, 0) * qd1 + 0.5 * (A(0, 2) - B(0, 1)) * qd2;
  c(2, 1) = 0.5 * (A(0, 2) - B(0, 1)) * qd1 + (A(1, 2) - 0.5 * B(1, 1)) * qd2 + 0.5 * A(2, 2) * qd3;
  c(2, 2) = 0.5 * (A(2, 2) * qd2 + B(2, 2) * qd3);
  return c;
}

Vec3 gravity(const RobotParams<3>& p, const Geometry& G) {
  // g(q) = dP/dq, P = g0 * sum_i m_i * height(c_i), gravity along -z_0 (appendix G1-G3).
  const double m2 = p.links[1].mass_kg, m3 = p.links[2].mass_kg;
  return Vec3(0.0, p.g_mps2 * (m2 * G.rho2 + m3 * G.rho3), p.g_mps2 * m3 * G.kappa3);
}

}  // namespace

// The plant's hot path (1.6 M evaluations in a 40 s run with 10 RK4 sub-steps): D and
// C qd + g of the functions above in one pass, with less work and other rounding:
// - sin and cos of q2 + q3 from the sum formulas (two sin/cos pairs instead of three);
// - only the entries of dD/dq2 = A and dD/dq3 = B that are not zero (A11 = A12 = A22 =
//   B22 = 0, B01 = B02 = A02) and the parameter-only parts of D summed once;
// - C qd without forming C: summing c_ijk qd_i qd_j over i and j (the first two terms of
//   c_ijk give the same sum) gives (C qd)_k = (dD/dt qd)_k - qd' (dD/dq_k) qd / 2, with
//   dD/dt = A qd2 + B qd3 (dD/dq1 = 0).
ClosedFormArm::ClosedFormArm(const RobotParams<3>& p)
    : i2_(p.links[1].inertia_kgm2), i3_(p.links[2].inertia_kgm2) {
  if (!p.closed_form) throw std::invalid_argument("ClosedFormArm: " + p.file + " is not the paper's geometry");
  const auto& L1 = p.links[0];
  const auto& L2 = p.links[1];
  const auto& L3 = p.links[2];
  const double m1 = L1.mass_kg, x1 = L1.com_m(0), z1 = L1.com_m(2), z2 = L2.com_m(2), z3 = L3.com_m(2);
  const Mat3& I1 = L1.inertia_kgm2;
  const Mat3& I2 = L2.inertia_kgm2;
  const Mat3& I3 = L3.inertia_kgm2;
  m2_ = L2.mass_kg;
  m3_ = L3.mass_kg;
  a2_ = p.dh[1].a_m;
  u2_ = a2_ + L2.com_m(0);
  y2_ = L2.com_m(1);
  u3_ = p.dh[2].a_m + L3.com_m(0);
  y3_ = L3.com_m(1);
  m2z2_ = m2_ * z2;
  m3z3_ = m3_ * z3;
  m3a2_ = m3_ * a2_;
  g_ = p.g_mps2;
  g_m3_ = p.g_mps2 * m3_;
  d00_ = I1(1, 1) + m1 * (x1 * x1 + z1 * z1) + m2z2_ * z2 + m3z3_ * z3;
  d22_ = I3(2, 2) + m3_ * (u3_ * u3_ + y3_ * y3_);
  d11_ = I2(2, 2) + m2_ * (u2_ * u2_ + y2_ * y2_) + d22_;
}

Mat3 ClosedFormArm::inertia_subtracting_bias(const Vec3& q, const Vec3& qd, Vec3& rhs) const {
  const double s2 = std::sin(q(1)), c2 = std::cos(q(1));
  const double s3 = std::sin(q(2)), c3 = std::cos(q(2));
  const double s23 = s2 * c3 + c2 * s3, c23 = c2 * c3 - s2 * s3;
  const double rho2 = c2 * u2_ - s2 * y2_, sigma2 = s2 * u2_ + c2 * y2_;
  const double kappa3 = c23 * u3_ - s23 * y3_, tau3 = s23 * u3_ + c23 * y3_;
  const double rho3 = a2_ * c2 + kappa3, sigma3 = a2_ * s2 + tau3;
  const double e3 = u3_ * c3 - y3_ * s3, e3_3 = -(u3_ * s3 + y3_ * c3);
  const double i3_23 = i3_.xz * s23 + i3_.yz * c23;
  // rot_z0 and rot_z0_dt above (the same operations in the same order as before the
  // parameter-only parts were cached: LinkRotation).
  const double rot2 = i2_.rot(s2, c2);
  const double rot3 = i3_.rot(s23, c23);
  const double rot2_dt = i2_.rot_dt(s2, c2);
  const double rot3_dt = i3_.rot_dt(s23, c23);

  Mat3 D;
  D(0, 0) = d00_ + rot2 + m2_ * rho2 * rho2 + rot3 + m3_ * rho3 * rho3;
  D(0, 1) = i2_.xz * s2 + i2_.yz * c2 - m2z2_ * sigma2 + i3_23 - m3z3_ * sigma3;
  D(0, 2) = i3_23 - m3z3_ * tau3;
  D(1, 1) = d11_ + m3a2_ * (a2_ + 2.0 * e3);
  D(1, 2) = d22_ + m3a2_ * e3;
  D(2, 2) = d22_;
  D(1, 0) = D(0, 1);
  D(2, 0) = D(0, 2);
  D(2, 1) = D(1, 2);

  const double d13 = i3_.xz * c23 - i3_.yz * s23 - m3z3_ * kappa3;  // A02 = B01 = B02
  const double A00 = rot2_dt - 2.0 * m2_ * rho2 * sigma2 + rot3_dt - 2.0 * m3_ * rho3 * sigma3;
  const double A01 = i2_.xz * c2 - i2_.yz * s2 - m2z2_ * rho2 + i3_.xz * c23 - i3_.yz * s23 - m3z3_ * rho3;
  const double B00 = rot3_dt - 2.0 * m3_ * rho3 * tau3;
  const double B12 = m3a2_ * e3_3, B11 = 2.0 * B12;

  const double qd1 = qd(0), qd2 = qd(1), qd3 = qd(2);
  const double qd23 = qd2 + qd3;
  // dD/dt entries (dD/dt_22 = 0).
  const double T00 = A00 * qd2 + B00 * qd3, T01 = A01 * qd2 + d13 * qd3, T02 = d13 * qd23;
  const double T11 = B11 * qd3, T12 = B12 * qd3;
  const double qAq = A00 * qd1 * qd1 + 2.0 * qd1 * (A01 * qd2 + d13 * qd3);
  const double qBq = B00 * qd1 * qd1 + 2.0 * qd1 * d13 * qd23 + B11 * qd2 * qd2 + 2.0 * B12 * qd2 * qd3;
  rhs(0) -= T00 * qd1 + T01 * qd2 + T02 * qd3;
  rhs(1) -= T01 * qd1 + T11 * qd2 + T12 * qd3 - 0.5 * qAq + g_ * (m2_ * rho2 + m3_ * rho3);
  rhs(2) -= T02 * qd1 + T12 * qd2 - 0.5 * qBq + g_m3_ * kappa3;
  return D;
}


// ---------------------------------------------------------------------------------------
// Loader.

namespace {

// The closed form is for the paper's geometry only (Table 1 corrected, docs/design.md
// §2.2): joint 1 vertical, joints 2 and 3 parallel and horizontal. Any other DH arm is
// evaluated by the general chain.
bool is_paper_geometry(const std::vector<DhRow>& dh) {
  auto near = [](double got, double want) { return std::abs(got - want) <= 1e-12; };
  return dh.size() == 3 && near(dh[0].a_m, 0.0) && near(dh[0].alpha_rad, kPi / 2.0) &&
         near(dh[1].d_m, 0.0) && near(dh[1].alpha_rad, 0.0) && dh[1].a_m > 0.0 &&
         near(dh[2].d_m, 0.0) && near(dh[2].alpha_rad, 0.0) && dh[2].a_m > 0.0;
}

DhRow load_dh(const Fields& f) {
  f.only({"d_m", "a_m", "alpha_rad"});
  DhRow r;
  r.d_m = f.number("d_m");
  r.a_m = f.number("a_m");
  r.alpha_rad = f.number("alpha_rad");
  return r;
}

// Inertia tensor about the centre of mass, [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] as tensor
// entries (eq. 40 with its (1,2) slot corrected to Ixy). A rigid body's tensor is
// positive semi-definite (refused otherwise); one that is singular or whose principal
// moments violate the triangle inequality is not a physical body on its own, but data
// sets lump rotor inertias into links that way (the PUMA 560's links 1 and 3), and the
// arm's D(q) can still be positive definite: a warning, and D is checked on loading.
Mat3 load_inertia(const Fields& f, const char* key, std::vector<std::string>& warnings) {
  const auto v = f.numbers(key, 6);
  Mat3 I;
  I << v[0], v[3], v[4],
       v[3], v[1], v[5],
       v[4], v[5], v[2];
  const Eigen::SelfAdjointEigenSolver<Mat3> es(I, Eigen::EigenvaluesOnly);
  const Vec3 l = es.eigenvalues();  // ascending
  const double tol = 1e-12 * std::max(l(2), 1e-300);
  if (!(l(0) >= -tol)) {
    f.fail(key, "a positive semi-definite inertia tensor [Ixx, Iyy, Izz, Ixy, Ixz, Iyz]",
           "smallest eigenvalue " + num(l(0)));
  }
  if (l(0) + l(1) < l(2) * (1.0 - 1e-12)) {
    warnings.push_back(f.file() + ": " + f.key_path(key) +
                       ": principal moments violate the triangle inequality (I1 + I2 >= I3): " + num(l(0)) + " + " +
                       num(l(1)) + " < " + num(l(2)) + "; accepted, D(q) is checked instead");
  }
  return I;
}

LinkInertia load_link(const Fields& f, std::vector<std::string>& warnings) {
  LinkInertia l;
  l.mass_kg = f.non_negative("mass_kg");
  l.com_m = f.vec3("com_m");
  l.inertia_kgm2 = load_inertia(f, "inertia_kgm2", warnings);
  if (l.mass_kg == 0.0 && l.inertia_kgm2.isZero(0.0)) {
    f.fail("inertia_kgm2", "a link with mass or inertia (mass 0 needs a nonzero inertia tensor)", "mass 0, inertia 0");
  }
  return l;
}

// One [[motor]] table, the same in a DH robot file and in a motors file. The gear is
// given either as r (joint speed / motor speed, the paper's) or as gear_ratio G (motor
// turns per joint turn, signed, as data sheets and Corke's models give it): r = 1 / G.
Motor load_motor(const Fields& f) {
  f.only({"joint", "K_b_Vs_per_rad", "K_m_Nm_per_A", "J_m_kgm2", "B_m_Nms_per_rad", "r", "gear_ratio", "R_a_ohm",
          "L_a_H", "coulomb_pos_Nm", "coulomb_neg_Nm", "v_max_V"});
  Motor m;
  m.K_b = f.positive("K_b_Vs_per_rad");
  m.K_m = f.positive("K_m_Nm_per_A");
  m.J_m = f.positive("J_m_kgm2");
  m.B_m = f.non_negative("B_m_Nms_per_rad");
  if (f.has("r") == f.has("gear_ratio")) {
    f.fail(f.has("r") ? "gear_ratio" : "r", "exactly one of r (joint/motor speed) and gear_ratio (motor/joint turns)",
           f.has("r") ? "both" : "neither");
  }
  const char* gear_key = f.has("r") ? "r" : "gear_ratio";
  const double gear = f.number(gear_key);
  if (!(std::abs(gear) > 0.0)) f.fail(gear_key, "a nonzero number", num(gear));
  m.r = f.has("r") ? gear : 1.0 / gear;
  m.R_a = f.positive("R_a_ohm");
  m.L_a = f.non_negative("L_a_H");
  if (f.has("coulomb_pos_Nm")) m.coulomb_pos_Nm = f.non_negative("coulomb_pos_Nm");
  if (f.has("coulomb_neg_Nm")) m.coulomb_neg_Nm = f.non_negative("coulomb_neg_Nm");
  if (f.has("v_max_V")) m.v_max_V = f.positive("v_max_V");
  return m;
}

// The motor tables of a robot file: inline [[motor]] or a motors file it names.
std::vector<Motor> load_motors(const Fields& f, std::size_t joints, std::vector<std::string>* joint_names,
                               std::vector<std::string>& sources) {
  if (f.has("motor") == f.has("motors")) {
    f.fail(f.has("motor") ? "motors" : "motor", "either [[motor]] tables or motors = \"<motors file>\"",
           f.has("motor") ? "both" : "neither");
  }
  std::vector<Fields> tables;
  std::optional<toml::table> motors_root;
  std::string motors_path;
  if (f.has("motor")) {
    tables = f.array_of_tables("motor", joints);
  } else {
    motors_path = f.existing_file("motors", "motors file");
    motors_root = config::parse_file(motors_path);
    sources.push_back(motors_path);
    const Fields mf(*motors_root, motors_path);
    mf.only({"motor"});
    tables = mf.array_of_tables("motor", joints);
  }
  std::vector<Motor> motors;
  for (std::size_t i = 0; i < tables.size(); ++i) {
    motors.push_back(load_motor(tables[i]));
    if (joint_names != nullptr && i < joint_names->size()) {
      const std::string want = (*joint_names)[i];
      const std::string got = tables[i].has("joint") ? tables[i].string("joint") : std::string();
      if (got != want) tables[i].fail("joint", "\"" + want + "\" (the robot's joint " + std::to_string(i + 1) + ")",
                                      got.empty() ? "no joint key" : "\"" + got + "\"");
    }
  }
  return motors;
}

// A robot file is in URDF form when it has any of the URDF form's own keys (so that a
// missing one is reported as missing, not as an unknown key of the DH form).
bool is_urdf_form(const Fields& f) { return f.has("urdf") || f.has("base_link") || f.has("tip_link"); }

// The chain of a URDF-form robot file (urdf, base_link, tip_link; the URDF path is
// relative to the robot file). Warnings go to `warnings` when given.
ChainDescription urdf_robot_chain(const Fields& f, std::vector<std::string>* warnings,
                                  std::vector<std::string>* sources = nullptr) {
  const std::string urdf = f.existing_file("urdf", "URDF file");
  if (sources != nullptr) sources->push_back(urdf);
  std::vector<std::string> w;
  ChainDescription chain;
  try {
    chain = load_urdf_chain(urdf, f.string("base_link"), f.string("tip_link"), w);
  } catch (const ChainEndError& e) {
    f.fail(e.key(), e.expected() + " (in " + urdf + ")", e.got());
  }
  if (warnings != nullptr) warnings->insert(warnings->end(), w.begin(), w.end());
  return chain;
}
}  // namespace

[[noreturn]] void unsupported_joint_count(const std::string& what, int joints) {
  std::string served;
#define REPETITA_JOINT_NAME(n) served += (served.empty() ? "" : ", ") + std::to_string(n);
  REPETITA_HOST_JOINT_COUNTS(REPETITA_JOINT_NAME)
#undef REPETITA_JOINT_NAME
  throw ConfigError(what + ": " + std::to_string(joints) + " joints; this build serves " + served +
                    " (REPETITA_HOST_JOINT_COUNTS in host_sim/model/include/repetita/model/arm.hpp)");
}

int robot_joint_count(const std::string& path) {
  const toml::table root = config::parse_file(path);
  const Fields f(root, path);
  if (is_urdf_form(f)) return static_cast<int>(urdf_robot_chain(f, nullptr).links.size());
  const auto links = f.array_of_tables("link");
  if (links.empty() || links.size() > static_cast<std::size_t>(hal::kMaxJoints)) {
    f.fail("link", "1 to " + std::to_string(hal::kMaxJoints) + " [[link]] tables", std::to_string(links.size()));
  }
  return static_cast<int>(links.size());
}

namespace {

JointLimits load_limits(const Fields& f) {
  JointLimits lim;
  if (f.has("q_min_rad")) lim.q_min_rad = f.number("q_min_rad");
  if (f.has("q_max_rad")) lim.q_max_rad = f.number("q_max_rad");
  if (!(lim.q_min_rad < lim.q_max_rad)) {
    f.fail("q_max_rad", "a number > q_min_rad = " + num(lim.q_min_rad), num(lim.q_max_rad));
  }
  if (f.has("qd_max_radps")) lim.qd_max_radps = f.positive("qd_max_radps");
  return lim;
}

// D(q) must be positive definite for the model to have an acceleration (eq. 6). The
// loader checks it at q = 0 and at a fixed set of poses spread over the joint ranges
// (deterministic, so a file loads or fails the same way every time).
template <int J>
void check_inertia_matrix(const Fields& f, const RobotParams<J>& p) {
  std::mt19937_64 rng(20261219);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int sample = 0; sample < 64; ++sample) {
    Vec<J> q = Vec<J>::Zero();
    if (sample > 0) {
      for (int j = 0; j < J; ++j) {
        const JointLimits& l = p.limits[static_cast<std::size_t>(j)];
        const double lo = std::isfinite(l.q_min_rad) ? l.q_min_rad : -kPi;
        const double hi = std::isfinite(l.q_max_rad) ? l.q_max_rad : kPi;
        q(j) = lo + (hi - lo) * unit(rng);
      }
    }
    const Eigen::SelfAdjointEigenSolver<Mat<J>> es(D(p, q), Eigen::EigenvaluesOnly);
    if (!(es.eigenvalues()(0) > 0.0)) {
      std::ostringstream pose;
      pose.precision(6);
      pose << q.transpose();
      f.fail("link", "links whose inertia matrix D(q) is positive definite",
             "smallest eigenvalue " + num(es.eigenvalues()(0)) + " at q = [" + pose.str() + "] rad");
    }
  }
}

}  // namespace

template <int J>
RobotParams<J> load_robot(const std::string& path) {
  const toml::table root = config::parse_file(path);
  const Fields f(root, path);
  RobotParams<J> p;
  p.file = path;
  p.sources.push_back(path);
  std::vector<DhRow> dh;
  std::vector<LinkInertia> links;
  if (is_urdf_form(f)) {
    f.only({"urdf", "base_link", "tip_link", "motors", "g_mps2"});
    p.g_mps2 = f.non_negative("g_mps2");
    ChainDescription chain = urdf_robot_chain(f, &p.warnings, &p.sources);
    if (chain.links.size() != static_cast<std::size_t>(J)) {
      f.fail("tip_link", "a chain of " + std::to_string(J) + " moving joints", std::to_string(chain.links.size()));
    }
    chain.gravity_mps2 = Eigen::Vector3d(0.0, 0.0, -p.g_mps2);
    std::vector<std::string> joint_names;
    for (std::size_t i = 0; i < chain.links.size(); ++i) {
      p.links[i] = chain.links[i].inertia;
      p.limits[i] = chain.links[i].limits;
      joint_names.push_back(chain.links[i].joint_name);
    }
    const std::vector<Motor> motors = load_motors(f, J, &joint_names, p.sources);
    std::copy(motors.begin(), motors.end(), p.motors.begin());
    p.chain = std::make_shared<const ChainDynamics<J>>(chain);
  } else {
    f.only({"g_mps2", "link", "motor", "motors"});
    p.g_mps2 = f.non_negative("g_mps2");
    const auto tables = f.array_of_tables("link", J);
    for (std::size_t i = 0; i < tables.size(); ++i) {
      tables[i].only({"dh", "mass_kg", "com_m", "inertia_kgm2", "q_min_rad", "q_max_rad", "qd_max_radps"});
      p.dh[i] = load_dh(tables[i].table("dh"));
      p.links[i] = load_link(tables[i], p.warnings);
      p.limits[i] = load_limits(tables[i]);
      dh.push_back(p.dh[i]);
      links.push_back(p.links[i]);
    }
    const std::vector<Motor> motors = load_motors(f, J, nullptr, p.sources);
    std::copy(motors.begin(), motors.end(), p.motors.begin());
    p.closed_form = J == 3 && is_paper_geometry(dh);
    p.chain = std::make_shared<const ChainDynamics<J>>(chain_from_dh(dh, links, p.g_mps2));
  }
  check_inertia_matrix(f, p);
  return p;
}

template <int J>
RobotParams<J> RobotParams<J>::nominal(double scale) const {
  if (!std::isfinite(scale) || !(scale > 0.0)) {
    throw std::invalid_argument("RobotParams::nominal: scale must be finite and > 0, got " + num(scale));
  }
  RobotParams n = *this;  // frames, limits and g stay exact (docs/design.md §2.8)
  for (auto& l : n.links) {
    l.mass_kg *= scale;
    l.com_m *= scale;
    l.inertia_kgm2 *= scale;
  }
  for (auto& m : n.motors) {
    m.K_b *= scale;
    m.K_m *= scale;
    m.J_m *= scale;
    m.B_m *= scale;
    m.r *= scale;
    m.R_a *= scale;
    m.L_a *= scale;
    m.coulomb_pos_Nm *= scale;
    m.coulomb_neg_Nm *= scale;
  }
  if (chain) n.chain = std::make_shared<const ChainDynamics<J>>(chain->description().scaled_bodies(scale));
  return n;
}

// The closed form for the paper arm, the general chain for every other arm.
template <int J>
RigidBodyTerms<J> rigid_body_terms(const RobotParams<J>& p, const Vec<J>& q, const Vec<J>& qd) {
  if constexpr (J == 3) {
    if (p.closed_form) {
      const Geometry G = geometry(p, q);
      const InertiaTerms t = inertia_terms(p, G);
      return RigidBodyTerms<3>{t.D, christoffel(t, qd), gravity(p, G)};
    }
  }
  const auto t = p.chain->terms(q, qd);
  return RigidBodyTerms<J>{t.D, t.C, t.g};
}

template <int J>
Mat<J> inertia_subtracting_bias(const RobotParams<J>& p, const Vec<J>& q, const Vec<J>& qd, Vec<J>& rhs) {
  if constexpr (J == 3) {
    if (p.closed_form) {
      return ClosedFormArm(p).inertia_subtracting_bias(q, qd, rhs);
    }
  }
  const auto t = p.chain->inertia_and_bias(q, qd);
  rhs -= t.bias;
  return t.D;
}

template <int J>
Mat<J> D(const RobotParams<J>& p, const Vec<J>& q) {
  if constexpr (J == 3) {
    if (p.closed_form) return inertia_terms(p, geometry(p, q)).D;
  }
  return p.chain->D(q);
}

template <int J>
Mat<J> C(const RobotParams<J>& p, const Vec<J>& q, const Vec<J>& qd) {
  if constexpr (J == 3) {
    if (p.closed_form) return christoffel(inertia_terms(p, geometry(p, q)), qd);
  }
  return p.chain->C(q, qd);
}

template <int J>
Vec<J> g(const RobotParams<J>& p, const Vec<J>& q) {
  if constexpr (J == 3) {
    if (p.closed_form) return gravity(p, geometry(p, q));
  }
  return p.chain->g(q);
}

template <int J>
double potential_energy(const RobotParams<J>& p, const Vec<J>& q) {
  if constexpr (J == 3) {
    if (p.closed_form) {
      // Frame 1's y axis is z_0 (alpha_1 = pi/2), so a COM's height is d_1 plus its
      // frame-1 y coordinate: y_1 for link 1, sigma_2 and sigma_3 for links 2 and 3.
      const Geometry G = geometry(p, q);
      const double d1 = p.dh[0].d_m;
      return p.g_mps2 * (p.links[0].mass_kg * (d1 + p.links[0].com_m(1)) + p.links[1].mass_kg * (d1 + G.sigma2) +
                         p.links[2].mass_kg * (d1 + G.sigma3));
    }
  }
  return p.chain->potential_energy(q);
}

namespace {
template <int J, class F>
Vec<J> motor_vec(const RobotParams<J>& p, F f) {
  Vec<J> v;
  for (int j = 0; j < J; ++j) v(j) = f(p.motors[static_cast<std::size_t>(j)]);
  return v;
}

// Eqs. (3)-(5) with diagonal motor matrices. N is coded from eq. (1),
// R_a K_m^-1 (B_m r^-1 + r C) + K_b r^-1, which is what the motor torque balance gives;
// eq. (4) as printed, (R_a K_m^-1 B_m + R_a K_m^-1 r^2 C + K_b) r^-1, puts one r on the
// right of C and equals it only when all gear ratios are equal (docs/derivation.md).
// A negative r (a gear that reverses) flips the sign of row i: V and the motor angle
// are the motor's, q is the joint's.
// M, N, W from D, C, g.
template <int J>
Mat<J> M_of(const RobotParams<J>& p, const Mat<J>& D_q) {
  const Vec<J> ra_km = motor_vec(p, [](const Motor& m) { return m.R_a / m.K_m; });
  const Vec<J> r = motor_vec(p, [](const Motor& m) { return m.r; });
  const Vec<J> jm_r = motor_vec(p, [](const Motor& m) { return m.J_m / m.r; });
  Mat<J> inner = r.asDiagonal() * D_q;
  inner.diagonal() += jm_r;
  return ra_km.asDiagonal() * inner;
}

template <int J>
Mat<J> N_of(const RobotParams<J>& p, const Mat<J>& C_q_qd) {
  const Vec<J> ra_km = motor_vec(p, [](const Motor& m) { return m.R_a / m.K_m; });
  const Vec<J> r = motor_vec(p, [](const Motor& m) { return m.r; });
  const Vec<J> bm_r = motor_vec(p, [](const Motor& m) { return m.B_m / m.r; });
  const Vec<J> kb_r = motor_vec(p, [](const Motor& m) { return m.K_b / m.r; });
  Mat<J> inner = r.asDiagonal() * C_q_qd;
  inner.diagonal() += bm_r;
  Mat<J> n = ra_km.asDiagonal() * inner;
  n.diagonal() += kb_r;
  return n;
}

template <int J>
Vec<J> W_of(const RobotParams<J>& p, const Vec<J>& g_q) {
  const Vec<J> ra_km_r = motor_vec(p, [](const Motor& m) { return m.R_a / m.K_m * m.r; });
  return ra_km_r.cwiseProduct(g_q);
}
}  // namespace

template <int J>
Mat<J> M(const RobotParams<J>& p, const Vec<J>& q) {
  return M_of(p, D(p, q));
}

template <int J>
Mat<J> N(const RobotParams<J>& p, const Vec<J>& q, const Vec<J>& qd) {
  return N_of(p, C(p, q, qd));
}

template <int J>
Vec<J> W(const RobotParams<J>& p, const Vec<J>& q) {
  return W_of(p, g(p, q));
}

template <int J>
VoltageTerms<J> voltage_terms(const RobotParams<J>& p, const Vec<J>& q, const Vec<J>& qd) {
  if constexpr (J == 3) {
    if (p.closed_form) {  // D, C, g as D(), C(), g() compute them, from one geometry
      const RigidBodyTerms<3> rb = rigid_body_terms(p, q, qd);
      return VoltageTerms<3>{M_of(p, rb.D), N_of(p, rb.C), W_of(p, rb.g)};
    }
  }
  return VoltageTerms<J>{M(p, q), N(p, q, qd), W(p, q)};  // the chain's D, C, g as the single calls
}

#define REPETITA_MODEL_INSTANTIATE(n)                                                                \
  template struct RobotParams<n>;                                                                    \
  template RobotParams<n> load_robot<n>(const std::string&);                                         \
  template RigidBodyTerms<n> rigid_body_terms<n>(const RobotParams<n>&, const Vec<n>&, const Vec<n>&); \
  template Mat<n> D<n>(const RobotParams<n>&, const Vec<n>&);                                        \
  template Mat<n> inertia_subtracting_bias<n>(const RobotParams<n>&, const Vec<n>&, const Vec<n>&, Vec<n>&); \
  template Mat<n> C<n>(const RobotParams<n>&, const Vec<n>&, const Vec<n>&);                         \
  template Vec<n> g<n>(const RobotParams<n>&, const Vec<n>&);                                        \
  template double potential_energy<n>(const RobotParams<n>&, const Vec<n>&);                         \
  template Mat<n> M<n>(const RobotParams<n>&, const Vec<n>&);                                        \
  template Mat<n> N<n>(const RobotParams<n>&, const Vec<n>&, const Vec<n>&);                         \
  template Vec<n> W<n>(const RobotParams<n>&, const Vec<n>&);                                        \
  template VoltageTerms<n> voltage_terms<n>(const RobotParams<n>&, const Vec<n>&, const Vec<n>&);
REPETITA_HOST_JOINT_COUNTS(REPETITA_MODEL_INSTANTIATE)
#undef REPETITA_MODEL_INSTANTIATE

}  // namespace repetita::model
