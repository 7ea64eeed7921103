// Both Riccati recursions on constant (LTI) systems, where the periodic problem reduces
// to the discrete algebraic Riccati equation (DARE): against the scalar closed form and
// against an independent solver (stable invariant subspace of the symplectic matrix).
#include "repetita/gaingen/riccati.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <cmath>
#include <random>

// The paper arm's 3 joints: state 6, input 3.
using Mat3 = repetita::model::Mat3;


// The paper arm's 3 joints: state 6, input 3.
using Mat6 = repetita::gaingen::StateMat<3>;
using Mat63 = repetita::gaingen::InputMat<3>;
using Mat36 = repetita::gaingen::GainMat<3>;


using namespace repetita::gaingen;

namespace {

// Scalar DARE: b^2 P^2 + (r (1 - a^2) - q b^2) P - q r = 0, positive root.
double scalar_dare(double a, double b, double q, double r) {
  if (b == 0.0) return q / (1.0 - a * a);
  const double c = r * (1.0 - a * a) - q * b * b;
  return (-c + std::sqrt(c * c + 4.0 * b * b * q * r)) / (2.0 * b * b);
}

// The independent solvers below work in dynamic sizes: they run once per test, and
// fixed-size 12x12 eigen and 36x36 LU solvers took most of this file's compile time.
using Eigen::MatrixXcd;
using Eigen::MatrixXd;

// DARE by the symplectic matrix Z of (A, B, Q, R): the stable eigenvectors [U1; U2]
// give P = U2 U1^-1 (Pappas, Laub, Sandell 1980). Needs A invertible.
Mat6 dare_by_eigenvectors(const Mat6& A, const Mat63& B, const Mat6& Q, const Mat3& R) {
  const MatrixXd Ait = MatrixXd(A).inverse().transpose();
  const MatrixXd G = MatrixXd(B) * MatrixXd(R).inverse() * B.transpose();
  MatrixXd Z(12, 12);
  Z << A + G * Ait * Q, -G * Ait, -Ait * Q, Ait;
  Eigen::EigenSolver<MatrixXd> es(Z);
  MatrixXcd U(12, 6);
  int n = 0;
  for (int i = 0; i < 12; ++i) {
    if (std::abs(es.eigenvalues()(i)) < 1.0) {
      REQUIRE(n < 6);
      U.col(n++) = es.eigenvectors().col(i);
    }
  }
  REQUIRE(n == 6);
  const MatrixXcd U1 = U.topRows(6);
  const MatrixXcd U2 = U.bottomRows(6);
  const MatrixXcd P = U2 * U1.inverse();
  return P.real();
}

// DARE by Newton-Kleinman (Hewer 1971): from a stabilising K, solve the discrete
// Lyapunov equation P = Acl^T P Acl + Q + K^T R K exactly (Kronecker form), update K.
Mat6 dare_by_newton(const Mat6& A, const Mat63& B, const Mat6& Q, const Mat3& R, Mat36 K) {
  Mat6 P = Mat6::Zero();
  for (int it = 0; it < 60; ++it) {
    const Mat6 Acl = A - B * K;
    const Mat6 rhs = Q + K.transpose() * R * K;
    MatrixXd L = MatrixXd::Identity(36, 36);
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) L.block(6 * j, 6 * i, 6, 6) -= Acl(i, j) * Acl.transpose();  // vec(Acl^T P Acl)
    const Eigen::VectorXd vp = L.fullPivLu().solve(Eigen::Map<const Eigen::VectorXd>(rhs.data(), 36));
    const Mat6 P_new = Eigen::Map<const Mat6>(vp.data());
    K = (R + B.transpose() * P_new * B).ldlt().solve(B.transpose() * P_new * A);
    const bool done = (P_new - P).norm() <= 1e-14 * P_new.norm();
    P = 0.5 * (P_new + P_new.transpose());
    if (done) break;
  }
  return P;
}

Mat36 dare_gain(const Mat6& A, const Mat63& B, const Mat3& R, const Mat6& P) {
  return (R + B.transpose() * P * B).ldlt().solve(B.transpose() * P * A);
}

template <class M>
double rel(const M& a, const M& b) { return (a - b).norm() / std::max(1e-300, b.norm()); }

RiccatiResult<3> run(bool forward, const Mat6& A, const Mat63& B, const Mat6& Q, const Mat3& R, int n_steps,
                  int max_periods, double tol = 1e-12) {
  const std::vector<Mat6> As(static_cast<std::size_t>(n_steps), A);
  const std::vector<Mat63> Bs(static_cast<std::size_t>(n_steps), B);
  return forward ? paper_forward(As, Bs, Q, R, tol, max_periods) : periodic_backward(As, Bs, Q, R, tol, max_periods);
}

}  // namespace

TEST_CASE("LTI: both recursions reach the scalar DARE closed form", "[gaingen][riccati]") {
  // Six decoupled scalar problems: states 0..2 driven by inputs 0..2 (one unstable,
  // one marginal, one stable), states 3..5 undriven and stable (P = q / (1 - a^2)).
  const double a[6] = {1.2, 1.0, 0.7, 0.5, -0.3, 0.9};
  const double b[3] = {0.5, 0.01, 2.0};
  const double q[6] = {1.0, 1e4, 3.0, 2.0, 1.0, 0.5};
  const double r[3] = {1.0, 10.0, 0.2};
  Mat6 A = Mat6::Zero(), Q = Mat6::Zero();
  Mat63 B = Mat63::Zero();
  Mat3 R = Mat3::Zero();
  for (int i = 0; i < 6; ++i) A(i, i) = a[i], Q(i, i) = q[i];
  for (int i = 0; i < 3; ++i) B(i, i) = b[i], R(i, i) = r[i];

  for (const bool forward : {true, false}) {
    for (const int n_steps : {1, 7}) {
      const RiccatiResult<3> res = run(forward, A, B, Q, R, n_steps, 200000 / n_steps);
      INFO((forward ? "paper-forward" : "periodic") << ", N = " << n_steps);
      REQUIRE(res.converged);
      CHECK(res.residual < 1e-12);
      // The stopping rule is norm-wise relative, so is the accuracy checked.
      const double P_max = res.P[0].cwiseAbs().maxCoeff();
      for (std::size_t k = 0; k < res.K.size(); ++k) {
        for (int i = 0; i < 6; ++i) {
          const double P = scalar_dare(a[i], i < 3 ? b[i] : 0.0, q[i], i < 3 ? r[i] : 1.0);
          CHECK(res.P[k](i, i) == Approx(P).epsilon(1e-9).margin(1e-10 * P_max));
          if (i < 3) CHECK(res.K[k](i, i) == Approx(b[i] * P * a[i] / (r[i] + b[i] * b[i] * P)).epsilon(1e-9));
        }
        // Decoupled: everything off the diagonal stays (numerically) zero.
        CHECK((res.P[k] - Mat6(res.P[k].diagonal().asDiagonal())).norm() <= 1e-12 * res.P[k].norm());
      }
    }
  }
}

TEST_CASE("LTI: both recursions reach the DARE of a coupled 6x6 system", "[gaingen][riccati]") {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto rnd = [&](auto m) {
    for (int i = 0; i < m.rows(); ++i)
      for (int j = 0; j < m.cols(); ++j) m(i, j) = u(rng);
    return m;
  };
  const Mat6 A = Mat6::Identity() + 0.3 * rnd(Mat6());
  const Mat63 B = rnd(Mat63());
  const Mat6 Lq = rnd(Mat6());
  const Mat6 Q = Lq * Lq.transpose() + 0.1 * Mat6::Identity();
  const Mat3 Lr = rnd(Mat3());
  const Mat3 R = Lr * Lr.transpose() + 0.5 * Mat3::Identity();

  const Mat6 P_ref = dare_by_eigenvectors(A, B, Q, R);
  // The reference really solves the DARE.
  const Mat36 K_ref = dare_gain(A, B, R, P_ref);
  const Mat6 dare_res = Q + A.transpose() * P_ref * A - A.transpose() * P_ref * B * K_ref - P_ref;
  REQUIRE(dare_res.norm() < 1e-8 * P_ref.norm());

  for (const bool forward : {true, false}) {
    const RiccatiResult<3> res = run(forward, A, B, Q, R, 5, 20000);
    INFO((forward ? "paper-forward" : "periodic"));
    REQUIRE(res.converged);
    for (std::size_t k = 0; k < res.K.size(); ++k) {
      CHECK(rel(res.P[k], P_ref) < 1e-8);
      CHECK(rel(res.K[k], K_ref) < 1e-8);
    }
  }
}

TEST_CASE("LTI at the paper's scale: sigma = 1 ms, Q = 1e8 I, R = 10 I", "[gaingen][riccati]") {
  // Joint-space error dynamics like the robot's: A = [I, sigma I; 0, I - sigma c], B =
  // [0; sigma m^-1]. P reaches ~1e11: the case the symmetric update is there for.
  const double sigma = 1e-3;
  Mat6 A = Mat6::Identity();
  A.topRightCorner<3, 3>() = sigma * Mat3::Identity();
  const Eigen::Vector3d c(20.0, 35.0, 50.0), m_inv(1.5, 0.8, 3.0);
  A.bottomRightCorner<3, 3>() = Mat3::Identity() - sigma * Mat3(c.asDiagonal());
  Mat63 B = Mat63::Zero();
  B.bottomRows<3>() = sigma * Mat3(m_inv.asDiagonal());
  B(3, 1) = 0.2 * sigma;  // some coupling
  A(4, 5) = 0.01;
  const Mat6 Q = 1e8 * Mat6::Identity();
  const Mat3 R = 10.0 * Mat3::Identity();

  // Newton-Kleinman from a stabilising PD gain (the symplectic-matrix method is too
  // ill-conditioned here: all 12 eigenvalues crowd around 1).
  Mat36 K0 = Mat36::Zero();
  for (int j = 0; j < 3; ++j) K0(j, j) = 100.0 / m_inv(j), K0(j, j + 3) = 20.0 / m_inv(j);
  Eigen::EigenSolver<MatrixXd> es(MatrixXd(A - B * K0), false);
  REQUIRE(es.eigenvalues().cwiseAbs().maxCoeff() < 1.0);
  const Mat6 P_ref = dare_by_newton(A, B, Q, R, K0);
  const Mat36 K_ref = dare_gain(A, B, R, P_ref);
  const Mat6 dare_res = Q + A.transpose() * P_ref * A - A.transpose() * P_ref * B * K_ref - P_ref;
  REQUIRE(dare_res.norm() < 1e-9 * P_ref.norm());
  for (const bool forward : {true, false}) {
    const RiccatiResult<3> res = run(forward, A, B, Q, R, 50, 2000);
    INFO((forward ? "paper-forward" : "periodic") << ": " << res.periods << " periods");
    REQUIRE(res.converged);
    CHECK(rel(res.P.back(), P_ref) < 1e-7);
    CHECK(rel(res.K.back(), K_ref) < 1e-7);
    CHECK(rel(res.P.back(), P_ref) > 0.0);  // not the same computation
  }
}

TEST_CASE("A recursion that is not given enough periods says so", "[gaingen][riccati]") {
  Mat6 A = 1.1 * Mat6::Identity();
  Mat63 B = Mat63::Zero();
  B.topRows<3>() = 0.01 * Mat3::Identity();
  B.bottomRows<3>() = 0.01 * Mat3::Identity();
  const RiccatiResult<3> res = run(true, A, B, Mat6::Identity(), Mat3::Identity(), 3, 2);
  CHECK_FALSE(res.converged);
  CHECK(res.periods == 2);
  CHECK(res.residual > 1e-12);
}
