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

  // Whether b of a Ref is the segment's stored increment (table.hpp) or its end.
  static constexpr bool kIncrements = stores_increments(N);

  // The step at a phase read in place, without a copy: value i of a field is
  // a[i] + f (b[i] - a[i]), the interpolation step_at() stores, or, where the table
  // stores the increments (kIncrements), a[i] + f d[i] with b pointing at the segment's
  // d = fl(b - a), the same bits. On a stored step (and for kHold) b is a (or the zero
  // increment) and f is -0, so the same formula gives a[i] bit for bit: a - a = +0 for a
  // finite a (validated), -0 * +0 = -0 and a + -0 = a, also for a = -0.
  // One formula on every tick: the law reads each value where it uses it.
  struct Ref {
    const TableStep<N>* a;
    const TableStep<N>* b;
    float f;
  };

  // The table must have passed validation (Controller::init).
  void attach(const TableHeader<N>& header, const TableStep<N>* steps, const TableStep<N>* increments) {
    steps_ = steps;
    increments_ = increments;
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

  // The step at phase p: the bracket's s0, s1 and f (the same f, r / stride in float),
  // with b = a and f = -0 where the bracket's f is 0.
  Ref ref(std::uint32_t phase) const {
    const std::uint32_t s0 = phase / stride_;
    const std::uint32_t r = phase - s0 * stride_;
    if (!linear_ || r == 0u) return Ref{&steps_[s0], at_step(s0), -0.f};
    return Ref{&steps_[s0], segment(s0), static_cast<float>(r) / static_cast<float>(stride_)};
  }

  // ref(k) and ref(k - 1 mod N) from one division: phase k - 1 is in k's segment at
  // r - 1, or at the end (r = stride - 1) of the segment before (the last one for k = 0).
  // (inlined into the law: called out of line, its two Refs went through memory)
  __attribute__((always_inline)) void refs(std::uint32_t k, Ref& now, Ref& before) const {
    const std::uint32_t s0 = k / stride_;
    const std::uint32_t r = k - s0 * stride_;
    const TableStep<N>* a = &steps_[s0];
    const float stride = static_cast<float>(stride_);
    const std::uint32_t sp = (s0 == 0u) ? n_stored_ - 1u : s0 - 1u;  // the segment before
    const TableStep<N>* p = &steps_[sp];
    if (!linear_) {  // kHold: the stored step at or before each phase
      now = Ref{a, at_step(s0), -0.f};
      before = (r != 0u) ? now : Ref{p, at_step(sp), -0.f};
      return;
    }
    if (r == 0u) {
      now = Ref{a, at_step(s0), -0.f};
      const std::uint32_t rp = stride_ - 1u;
      before = (rp == 0u) ? Ref{p, at_step(sp), -0.f} : Ref{p, segment(sp), static_cast<float>(rp) / stride};
      return;
    }
    now = Ref{a, segment(s0), static_cast<float>(r) / stride};
    const std::uint32_t rp = r - 1u;
    if (rp == 0u) before = Ref{a, at_step(s0), -0.f};
    else before = Ref{a, now.b, static_cast<float>(rp) / stride};
  }

  // Every field of the step at the bracket (phase), interpolated (for tools and tests;
  // the law reads the table through ref()).
  void step_at(const Bracket& b, TableStep<N>& out) const;
  void step_at(std::uint32_t phase, TableStep<N>& out) const { step_at(bracket(phase), out); }

  // x = [q_d - q; qd_d - qd] (15) at the step, rounded at the error's scale.
  static void tracking_error(const Ref& r, const hal::EncoderSample<N>& m, float (&x)[states_of(N)]);

 private:
  // b of a Ref on stored step s (f = -0), and of one inside the segment from s.
  __attribute__((always_inline)) const TableStep<N>* at_step(std::uint32_t s) const {
    if constexpr (kIncrements) return &kZeroIncrement;
    else return &steps_[s];
  }
  __attribute__((always_inline)) const TableStep<N>* segment(std::uint32_t s) const {
    if constexpr (kIncrements) return &increments_[s];
    else return &steps_[(s + 1u == n_stored_) ? 0u : s + 1u];
  }
  static constexpr TableStep<N> kZeroIncrement{};  // every value +0

  const TableStep<N>* steps_ = nullptr;
  const TableStep<N>* increments_ = nullptr;
  std::uint32_t n_steps_ = 0u;
  std::uint32_t stride_ = 1u;
  std::uint32_t n_stored_ = 0u;
  bool linear_ = true;
};

}  // namespace repetita::fw
