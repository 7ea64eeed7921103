// DisturbanceEstimate: eq. (25) and its variants (law/disturbance.hpp).
#pragma once

#include "repetita/firmware/law/disturbance.hpp"
#include "eigen_types.hpp"

namespace repetita::fw {

template <int N>
template <DisturbanceEstimator E>
REPETITA_FW_INLINE void DisturbanceEstimate<N>::update(const float (&x)[kStates], const TableStep<N>& before,
                                                       const float (&acted)[N], float sigma_s, bool tdc_enabled,
                                                       float (&x_fb)[kStates], float (&d)[N]) {
  using T = EigenTypes<N>;
  const typename T::CMapMat A_prev(before.A_lower);
  const typename T::CMapMat B_prev(before.B_lower);
  const typename T::CMapVec a_prev(acted);
  for (int j = 0; j < N; ++j) d[j] = 0.f;
  if constexpr (E == DisturbanceEstimator::kObserver) {
    typename T::MapState xh(x_hat_);
    typename T::MapVec dv(d_v_);  // d = -w^: the disturbance with the sign of (25)
    const typename T::Vec e_pred = xh.template head<N>() + sigma_s * xh.template tail<N>();
    const typename T::Vec v_pred = A_prev * xh.template tail<N>() + B_prev * a_prev - dv;
    for (int j = 0; j < N; ++j) {
      const float nu = x[j] - e_pred(j);  // position innovation; the measured qd is not used
      xh(j) = e_pred(j) + variant_->observer_gain[j][0] * nu;
      xh(N + j) = v_pred(j) + variant_->observer_gain[j][1] * nu;
      dv(j) = dv(j) - variant_->observer_gain[j][2] * nu;
    }
    for (int i = 0; i < kStates; ++i) x_fb[i] = x_hat_[i];
    if (tdc_enabled)
      for (int j = 0; j < N; ++j) d[j] = d_v_[j];
  } else {
    for (int i = 0; i < kStates; ++i) x_fb[i] = x[i];
    if (tdc_enabled) {
      // (25), velocity rows only: pinv(B_k) = [0, Mh_k/sigma].
      const typename T::Vec xv_prev = typename T::CMapState(x_prev_).template tail<N>();
      const typename T::Vec raw = A_prev * xv_prev + B_prev * a_prev - typename T::CMapState(x).template tail<N>();
      typename T::MapVec dv(d_v_);
      if constexpr (E == DisturbanceEstimator::kFiltered) dv += variant_->tde_beta * (raw - dv);
      else dv = raw;
      for (int j = 0; j < N; ++j) d[j] = d_v_[j];
    }
  }
}

template <int N>
template <DisturbanceEstimator E>
REPETITA_FW_COLD void DisturbanceEstimate<N>::predict(std::uint32_t joints, const TableStep<N>& before,
                                                        const float (&acted)[N], float sigma_s,
                                                        float (&x)[kStates]) const {
  using T = EigenTypes<N>;
  const typename T::CMapState base(E == DisturbanceEstimator::kObserver ? x_hat_ : x_prev_);
  const typename T::Vec v_pred = typename T::CMapMat(before.A_lower) * base.template tail<N>() +
                                 typename T::CMapMat(before.B_lower) * typename T::CMapVec(acted) -
                                 typename T::CMapVec(d_v_);
  for (int j = 0; j < N; ++j) {
    if ((joints & (1u << j)) == 0u) continue;
    x[j] = base(j) + sigma_s * base(N + j);
    x[N + j] = v_pred(j);
  }
}

}  // namespace repetita::fw
