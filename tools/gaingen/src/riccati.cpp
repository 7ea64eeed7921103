#include "repetita/gaingen/riccati.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace repetita::gaingen {

namespace {

// G = (R + B^T p B)^-1 B^T p A, by an LDLT solve (no explicit inverse).
Mat36 gain(const Mat6& p, const Mat6& A, const Mat63& B, const Mat3& R) {
  const Mat63 pB = p * B;
  const Mat3 S = R + B.transpose() * pB;
  return S.ldlt().solve(pB.transpose() * A);
}

// Q + (A - B G)^T p (A - B G) + G^T R G, symmetrised.
Mat6 joseph(const Mat6& p, const Mat6& A, const Mat63& B, const Mat6& Q, const Mat3& R, const Mat36& G) {
  const Mat6 Acl = A - B * G;
  Mat6 out = Q + Acl.transpose() * p * Acl + G.transpose() * R * G;
  return 0.5 * (out + out.transpose());
}

void check_sizes(const std::vector<Mat6>& A, const std::vector<Mat63>& B, int max_periods) {
  if (A.empty() || A.size() != B.size()) throw std::invalid_argument("riccati: A and B must be non-empty and equal in length");
  if (max_periods < 1) throw std::invalid_argument("riccati: max_periods must be >= 1");
}

// The periodicity rule: relative change of K (or P) between two successive periods.
template <class M>
double residual(const std::vector<M>& now, const std::vector<M>& before) {
  double diff = 0.0;
  double size = 0.0;
  for (std::size_t k = 0; k < now.size(); ++k) {
    diff = std::max(diff, (now[k] - before[k]).norm());
    size = std::max(size, now[k].norm());
  }
  return size > 0.0 ? diff / size : diff;
}

}  // namespace

Mat6 paper_forward_step(const Mat6& p_prev, const Mat6& A, const Mat63& B, const Mat6& Q, const Mat3& R,
                        Mat36* K) {
  const Mat6 p = joseph(p_prev, A, B, Q, R, gain(p_prev, A, B, R));  // (35)
  if (K != nullptr) *K = gain(p, A, B, R);                             // (34), with p_k
  return p;
}

Mat6 backward_step(const Mat6& P_next, const Mat6& A, const Mat63& B, const Mat6& Q, const Mat3& R, Mat36* K) {
  const Mat36 G = gain(P_next, A, B, R);
  if (K != nullptr) *K = G;
  return joseph(P_next, A, B, Q, R, G);
}

namespace {

// Runs whole periods of `sweep` (which fills r.K and r.P for one period, carrying its
// own Riccati state across the wrap) until K and P of two successive periods agree
// within `tol` (the periodicity rule, `residual`), or max_periods have run.
template <class Sweep>
RiccatiResult iterate_periods(std::size_t n, double tol, int max_periods, Sweep sweep) {
  RiccatiResult r;
  r.K.assign(n, Mat36::Zero());
  r.P.assign(n, Mat6::Zero());
  std::vector<Mat36> previous(n, Mat36::Zero());
  std::vector<Mat6> previous_P(n, Mat6::Zero());
  r.residual = std::numeric_limits<double>::infinity();
  for (int period = 1; period <= max_periods; ++period) {
    r.K.swap(previous);
    r.P.swap(previous_P);
    sweep(r);
    r.periods = period;
    if (period >= 2) {
      r.residual = residual(r.K, previous);
      r.p_residual = residual(r.P, previous_P);
      if (r.residual < tol && r.p_residual < tol) {
        r.converged = true;
        break;
      }
    }
  }
  return r;
}

}  // namespace

RiccatiResult paper_forward(const std::vector<Mat6>& A, const std::vector<Mat63>& B, const Mat6& Q, const Mat3& R,
                            double tol, int max_periods) {
  check_sizes(A, B, max_periods);
  Mat6 p = Mat6::Zero();  // p_{-1} = 0
  return iterate_periods(A.size(), tol, max_periods, [&](RiccatiResult& r) {
    for (std::size_t k = 0; k < A.size(); ++k) {
      p = paper_forward_step(p, A[k], B[k], Q, R, &r.K[k]);
      r.P[k] = p;
    }
  });
}

RiccatiResult periodic_backward(const std::vector<Mat6>& A, const std::vector<Mat63>& B, const Mat6& Q,
                                const Mat3& R, double tol, int max_periods) {
  check_sizes(A, B, max_periods);
  Mat6 P = Mat6::Zero();  // P_N = 0 for the first sweep
  return iterate_periods(A.size(), tol, max_periods, [&](RiccatiResult& r) {
    for (std::size_t i = A.size(); i-- > 0;) {
      r.P[i] = P;  // P_{k+1}
      P = backward_step(P, A[i], B[i], Q, R, &r.K[i]);
    }
  });
}

}  // namespace repetita::gaingen
