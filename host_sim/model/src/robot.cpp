// Closed-form dynamics of the paper's 3-joint articulated arm (appendix, corrected; the
// derivation and the list of corrections are in docs/derivation.md), the voltage-level
// terms M, N, W of eqs. (1)-(5), and the robot TOML loader.
#include "repetita/model/robot.hpp"

#include "repetita/model/toml_fields.hpp"

#include <Eigen/Eigenvalues>

#include <cmath>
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

// The closed form below is for the paper's geometry only (Table 1 corrected,
// docs/design.md §2.2): joint 1 vertical, joints 2 and 3 parallel and horizontal.
void require_value(const Fields& f, const char* key, double got, double want, const char* why) {
  if (std::abs(got - want) > 1e-12) f.fail(key, num(want) + " (" + why + ")", num(got));
}

DhRow load_dh(const Fields& f, std::size_t i) {
  f.only({"d_m", "a_m", "alpha_rad"});
  DhRow r;
  r.d_m = f.number("d_m");
  r.a_m = f.number("a_m");
  r.alpha_rad = f.number("alpha_rad");
  const char* why = "the closed-form model is the paper's articulated arm";
  if (i == 0) {
    require_value(f, "a_m", r.a_m, 0.0, why);
    require_value(f, "alpha_rad", r.alpha_rad, kPi / 2.0, why);
  } else {
    require_value(f, "d_m", r.d_m, 0.0, why);
    require_value(f, "alpha_rad", r.alpha_rad, 0.0, why);
    if (!(r.a_m > 0.0)) f.fail("a_m", "a number > 0", num(r.a_m));
  }
  return r;
}

// Inertia tensor about the centre of mass, [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] as tensor
// entries (eq. 40 with its (1,2) slot corrected to Ixy). A physical rigid body has a
// positive-definite tensor whose principal moments satisfy the triangle inequality.
Mat3 load_inertia(const Fields& f, const char* key) {
  const auto v = f.numbers(key, 6);
  Mat3 I;
  I << v[0], v[3], v[4],
       v[3], v[1], v[5],
       v[4], v[5], v[2];
  const Eigen::SelfAdjointEigenSolver<Mat3> es(I, Eigen::EigenvaluesOnly);
  const Vec3 l = es.eigenvalues();  // ascending
  if (!(l(0) > 0.0)) {
    f.fail(key, "a positive-definite inertia tensor [Ixx, Iyy, Izz, Ixy, Ixz, Iyz]",
           "smallest eigenvalue " + num(l(0)));
  }
  if (l(0) + l(1) < l(2) * (1.0 - 1e-12)) {
    f.fail(key, "principal moments satisfying the triangle inequality (I1 + I2 >= I3)",
           num(l(0)) + " + " + num(l(1)) + " < " + num(l(2)));
  }
  return I;
}

LinkInertia load_link(const Fields& f) {
  LinkInertia l;
  l.mass_kg = f.positive("mass_kg");
  l.com_m = f.vec3("com_m");
  l.inertia_kgm2 = load_inertia(f, "inertia_kgm2");
  return l;
}

Motor load_motor(const Fields& f) {
  f.only({"K_b_Vs_per_rad", "K_m_Nm_per_A", "J_m_kgm2", "B_m_Nms_per_rad", "r", "R_a_ohm", "L_a_H"});
  Motor m;
  m.K_b = f.positive("K_b_Vs_per_rad");
  m.K_m = f.positive("K_m_Nm_per_A");
  m.J_m = f.positive("J_m_kgm2");
  m.B_m = f.non_negative("B_m_Nms_per_rad");
  m.r = f.positive("r");
  m.R_a = f.positive("R_a_ohm");
  m.L_a = f.non_negative("L_a_H");
  return m;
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

Geometry geometry(const RobotParams& p, const Vec3& q) {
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

InertiaTerms inertia_terms(const RobotParams& p, const Geometry& G) {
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

Vec3 gravity(const RobotParams& p, const Geometry& G) {
  // g(q) = dP/dq, P = g0 * sum_i m_i * height(c_i), gravity along -z_0 (appendix G1-G3).
  const double m2 = p.links[1].mass_kg, m3 = p.links[2].mass_kg;
  return Vec3(0.0, p.g_mps2 * (m2 * G.rho2 + m3 * G.rho3), p.g_mps2 * m3 * G.kappa3);
}

}  // namespace

RobotParams RobotParams::nominal(double scale) const {
  if (!std::isfinite(scale) || !(scale > 0.0)) {
    throw std::invalid_argument("RobotParams::nominal: scale must be finite and > 0, got " + num(scale));
  }
  RobotParams n = *this;  // DH table and g stay exact (docs/design.md §2.8)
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
  }
  return n;
}

RobotParams load_robot(const std::string& path) {
  const toml::table root = config::parse_file(path);
  const Fields f(root, path);
  f.only({"g_mps2", "link", "motor"});
  RobotParams p;
  p.g_mps2 = f.non_negative("g_mps2");
  const auto links = f.array_of_tables("link", kJoints);
  for (std::size_t i = 0; i < links.size(); ++i) {
    links[i].only({"dh", "mass_kg", "com_m", "inertia_kgm2", "q_min_rad", "q_max_rad", "qd_max_radps"});
    p.dh[i] = load_dh(links[i].table("dh"), i);
    p.links[i] = load_link(links[i]);
    JointLimits& lim = p.limits[i];
    if (links[i].has("q_min_rad")) lim.q_min_rad = links[i].number("q_min_rad");
    if (links[i].has("q_max_rad")) lim.q_max_rad = links[i].number("q_max_rad");
    if (!(lim.q_min_rad < lim.q_max_rad)) {
      links[i].fail("q_max_rad", "a number > q_min_rad = " + num(lim.q_min_rad), num(lim.q_max_rad));
    }
    if (links[i].has("qd_max_radps")) lim.qd_max_radps = links[i].positive("qd_max_radps");
  }
  const auto motors = f.array_of_tables("motor", kJoints);
  for (std::size_t i = 0; i < motors.size(); ++i) p.motors[i] = load_motor(motors[i]);
  return p;
}

Mat3 D(const RobotParams& p, const Vec3& q) { return inertia_terms(p, geometry(p, q)).D; }

Mat3 C(const RobotParams& p, const Vec3& q, const Vec3& qd) {
  return christoffel(inertia_terms(p, geometry(p, q)), qd);
}

Vec3 g(const RobotParams& p, const Vec3& q) { return gravity(p, geometry(p, q)); }

RigidBodyTerms rigid_body_terms(const RobotParams& p, const Vec3& q, const Vec3& qd) {
  const Geometry G = geometry(p, q);
  const InertiaTerms t = inertia_terms(p, G);
  return RigidBodyTerms{t.D, christoffel(t, qd), gravity(p, G)};
}


double potential_energy(const RobotParams& p, const Vec3& q) {
  // Frame 1's y axis is z_0 (alpha_1 = pi/2), so a COM's height is d_1 plus its frame-1
  // y coordinate: y_1 for link 1, sigma_2 and sigma_3 for links 2 and 3.
  const Geometry G = geometry(p, q);
  const double d1 = p.dh[0].d_m;
  return p.g_mps2 * (p.links[0].mass_kg * (d1 + p.links[0].com_m(1)) + p.links[1].mass_kg * (d1 + G.sigma2) +
                     p.links[2].mass_kg * (d1 + G.sigma3));
}

namespace {
Vec3 motor_vec(const RobotParams& p, double (*f)(const Motor&)) {
  return Vec3(f(p.motors[0]), f(p.motors[1]), f(p.motors[2]));
}
}  // namespace

// Eqs. (3)-(5) with diagonal motor matrices. N is coded from eq. (1),
// R_a K_m^-1 (B_m r^-1 + r C) + K_b r^-1, which is what the motor torque balance gives;
// eq. (4) as printed, (R_a K_m^-1 B_m + R_a K_m^-1 r^2 C + K_b) r^-1, puts one r on the
// right of C and equals it only when all gear ratios are equal (docs/derivation.md).
Mat3 M(const RobotParams& p, const Vec3& q) {
  const Vec3 ra_km = motor_vec(p, [](const Motor& m) { return m.R_a / m.K_m; });
  const Vec3 r = motor_vec(p, [](const Motor& m) { return m.r; });
  const Vec3 jm_r = motor_vec(p, [](const Motor& m) { return m.J_m / m.r; });
  Mat3 inner = r.asDiagonal() * D(p, q);
  inner.diagonal() += jm_r;
  return ra_km.asDiagonal() * inner;
}

Mat3 N(const RobotParams& p, const Vec3& q, const Vec3& qd) {
  const Vec3 ra_km = motor_vec(p, [](const Motor& m) { return m.R_a / m.K_m; });
  const Vec3 r = motor_vec(p, [](const Motor& m) { return m.r; });
  const Vec3 bm_r = motor_vec(p, [](const Motor& m) { return m.B_m / m.r; });
  const Vec3 kb_r = motor_vec(p, [](const Motor& m) { return m.K_b / m.r; });
  Mat3 inner = r.asDiagonal() * C(p, q, qd);
  inner.diagonal() += bm_r;
  Mat3 n = ra_km.asDiagonal() * inner;
  n.diagonal() += kb_r;
  return n;
}

Vec3 W(const RobotParams& p, const Vec3& q) {
  const Vec3 ra_km_r = motor_vec(p, [](const Motor& m) { return m.R_a / m.K_m * m.r; });
  return ra_km_r.cwiseProduct(g(p, q));
}

}  // namespace repetita::model
