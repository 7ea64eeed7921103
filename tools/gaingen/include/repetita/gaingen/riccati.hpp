// Riccati recursions for the periodic discrete system x_{k+1} = A_k x_k + B_k u_k,
// k = 0..N-1 repeating (eq. 16), with weights Q (6x6, PSD) and R (3x3, PD). Double
// precision; every update is written in the symmetric "Joseph" form
//   p' = Q + (A - B G)^T p (A - B G) + G^T R G,  G = (R + B^T p B)^-1 B^T p A,
// which equals the printed (35) algebraically but keeps p symmetric and PSD in
// floating point with Q = 1e8 I (p is also symmetrised after each step).
#pragma once

#include "repetita/gaingen/config.hpp"

#include <vector>

namespace repetita::gaingen {

template <int N>
struct RiccatiResult {
  std::vector<GainMat<N>> K;  // K_k, k = 0..N-1, of the last (converged) period
  std::vector<StateMat<N>> P;   // the p that K_k was computed from (paper-forward: p_k; periodic: P_{k+1})
  int periods = 0;       // periods the recursion ran, the first one included
  long long steps = 0;   // recursion steps computed: a period that repeats the previous one bit
                         // for bit stops there, and the period after it needs none (periods.hpp)
  // max_k ||K_k(period j) - K_k(period j-1)||_F / max_k ||K_k(period j)||_F for the last
  // two periods j-1, j: the recursion stops when this and p_residual are < tol.
  double residual = 0.0;
  double p_residual = 0.0;  // the same rule on P: K alone can miss modes it does not act on
  bool converged = false;
};

// The linearised error system of eq. (16) in the form the generator builds it:
// A_k = [I, sigma I; 0, A_lower], B_k = [0; B_lower] (N x N blocks). The steps below that
// take it compute the same Joseph-form updates as the general ones, with the zero and
// identity blocks left out of the products and (R + B^T p B), SPD as R is PD, applied as
// its explicit inverse: about half the arithmetic and no chains of substitutions, rounded
// in another order (the last bits of K and p differ from the general steps', ~1e-15
// relative).
template <int N>
struct ErrorSystem {
  double sigma = 0.0;
  Mat<N> A_lower;
  Mat<N> B_lower;
};

// One step of the paper's forward recursion: p_k from p_{k-1} by (35), then K_k from p_k
// by (34) (note: K_k uses p_k, the p just computed, as printed).
template <int N>
StateMat<N> paper_forward_step(const StateMat<N>& p_prev, const StateMat<N>& A, const InputMat<N>& B, const StateMat<N>& Q, const Mat<N>& R,
                        GainMat<N>* K);

// One step of the standard backward recursion: from P_{k+1}, K_k = (R + B^T P_{k+1} B)^-1
// B^T P_{k+1} A_k and P_k = Q + A^T P_{k+1} A - A^T P_{k+1} B K_k.
template <int N>
StateMat<N> backward_step(const StateMat<N>& P_next, const StateMat<N>& A, const InputMat<N>& B, const StateMat<N>& Q, const Mat<N>& R, GainMat<N>* K);

// The same two steps on the structured system.
template <int N>
StateMat<N> paper_forward_step(const StateMat<N>& p_prev, const ErrorSystem<N>& sys, const StateMat<N>& Q, const Mat<N>& R,
                               GainMat<N>* K);
template <int N>
StateMat<N> backward_step(const StateMat<N>& P_next, const ErrorSystem<N>& sys, const StateMat<N>& Q, const Mat<N>& R, GainMat<N>* K);

// paper-forward: eqs. (34)-(35) from p_{-1} = 0, run forward over period after period
// (p carried across the wrap k = N-1 -> 0) until the residual between the K of two
// successive periods is < tol, or max_periods have run (converged = false).
template <int N>
RiccatiResult<N> paper_forward(const std::vector<StateMat<N>>& A, const std::vector<InputMat<N>>& B, const StateMat<N>& Q, const Mat<N>& R,
                            double tol, int max_periods);

// The same on the structured system (what the generator runs).
template <int N>
RiccatiResult<N> paper_forward(const std::vector<ErrorSystem<N>>& system, const StateMat<N>& Q, const Mat<N>& R, double tol,
                               int max_periods);

// periodic: backward recursion over the period from P_N = 0, with P_N := P_0 after every
// sweep, until the K of two successive sweeps agree within tol (the periodic solution of
// the periodic discrete Riccati equation).
template <int N>
RiccatiResult<N> periodic_backward(const std::vector<StateMat<N>>& A, const std::vector<InputMat<N>>& B, const StateMat<N>& Q,
                                const Mat<N>& R, double tol, int max_periods);

}  // namespace repetita::gaingen
