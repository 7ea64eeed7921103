// TableCursor: interpolation and the tracking error (law/table_cursor.hpp), and the
// products the law forms with table values read in place.
#pragma once

#include <cstddef>

#include "eigen_types.hpp"
#include "repetita/firmware/law/table_cursor.hpp"

namespace repetita::fw {
namespace detail {

// f == 0 (a stored step, or kHold) copies exactly; the test is outside the loop.
template <std::size_t n>
void lerp(const float (&a)[n], const float (&b)[n], float f, float (&out)[n]) {
  for (std::size_t i = 0; i < n; ++i) out[i] = a[i] + f * (b[i] - a[i]);
}

// One field of a TableCursor::Ref: value i is a[i] + f (b[i] - a[i]), the float
// operations step_at() stores, formed where the law uses it; with the table's increments
// (kIncrements: b is d = fl(b - a)) a[i] + f d[i], the same operations less the
// subtraction made offline.
template <bool kIncrements>
struct LerpOf {
  const float* a;
  const float* b;
  float f;
  REPETITA_FW_INLINE float d(int i) const {  // the increment of value i
    if constexpr (kIncrements) return b[i];
    else return b[i] - a[i];
  }
  REPETITA_FW_INLINE float operator[](int i) const { return a[i] + f * d(i); }
};
template <int N>
using Lerp = LerpOf<TableCursor<N>::kIncrements>;
// sum_{j in [Start, Start + Len)} t(j), in the order Eigen sums a row of a fixed-size
// product with the vector: its unrolled reduction (redux_novec_unroller) adds the two
// halves, recursively. The core's products of table values read in place use it, so
// they give the bits of Eigen's product of the interpolated step (Eigen 3.4, no
// vectorisation, every size of the core unrolled; test `fw products`).
template <int Start, int Len, class Term>
REPETITA_FW_INLINE float tree_sum(const Term& t) {
  if constexpr (Len == 1) {
    return t(Start);
  } else {
    return tree_sum<Start, Len / 2>(t) + tree_sum<Start + Len / 2, Len - Len / 2>(t);
  }
}

// y = M x for a row-major R x C matrix M given by value i = m[i] (a Lerp, or a plain
// array), as Eigen's Map<Matrix<float, R, C, RowMajor>> * x gives it.
template <int R, int C, class M>
REPETITA_FW_INLINE void mat_vec(const M& m, const float* x, float* y) {
  for (int i = 0; i < R; ++i) y[i] = tree_sum<0, C>([&](int j) { return m[i * C + j] * x[j]; });
}

// y = M x for a table matrix read in place. A small one (the paper arm's) is read where
// each product term needs it; a large one is interpolated into a buffer first (a loop)
// and then multiplied: fully unrolled, its terms would not fit the registers (the 6-joint
// tick spilled more than it saved). Same bits either way.
template <int R, int C, bool kIncrements>
REPETITA_FW_INLINE void lerp_mat_vec(const LerpOf<kIncrements>& m, const float* x, float* y) {
  if constexpr (R * C <= 32) {
    mat_vec<R, C>(m, x, y);
  } else {
    float values[R * C];
    for (int i = 0; i < R * C; ++i) values[i] = m[i];
    mat_vec<R, C>(values, x, y);
  }
}

}  // namespace detail

template <int N>
void TableCursor<N>::step_at(const Bracket& b, TableStep<N>& out) const {
  const TableStep<N>& a = steps_[b.s0];
  if (b.f == 0.f) {
    out = a;
    return;
  }
  const TableStep<N>& c = steps_[b.s1];
  detail::lerp(a.q_d_rad, c.q_d_rad, b.f, out.q_d_rad);
  detail::lerp(a.qd_d_radps, c.qd_d_radps, b.f, out.qd_d_radps);
  detail::lerp(a.K, c.K, b.f, out.K);
  detail::lerp(a.V_d_v, c.V_d_v, b.f, out.V_d_v);
  detail::lerp(a.pinvB_lower, c.pinvB_lower, b.f, out.pinvB_lower);
  detail::lerp(a.A_lower, c.A_lower, b.f, out.A_lower);
  detail::lerp(a.B_lower, c.B_lower, b.f, out.B_lower);
}

// e = (ref[s0] - meas) + f * (ref[s1] - ref[s0]); see the header. On a stored step
// (b = a, f = -0) that is ref[s0] - meas exactly.
template <int N>
REPETITA_FW_INLINE void TableCursor<N>::tracking_error(const Ref& r, const hal::EncoderSample<N>& m,
                                                       float (&x)[states_of(N)]) {
  const detail::Lerp<N> q_d{r.a->q_d_rad, r.b->q_d_rad, r.f};
  const detail::Lerp<N> qd_d{r.a->qd_d_radps, r.b->qd_d_radps, r.f};
  for (int j = 0; j < N; ++j) {
    x[j] = (r.a->q_d_rad[j] - m.q_rad[j]) + r.f * q_d.d(j);
    x[N + j] = (r.a->qd_d_radps[j] - m.qd_radps[j]) + r.f * qd_d.d(j);
  }
}

}  // namespace repetita::fw
