#include "repetita/gaingen/riccati.hpp"

#include "periods.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace repetita::gaingen {

namespace {

// G = (R + B^T p B)^-1 B^T p A, by an LDLT solve (no explicit inverse).
template <int N>
GainMat<N> gain(const StateMat<N>& p, const StateMat<N>& A, const InputMat<N>& B, const Mat<N>& R) {
  const InputMat<N> pB = p * B;
  const Mat<N> S = R + B.transpose() * pB;
  return S.ldlt().solve(pB.transpose() * A);
}

// Q + (A - B G)^T p (A - B G) + G^T R G, symmetrised.
template <int N>
StateMat<N> joseph(const StateMat<N>& p, const StateMat<N>& A, const InputMat<N>& B, const StateMat<N>& Q, const Mat<N>& R, const GainMat<N>& G) {
  const StateMat<N> Acl = A - B * G;
  StateMat<N> out = Q + Acl.transpose() * p * Acl + G.transpose() * R * G;
  return 0.5 * (out + out.transpose());
}

// The same on the structured system (riccati.hpp ErrorSystem), blocks of N:
// A = [I, sI; 0, A2], B = [0; B2]. With p symmetric, B^T p = B2^T [p21, p22] =: [X1, X2], so
// S = R + X2 B2 and B^T p A = [X1, s X1 + X2 A2].
template <int N>
GainMat<N> gain(const StateMat<N>& p, const ErrorSystem<N>& sys, const Mat<N>& R) {
  const GainMat<N> X = sys.B_lower.transpose() * p.template bottomRows<N>();
  const Mat<N> S = R + X.template rightCols<N>() * sys.B_lower;
  GainMat<N> rhs;
  rhs.template leftCols<N>() = X.template leftCols<N>();
  rhs.template rightCols<N>() = sys.sigma * X.template leftCols<N>() + X.template rightCols<N>() * sys.A_lower;
  // S is SPD and S >= R (R PD): its explicit inverse (Eigen's closed form for N <= 4:
  // cofactors and one division; LU beyond) turns the solve into 2N independent dot
  // products instead of 2N chains of substitutions, each with its divisions.
  return S.inverse() * rhs;
}

// Joseph form on the structured system: A - B G = [I, sI; C], C = [0, A2] - B2 G, so
// p (A - B G) =: M = p_right C + [p_left, s p_left] and (A - B G)^T M = C^T M_bottom +
// [M_top; s M_top].
template <int N>
StateMat<N> joseph(const StateMat<N>& p, const ErrorSystem<N>& sys, const StateMat<N>& Q, const Mat<N>& R, const GainMat<N>& G) {
  GainMat<N> C = -(sys.B_lower * G);
  C.template rightCols<N>() += sys.A_lower;
  StateMat<N> M = p.template rightCols<N>() * C;
  M.template leftCols<N>() += p.template leftCols<N>();
  M.template rightCols<N>() += sys.sigma * p.template leftCols<N>();
  StateMat<N> out = C.transpose() * M.template bottomRows<N>();
  out.template topRows<N>() += M.template topRows<N>();
  out.template bottomRows<N>() += sys.sigma * M.template topRows<N>();
  out += Q + G.transpose() * R * G;
  return 0.5 * (out + out.transpose());
}

}  // namespace

template <int N>
StateMat<N> paper_forward_step(const StateMat<N>& p_prev, const ErrorSystem<N>& sys, const StateMat<N>& Q, const Mat<N>& R,
                               GainMat<N>* K) {
  const StateMat<N> p = joseph(p_prev, sys, Q, R, gain(p_prev, sys, R));  // (35)
  if (K != nullptr) *K = gain(p, sys, R);                                 // (34), with p_k
  return p;
}

template <int N>
StateMat<N> backward_step(const StateMat<N>& P_next, const ErrorSystem<N>& sys, const StateMat<N>& Q, const Mat<N>& R,
                          GainMat<N>* K) {
  const GainMat<N> G = gain(P_next, sys, R);
  if (K != nullptr) *K = G;
  return joseph(P_next, sys, Q, R, G);
}

template <int N>
StateMat<N> paper_forward_step(const StateMat<N>& p_prev, const StateMat<N>& A, const InputMat<N>& B, const StateMat<N>& Q, const Mat<N>& R,
                        GainMat<N>* K) {
  const StateMat<N> p = joseph(p_prev, A, B, Q, R, gain(p_prev, A, B, R));  // (35)
  if (K != nullptr) *K = gain(p, A, B, R);                             // (34), with p_k
  return p;
}

template <int N>
StateMat<N> backward_step(const StateMat<N>& P_next, const StateMat<N>& A, const InputMat<N>& B, const StateMat<N>& Q, const Mat<N>& R, GainMat<N>* K) {
  const GainMat<N> G = gain(P_next, A, B, R);
  if (K != nullptr) *K = G;
  return joseph(P_next, A, B, Q, R, G);
}

namespace {

// The public API's storage for detail::iterate_periods: the A_k, B_k it was given and
// the result's K and P.
template <int N>
struct VectorSteps {
  const std::vector<StateMat<N>>& a;
  const std::vector<InputMat<N>>& b;
  RiccatiResult<N>& r;
  std::size_t size() const { return a.size(); }
  StateMat<N> forward(const StateMat<N>& p, std::size_t k, const StateMat<N>& Q, const Mat<N>& R, GainMat<N>* K) const {
    return paper_forward_step<N>(p, a[k], b[k], Q, R, K);
  }
  StateMat<N> backward(const StateMat<N>& P, std::size_t k, const StateMat<N>& Q, const Mat<N>& R, GainMat<N>* K) const {
    return backward_step<N>(P, a[k], b[k], Q, R, K);
  }
  GainMat<N>& K(std::size_t k) { return r.K[k]; }
  StateMat<N>& P(std::size_t k) { return r.P[k]; }
};

// The same for the structured system.
template <int N>
struct SystemSteps {
  const std::vector<ErrorSystem<N>>& sys;
  RiccatiResult<N>& r;
  std::size_t size() const { return sys.size(); }
  StateMat<N> forward(const StateMat<N>& p, std::size_t k, const StateMat<N>& Q, const Mat<N>& R, GainMat<N>* K) const {
    return paper_forward_step<N>(p, sys[k], Q, R, K);
  }
  StateMat<N> backward(const StateMat<N>& P, std::size_t k, const StateMat<N>& Q, const Mat<N>& R, GainMat<N>* K) const {
    return backward_step<N>(P, sys[k], Q, R, K);
  }
  GainMat<N>& K(std::size_t k) { return r.K[k]; }
  StateMat<N>& P(std::size_t k) { return r.P[k]; }
};

template <int N>
RiccatiResult<N> run(Riccati variant, const std::vector<StateMat<N>>& A, const std::vector<InputMat<N>>& B,
                     const StateMat<N>& Q, const Mat<N>& R, double tol, int max_periods) {
  if (A.empty() || A.size() != B.size()) throw std::invalid_argument("riccati: A and B must be non-empty and equal in length");
  RiccatiResult<N> out;
  out.K.resize(A.size());
  out.P.resize(A.size());
  VectorSteps<N> steps{A, B, out};
  RiccatiResult<N> r = detail::iterate_periods<N>(steps, variant, Q, R, tol, max_periods);
  r.K.swap(out.K);
  r.P.swap(out.P);
  return r;
}

}  // namespace

template <int N>
RiccatiResult<N> paper_forward(const std::vector<StateMat<N>>& A, const std::vector<InputMat<N>>& B, const StateMat<N>& Q, const Mat<N>& R,
                            double tol, int max_periods) {
  return run<N>(Riccati::kPaperForward, A, B, Q, R, tol, max_periods);
}

template <int N>
RiccatiResult<N> paper_forward(const std::vector<ErrorSystem<N>>& system, const StateMat<N>& Q, const Mat<N>& R, double tol,
                               int max_periods) {
  if (system.empty()) throw std::invalid_argument("riccati: the system must be non-empty");
  RiccatiResult<N> out;
  out.K.resize(system.size());
  out.P.resize(system.size());
  SystemSteps<N> steps{system, out};
  RiccatiResult<N> r = detail::iterate_periods<N>(steps, Riccati::kPaperForward, Q, R, tol, max_periods);
  r.K.swap(out.K);
  r.P.swap(out.P);
  return r;
}

template <int N>
RiccatiResult<N> periodic_backward(const std::vector<StateMat<N>>& A, const std::vector<InputMat<N>>& B, const StateMat<N>& Q,
                                const Mat<N>& R, double tol, int max_periods) {
  return run<N>(Riccati::kPeriodic, A, B, Q, R, tol, max_periods);
}

#define REPETITA_RICCATI_INSTANTIATE(n)                                                                   \
  template StateMat<n> paper_forward_step<n>(const StateMat<n>&, const StateMat<n>&, const InputMat<n>&,    \
                                             const StateMat<n>&, const Mat<n>&, GainMat<n>*);               \
  template StateMat<n> backward_step<n>(const StateMat<n>&, const StateMat<n>&, const InputMat<n>&,         \
                                        const StateMat<n>&, const Mat<n>&, GainMat<n>*);                    \
  template StateMat<n> paper_forward_step<n>(const StateMat<n>&, const ErrorSystem<n>&, const StateMat<n>&, \
                                             const Mat<n>&, GainMat<n>*);                                   \
  template StateMat<n> backward_step<n>(const StateMat<n>&, const ErrorSystem<n>&, const StateMat<n>&,      \
                                        const Mat<n>&, GainMat<n>*);                                        \
  template RiccatiResult<n> paper_forward<n>(const std::vector<StateMat<n>>&, const std::vector<InputMat<n>>&, \
                                             const StateMat<n>&, const Mat<n>&, double, int);               \
  template RiccatiResult<n> paper_forward<n>(const std::vector<ErrorSystem<n>>&, const StateMat<n>&,       \
                                             const Mat<n>&, double, int);                                   \
  template RiccatiResult<n> periodic_backward<n>(const std::vector<StateMat<n>>&,                           \
                                                 const std::vector<InputMat<n>>&, const StateMat<n>&,       \
                                                 const Mat<n>&, double, int);
REPETITA_HOST_JOINT_COUNTS(REPETITA_RICCATI_INSTANTIATE)
#undef REPETITA_RICCATI_INSTANTIATE

}  // namespace repetita::gaingen
