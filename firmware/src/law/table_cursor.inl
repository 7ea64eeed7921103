// TableCursor: interpolation and the tracking error (law/table_cursor.hpp).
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

// e = (ref[s0] - meas) + f * (ref[s1] - ref[s0]); see the header.
template <int N>
void error_of(const float (&a)[N], const float (&b)[N], float f, const float (&meas)[N], float* out) {
  for (int j = 0; j < N; ++j) {
    const float base = a[j] - meas[j];
    out[j] = (f == 0.f) ? base : base + f * (b[j] - a[j]);
  }
}

}  // namespace detail

template <int N>
REPETITA_FW_INLINE void TableCursor<N>::step_at(const Bracket& b, TableStep<N>& out, bool trajectory) const {
  const TableStep<N>& a = steps_[b.s0];
  if (b.f == 0.f) {
    out = a;
    return;
  }
  const TableStep<N>& c = steps_[b.s1];
  if (trajectory) {
    detail::lerp(a.q_d_rad, c.q_d_rad, b.f, out.q_d_rad);
    detail::lerp(a.qd_d_radps, c.qd_d_radps, b.f, out.qd_d_radps);
  }
  detail::lerp(a.K, c.K, b.f, out.K);
  detail::lerp(a.V_d_v, c.V_d_v, b.f, out.V_d_v);
  detail::lerp(a.pinvB_lower, c.pinvB_lower, b.f, out.pinvB_lower);
  detail::lerp(a.A_lower, c.A_lower, b.f, out.A_lower);
  detail::lerp(a.B_lower, c.B_lower, b.f, out.B_lower);
}

template <int N>
REPETITA_FW_INLINE void TableCursor<N>::tracking_error(const Bracket& b, const hal::EncoderSample<N>& m,
                                    float (&x)[states_of(N)]) const {
  const TableStep<N>& a = steps_[b.s0];
  const TableStep<N>& c = steps_[b.s1];
  detail::error_of<N>(a.q_d_rad, c.q_d_rad, b.f, m.q_rad, x);
  detail::error_of<N>(a.qd_d_radps, c.qd_d_radps, b.f, m.qd_radps, x + N);
}

}  // namespace repetita::fw
