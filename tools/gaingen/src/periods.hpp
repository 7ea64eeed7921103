// The period iteration of both Riccati variants (riccati.hpp), on any storage of one
// period (private to the generator: riccati.cpp runs it on the vectors of its public API,
// generate.cpp on the table's own steps or on compact per-step blocks, without copies).
//
// `Steps` gives, for k = 0..size()-1: forward(p, k, Q, R, &K) and backward(P, k, Q, R, &K)
// (paper_forward_step / backward_step on its system at k: the general A_k, B_k of the
// public API or the generator's ErrorSystem) and K(k), P(k) (references, written with the current period; until overwritten they hold
// the previous period's values, which is what the periodicity rule compares against).
//
// Exactly the same arithmetic as running every period in full, with one shortcut: the
// recursion carries one matrix from step to step, so when, in a period j >= 2, the
// stored P at some step equals bit for bit the previous period's P there, every later
// step of period j repeats period j-1 exactly (the same operations on the same values),
// and period j+1 repeats period j. The rest of period j is then the stored one and period
// j+1 needs no arithmetic: its residual is exactly 0. (The paper's table: period 3
// meets period 2 at k = 8159 of 20 000, so 48 160 steps instead of 60 000; where it
// meets depends on the last bits of the arithmetic: 41 819 steps with the general
// full-matrix steps.)
#pragma once

#include "repetita/gaingen/riccati.hpp"

#include <cstring>
#include <limits>
#include <stdexcept>
#include <vector>

namespace repetita::gaingen::detail {

// One period of K and P with the periodicity rule's running maxima (riccati.hpp):
// max_k ||K_k(j) - K_k(j-1)||_F and max_k ||K_k(j)||_F, the same for P.
template <int N, class Steps>
class PeriodRecord {
 public:
  PeriodRecord(Steps& steps, std::size_t n) : steps_(steps), norm_K_(n, 0.0), norm_P_(n, 0.0) {}

  void start(int period) {
    compare_ = period >= 2;
    diff_K_ = size_K_ = diff_P_ = size_P_ = 0.0;
  }

  // Stores step k of the current period; true when it repeats the previous period's bit
  // for bit (from here on the whole period does: see the file comment).
  bool store(std::size_t k, const GainMat<N>& K, const StateMat<N>& P) {
    GainMat<N>& K_old = steps_.K(k);
    StateMat<N>& P_old = steps_.P(k);
    const double nK = K.norm();
    const double nP = P.norm();
    bool same = false;
    if (compare_) {
      diff_K_ = std::max(diff_K_, (K - K_old).norm());
      diff_P_ = std::max(diff_P_, (P - P_old).norm());
      same = std::memcmp(P.data(), P_old.data(), sizeof(double) * StateMat<N>::SizeAtCompileTime) == 0;
    }
    size_K_ = std::max(size_K_, nK);
    size_P_ = std::max(size_P_, nP);
    K_old = K;
    P_old = P;
    norm_K_[k] = nK;
    norm_P_[k] = nP;
    return same;
  }

  // Step k holds the previous period's values, which this period repeats exactly: their
  // differences are 0 and their norms the stored ones.
  void repeat(std::size_t k) {
    size_K_ = std::max(size_K_, norm_K_[k]);
    size_P_ = std::max(size_P_, norm_P_[k]);
  }

  double residual_K() const { return size_K_ > 0.0 ? diff_K_ / size_K_ : diff_K_; }
  double residual_P() const { return size_P_ > 0.0 ? diff_P_ / size_P_ : diff_P_; }

 private:
  Steps& steps_;
  std::vector<double> norm_K_, norm_P_;
  bool compare_ = false;
  double diff_K_ = 0.0, size_K_ = 0.0, diff_P_ = 0.0, size_P_ = 0.0;
};

// Runs whole periods until K and P of two successive periods agree within tol, or
// max_periods have run. The result's K and P vectors stay empty: the values are in steps.
template <int N, class Steps>
RiccatiResult<N> iterate_periods(Steps& steps, Riccati variant, const StateMat<N>& Q, const Mat<N>& R, double tol,
                                 int max_periods) {
  const std::size_t n = steps.size();
  if (n == 0) throw std::invalid_argument("riccati: A and B must be non-empty and equal in length");
  if (max_periods < 1) throw std::invalid_argument("riccati: max_periods must be >= 1");
  for (std::size_t k = 0; k < n; ++k) {
    steps.K(k).setZero();
    steps.P(k).setZero();
  }
  PeriodRecord<N, Steps> rec(steps, n);
  RiccatiResult<N> r;
  r.residual = std::numeric_limits<double>::infinity();
  // paper-forward: p_{k-1} -> p_k by (35), K_k from p_k by (34), from p_{-1} = 0; the p of
  // k = N-1 carried across the wrap. periodic: P_{k+1} -> K_k, P_k from P_N = 0, P_0
  // carried across (stored P(k) = P_{k+1}, the P K_k comes from).
  StateMat<N> carried = StateMat<N>::Zero();
  for (int period = 1; period <= max_periods; ++period) {
    rec.start(period);
    bool repeats = false;
    if (variant == Riccati::kPaperForward) {
      for (std::size_t k = 0; k < n; ++k) {
        GainMat<N> K;
        carried = steps.forward(carried, k, Q, R, &K);
        ++r.steps;
        if (rec.store(k, K, carried)) {
          repeats = true;
          for (std::size_t i = k + 1; i < n; ++i) rec.repeat(i);
          carried = steps.P(n - 1);  // the previous period's last p, this period's too
          break;
        }
      }
    } else {
      const StateMat<N> start = carried;  // P_N of this sweep
      for (std::size_t i = n; i-- > 0;) {
        GainMat<N> K;
        const StateMat<N> next = steps.backward(carried, i, Q, R, &K);
        ++r.steps;
        if (rec.store(i, K, carried)) {
          repeats = true;
          for (std::size_t j = i; j-- > 0;) rec.repeat(j);
          // This sweep ends where the previous one did, which is where this one began.
          carried = start;
          break;
        }
        carried = next;
      }
    }
    r.periods = period;
    if (period >= 2) {
      r.residual = rec.residual_K();
      r.p_residual = rec.residual_P();
      if (r.residual < tol && r.p_residual < tol) {
        r.converged = true;
        break;
      }
    }
    if (repeats && period < max_periods) {
      // Period j+1 starts from the state period j started from: it repeats period j
      // exactly, so its residuals are 0 (and so are those of any later period).
      r.residual = 0.0;
      r.p_residual = 0.0;
      r.converged = 0.0 < tol;
      r.periods = r.converged ? period + 1 : max_periods;
      break;
    }
  }
  return r;
}

}  // namespace repetita::gaingen::detail
