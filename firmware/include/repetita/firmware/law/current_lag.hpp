// Components of the tick for a real drive (docs/derivation.md §11):
// - CurrentLagInversion: the armature current does not follow the voltage at once
//   (L_a/R_a); the command inverts the nominal lag over one period,
//   V = V* + c (V* - V_eff), V_eff = R_a i + K_b/r qd, with i measured by the drive or
//   from the nominal circuit i' = a i + (1 - a) (V - K_b/r qd) / R_a (V held).
// - the one-step prediction for a late drive is a step of the law itself
//   (Controller::predict_late_drive): it is stateless, its inputs come from InputHistory.
#pragma once

#include "repetita/firmware/table.hpp"
#include "repetita/hal/status.hpp"

namespace repetita::fw {

template <int N>
class CurrentLagInversion {
 public:
  void configure(const LawVariant<N>& v) { variant_ = &v; }

  // The drives held 0 V until now: the modelled current starts at its 0 V value.
  void start(const float (&qd)[N]);

  // The armature current now: measured, or the nominal circuit advanced over [k-1, k]
  // with the voltage that acted; 0 without inversion.
  template <CurrentLag L>
  void current_now(const hal::EncoderSample<N>& m, const float (&V_acted)[N], const float (&qd)[N],
                   float (&i)[N]);

  // The nominal circuit over one period with V held.
  float advance(int j, float i, float V, float qd) const;
  // V_eff = R_a i + K_b/r qd: the voltage the current-free model sees.
  float effective_voltage(int j, float i, float qd) const;
  // V = V* + c (V* - V_eff); and back, the V* that a clamped V realises.
  float inverted(int j, float V_star, float V_eff) const;
  float realised(int j, float V, float V_eff) const;

  template <class F>
  void visit_loop_state(F&& f) {
    if (variant_ && variant_->current_lag == static_cast<std::uint32_t>(CurrentLag::kModel)) f(i_hat_, N);
  }

 private:
  const LawVariant<N>* variant_ = nullptr;
  float i_hat_[N] = {};  // kModel: estimated armature current
};

}  // namespace repetita::fw
