// M, N, W of eqs. (3)-(5) and RobotParams::nominal (docs/design.md §2.8).
#include "repetita/model/robot.hpp"
#include "test_support.hpp"

#include <catch2/catch.hpp>
#include <Eigen/LU>

#include <random>

using namespace repetita;
using model::Mat3;
using RobotParams = model::RobotParams<3>;
using model::Vec3;

namespace {

// Motors with different parameters per joint, so that a diagonal matrix multiplied on
// the wrong side of D or C shows up.
RobotParams distinct_motors() {
  RobotParams p = test::paper_robot();
  for (int i = 0; i < 3; ++i) {
    auto& m = p.motors[static_cast<std::size_t>(i)];
    const double f = 1.0 + 0.3 * i;
    m.K_b *= f;
    m.K_m *= 1.1 * f;
    m.J_m *= 1.7 - 0.2 * i;
    m.B_m *= 0.5 + i;
    m.r *= 1.0 + 0.5 * i;
    m.R_a *= 2.0 - 0.4 * i;
  }
  return p;
}

Mat3 diag(const RobotParams& p, double (*f)(const model::Motor&)) {
  return Vec3(f(p.motors[0]), f(p.motors[1]), f(p.motors[2])).asDiagonal();
}

}  // namespace

TEST_CASE("M, N, W match eqs. (3)-(5) and the motor torque balance", "[model]") {
  const RobotParams p = distinct_motors();
  const Mat3 Ra = diag(p, [](const model::Motor& m) { return m.R_a; });
  const Mat3 Km = diag(p, [](const model::Motor& m) { return m.K_m; });
  const Mat3 Kb = diag(p, [](const model::Motor& m) { return m.K_b; });
  const Mat3 Jm = diag(p, [](const model::Motor& m) { return m.J_m; });
  const Mat3 Bm = diag(p, [](const model::Motor& m) { return m.B_m; });
  const Mat3 r = diag(p, [](const model::Motor& m) { return m.r; });
  const Mat3 ri = r.inverse(), Kmi = Km.inverse();
  std::mt19937_64 rng(17);
  for (int s = 0; s < 200; ++s) {
    const Vec3 q = test::uniform_vec(rng, -3.2, 3.2);
    const Vec3 qd = test::uniform_vec(rng, -3.0, 3.0);
    const Vec3 qdd = test::uniform_vec(rng, -5.0, 5.0);
    const Mat3 Dq = model::D(p, q), Cq = model::C(p, q, qd);
    const Vec3 gq = model::g(p, q);
    // Eq. (3), (5) literally; N from eq. (1)'s velocity coefficient.
    const Mat3 M_ref = Ra * Kmi * (Jm * ri + r * Dq);
    const Mat3 N_ref = Ra * Kmi * Bm * ri + Ra * Kmi * r * Cq + Kb * ri;
    const Vec3 W_ref = Ra * Kmi * r * gq;
    CHECK((model::M(p, q) - M_ref).norm() <= 1e-12 * M_ref.norm());
    CHECK((model::N(p, q, qd) - N_ref).norm() <= 1e-12 * N_ref.norm());
    CHECK((model::W(p, q) - W_ref).norm() <= 1e-12 * W_ref.norm());
    // Physics: motor torque K_m i = (J_m/r) qdd + (B_m/r) qd + r (D qdd + C qd + g),
    // circuit R_a i + K_b qd / r = V (no inductance, no disturbance). Eq. (2) must give V.
    const Vec3 i_a = Kmi * (Jm * ri * qdd + Bm * ri * qd + r * (Dq * qdd + Cq * qd + gq));
    const Vec3 V = Ra * i_a + Kb * ri * qd;
    const Vec3 V_model = model::M(p, q) * qdd + model::N(p, q, qd) * qd + model::W(p, q);
    CHECK((V_model - V).norm() <= 1e-11 * V.norm());
  }
}

TEST_CASE("eq. (4) as printed equals N when all gear ratios are equal", "[model]") {
  const RobotParams p = test::paper_robot();  // identical motors
  const double ra_km = p.motors[0].R_a / p.motors[0].K_m, r = p.motors[0].r;
  const Vec3 q(0.1, 0.2, 0.3), qd(0.4, 0.5, 0.6);
  const Mat3 N4 = (ra_km * p.motors[0].B_m * Mat3::Identity() + ra_km * r * r * model::C(p, q, qd) +
                   p.motors[0].K_b * Mat3::Identity()) / r;
  CHECK((model::N(p, q, qd) - N4).norm() <= 1e-12 * N4.norm());
}

TEST_CASE("nominal(scale) scales Tables 2 and 3 and K_m, not the DH table or g", "[model]") {
  const RobotParams t = test::paper_robot();
  const double s = 0.95;
  const RobotParams n = t.nominal(s);
  CHECK(n.g_mps2 == t.g_mps2);
  for (std::size_t i = 0; i < 3; ++i) {
    CHECK(n.dh[i].d_m == t.dh[i].d_m);
    CHECK(n.dh[i].a_m == t.dh[i].a_m);
    CHECK(n.dh[i].alpha_rad == t.dh[i].alpha_rad);
    CHECK(n.links[i].mass_kg == s * t.links[i].mass_kg);
    CHECK((n.links[i].com_m - s * t.links[i].com_m).norm() == 0.0);
    CHECK((n.links[i].inertia_kgm2 - s * t.links[i].inertia_kgm2).norm() == 0.0);
    const auto &a = n.motors[i], &b = t.motors[i];
    CHECK(a.K_b == s * b.K_b);
    CHECK(a.K_m == s * b.K_m);
    CHECK(a.J_m == s * b.J_m);
    CHECK(a.B_m == s * b.B_m);
    CHECK(a.r == s * b.r);
    CHECK(a.R_a == s * b.R_a);
    CHECK(a.L_a == s * b.L_a);
  }
  // nominal(1) is the identity.
  const Vec3 q(0.3, -0.2, 0.9);
  CHECK((t.nominal(1.0).links[1].com_m - t.links[1].com_m).norm() == 0.0);
  CHECK((model::M(t.nominal(1.0), q) - model::M(t, q)).norm() == 0.0);
  CHECK_THROWS_AS(t.nominal(0.0), std::invalid_argument);
  CHECK_THROWS_AS(t.nominal(-1.0), std::invalid_argument);
}

TEST_CASE("gravity torques on the paper's arm at known poses", "[model]") {
  const RobotParams p = test::paper_robot();
  // Arm stretched horizontally (q2 = q3 = 0): joint 2 carries both links' moments,
  // COM at a2 + x2 = 0.25 m and a2 + a3 + x3 = 1.02 m.
  const Vec3 g0 = model::g(p, Vec3(0.7, 0.0, 0.0));
  CHECK(g0(0) == 0.0);
  CHECK(g0(1) == Approx(9.8 * (18.18 * 0.25 + 10.99 * 1.02)).epsilon(1e-12));
  CHECK(g0(2) == Approx(9.8 * 10.99 * 0.26).epsilon(1e-12));
  // Pointing straight up: no gravity torque (y_2 = y_3 = 0).
  const Vec3 gu = model::g(p, Vec3(0.0, 1.5707963267948966, 0.0));
  CHECK(gu.norm() < 1e-12);
}

TEST_CASE("g(q) is the gradient of the potential energy", "[model]") {
  const RobotParams p = test::paper_robot();
  std::mt19937_64 rng(19);
  for (int s = 0; s < 200; ++s) {
    const Vec3 q = test::uniform_vec(rng, -3.2, 3.2);
    const double h = 1e-6;
    Vec3 grad;
    for (int j = 0; j < 3; ++j) {
      const Vec3 e = Vec3::Unit(j) * h;
      grad(j) = (model::potential_energy<3>(p, q + e) - model::potential_energy<3>(p, q - e)) / (2.0 * h);
    }
    CHECK((grad - model::g(p, q)).norm() <= 1e-7 * model::g(p, q).norm() + 1e-7);
  }
}

TEST_CASE("the plant's one-pass D and C qd + g equal D, C, g of the closed form", "[model]") {
  // inertia_subtracting_bias has its own closed form (C qd without C, sin/cos of q2 + q3
  // from the sum formulas): the same terms up to rounding, also with off-axis COMs.
  RobotParams p = test::paper_robot();
  p.links[1].com_m(1) = 0.03;
  p.links[2].com_m(1) = -0.02;
  p.links[2].com_m(2) = 0.01;
  p.links[2].inertia_kgm2(0, 2) = p.links[2].inertia_kgm2(2, 0) = 0.002;
  p.links[2].inertia_kgm2(1, 2) = p.links[2].inertia_kgm2(2, 1) = -0.001;
  std::mt19937_64 rng(41);
  for (int s = 0; s < 200; ++s) {
    const Vec3 q = test::uniform_vec(rng, -3.0, 3.0), qd = test::uniform_vec(rng, -3.0, 3.0);
    const Vec3 rhs0 = test::uniform_vec(rng, -5.0, 5.0);
    Vec3 rhs = rhs0;
    const Mat3 D = model::inertia_subtracting_bias(p, q, qd, rhs);
    const Mat3 D_ref = model::D(p, q);
    const Vec3 bias_ref = model::C(p, q, qd) * qd + model::g(p, q);
    CHECK((D - D_ref).norm() <= 1e-13 * D_ref.norm());
    CHECK((rhs0 - rhs - bias_ref).norm() <= 1e-12 * (bias_ref.norm() + rhs0.norm()));
  }
}
