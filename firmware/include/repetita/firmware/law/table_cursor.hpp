// Component of the tick: the table cursor. Phase k -> where k falls between stored
// steps, the table step at k (interpolated when stride > 1), and the tracking error
// x_k = [q_d - q; qd_d - qd] of eq. (15) against it.
//
// Numerics of the error: q is ~1 rad, so float32 q_d and q carry ~6e-8 rad of
// representation error each, and the errors we care about are ~1e-5 rad. The
// subtraction q_d - q of two float32 values within a factor 2 of each other is exact
// (Sterbenz), so the only loss is the measurement's own rounding. What must be avoided
// is forming an interpolated q_d at the 1-rad scale first: the error is
// e = (q_d[s] - q) + f * (q_d[s+1] - q_d[s]), where the first difference is exact and
// the interpolation increment is rounded at the scale of the error, not of q.
#pragma once

#include <cstdint>

#include "repetita/firmware/joints.hpp"
#include "repetita/firmware/table.hpp"
#include "repetita/hal/status.hpp"

namespace repetita::fw {

template <int N>
class TableCursor {
 public:
  // Where phase p falls between stored steps: s0, the next stored step s1 (wrapping
  // from the last stored entry to the first, the trajectory is periodic) and the
  // fraction f in [0, 1), exactly 0 on stored steps and for kHold.
  struct Bracket {
    std::uint32_t s0;
    std::uint32_t s1;
    float f;
  };

  // The table must have passed validation (Controller::init).
  void attach(const TableHeader<N>& header, const TableStep<N>* steps) {
    steps_ = steps;
    n_steps_ = header.n_steps;
    stride_ = header.stride;
    n_stored_ = header.n_stored;
    linear_ = header.interpolation == static_cast<std::uint32_t>(Interpolation::kLinear);
  }
  void detach() { *this = TableCursor{}; }

  std::uint32_t n_steps() const { return n_steps_; }
  std::uint32_t next(std::uint32_t k) const { return (k + 1u == n_steps_) ? 0u : k + 1u; }
  std::uint32_t previous(std::uint32_t k) const { return (k == 0u) ? n_steps_ - 1u : k - 1u; }

  Bracket bracket(std::uint32_t phase) const {
    Bracket b{};
    b.s0 = phase / stride_;
    const std::uint32_t r = phase % stride_;
    b.s1 = (b.s0 + 1u == n_stored_) ? 0u : b.s0 + 1u;
    b.f = (linear_ && r != 0u) ? static_cast<float>(r) / static_cast<float>(stride_) : 0.f;
    return b;
  }

  // Every field of the step at the bracket (phase), interpolated; with `trajectory`
  // false, q_d and qd_d are left out (the law forms the error from the stored steps and
  // reads the interpolated qd_d only for the observer).
  void step_at(const Bracket& b, TableStep<N>& out, bool trajectory = true) const;
  void step_at(std::uint32_t phase, TableStep<N>& out) const { step_at(bracket(phase), out); }

  // x = [q_d - q; qd_d - qd] (15) at the bracket, rounded at the error's scale.
  void tracking_error(const Bracket& b, const hal::EncoderSample<N>& m, float (&x)[states_of(N)]) const;

 private:
  const TableStep<N>* steps_ = nullptr;
  std::uint32_t n_steps_ = 0u;
  std::uint32_t stride_ = 1u;
  std::uint32_t n_stored_ = 0u;
  bool linear_ = true;
};

}  // namespace repetita::fw
