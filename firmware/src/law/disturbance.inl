// DisturbanceEstimate: eq. (25) and its variants (law/disturbance.hpp).
#pragma once

#include "repetita/firmware/law/disturbance.hpp"
#include "eigen_types.hpp"
#include "table_cursor.inl"

namespace repetita::fw {
namespace detail {

// A_lower v + B_lower a of a step read in place: the velocity rows of the model's
// one-step prediction, in the bits of Eigen's A_prev * v + B_prev * a.
template <int N>
REPETITA_FW_INLINE void model_step(const typename TableCursor<N>::Ref& s, const float* v, const float* a,
                                   float (&out)[N]) {
  float Av[N], Ba[N];
  lerp_mat_vec<N, N>(Lerp<N>{s.a->A_lower, s.b->A_lower, s.f}, v, Av);
  lerp_mat_vec<N, N>(Lerp<N>{s.a->B_lower, s.b->B_lower, s.f}, a, Ba);
  for (int j = 0; j < N; ++j) out[j] = Av[j] + Ba[j];
}

}  // namespace detail

template <int N>
template <DisturbanceEstimator E>
REPETITA_FW_INLINE void DisturbanceEstimate<N>::update(const float (&x)[kStates], const Step& before,
                                                       const float (&acted)[N], float sigma_s, bool tdc_enabled,
                                                       float (&d)[N]) {
  if constexpr (E == DisturbanceEstimator::kObserver) {
    // d = -w^: the disturbance with the sign of (25)
    float e_pred[N], v_pred[N];
    for (int j = 0; j < N; ++j) e_pred[j] = x_hat_[j] + sigma_s * x_hat_[N + j];
    detail::model_step<N>(before, x_hat_ + N, acted, v_pred);
    for (int j = 0; j < N; ++j) {
      v_pred[j] = v_pred[j] - d_v_[j];
      const float nu = x[j] - e_pred[j];  // position innovation; the measured qd is not used
      x_hat_[j] = e_pred[j] + variant_->observer_gain[j][0] * nu;
      x_hat_[N + j] = v_pred[j] + variant_->observer_gain[j][1] * nu;
      d_v_[j] = d_v_[j] - variant_->observer_gain[j][2] * nu;
    }
    for (int j = 0; j < N; ++j) d[j] = tdc_enabled ? d_v_[j] : 0.f;
  } else {
    if (tdc_enabled) {
      // (25), velocity rows only: pinv(B_k) = [0, Mh_k/sigma].
      float raw[N];
      detail::model_step<N>(before, x_prev_ + N, acted, raw);
      for (int j = 0; j < N; ++j) {
        raw[j] = raw[j] - x[N + j];
        if constexpr (E == DisturbanceEstimator::kFiltered) d_v_[j] = d_v_[j] + variant_->tde_beta * (raw[j] - d_v_[j]);
        else d_v_[j] = raw[j];
        d[j] = d_v_[j];
      }
    } else {
      for (int j = 0; j < N; ++j) d[j] = 0.f;
    }
  }
}

template <int N>
template <DisturbanceEstimator E>
REPETITA_FW_COLD void DisturbanceEstimate<N>::predict(std::uint32_t joints, const Step& before,
                                                        const float (&acted)[N], float sigma_s,
                                                        float (&x)[kStates]) const {
  const float* base = (E == DisturbanceEstimator::kObserver) ? x_hat_ : x_prev_;
  float v_pred[N];
  detail::model_step<N>(before, base + N, acted, v_pred);
  for (int j = 0; j < N; ++j) {
    if ((joints & (1u << j)) == 0u) continue;
    x[j] = base[j] + sigma_s * base[N + j];
    x[N + j] = v_pred[j] - d_v_[j];
  }
}

}  // namespace repetita::fw
