// CurrentLagInversion (law/current_lag.hpp).
#pragma once

#include "eigen_types.hpp"
#include "repetita/firmware/law/current_lag.hpp"

namespace repetita::fw {

template <int N>
void CurrentLagInversion<N>::start(const float (&qd)[N]) {
  const bool model = variant_->current_lag == static_cast<std::uint32_t>(CurrentLag::kModel);
  for (int j = 0; j < N; ++j) i_hat_[j] = model ? -variant_->K_b_over_r[j] * qd[j] / variant_->R_a_ohm[j] : 0.f;
}

template <int N>
float CurrentLagInversion<N>::advance(int j, float i, float V, float qd) const {
  const float a = variant_->lag_decay[j];
  return a * i + (1.f - a) * (V - variant_->K_b_over_r[j] * qd) / variant_->R_a_ohm[j];
}

template <int N>
template <CurrentLag L>
REPETITA_FW_INLINE void CurrentLagInversion<N>::current_now(const hal::EncoderSample<N>& m, const float (&V_acted)[N],
                                         const float (&qd)[N], float (&i)[N]) {
  for (int j = 0; j < N; ++j) {
    if constexpr (L == CurrentLag::kMeasured) {
      i[j] = m.i_a[j];
    } else if constexpr (L == CurrentLag::kModel) {
      i_hat_[j] = advance(j, i_hat_[j], V_acted[j], qd[j]);
      i[j] = i_hat_[j];
    } else {
      i[j] = 0.f;
    }
  }
}

template <int N>
float CurrentLagInversion<N>::effective_voltage(int j, float i, float qd) const {
  return variant_->R_a_ohm[j] * i + variant_->K_b_over_r[j] * qd;
}

template <int N>
float CurrentLagInversion<N>::inverted(int j, float V_star, float V_eff) const {
  return V_star + variant_->lag_inversion_gain[j] * (V_star - V_eff);
}

template <int N>
float CurrentLagInversion<N>::realised(int j, float V, float V_eff) const {
  const float c = variant_->lag_inversion_gain[j];
  return (V + c * V_eff) / (1.f + c);
}

}  // namespace repetita::fw
