// The generator's stability check of the complete sampled loop (issue 8, item 3).
//
// At each stored step k of the period the loop is frozen: the plant is the NOMINAL
// model linearised about q_d(k) (M, N of eqs. 3-4) with the armature current as a
// state, true L_a = scale * nominal L_a (scale 0: the current-free plant of the paper),
// held for one period (exact zero-order hold), behind the configured actuation delay;
// the controller is the firmware's own tick() on this table. The loop is affine in its
// state (plant error, current deviation, pending command, every value tick() carries
// over), so its one-period map Phi_k is found exactly by probing tick() with unit
// perturbations (the voltage limit lifted: the check is of the linear loop). The loop
// is called stable at that inductance when max_k rho(Phi_k) < 1.
#pragma once

#include "repetita/gaingen/generate.hpp"

#include <algorithm>
#include <cstddef>
#include <functional>
#include <vector>

namespace repetita::gaingen {

template <int N>
std::vector<LoopStability> check_loop_stability(const GeneratedTable<N>& table, const ControllerConfig<N>& cfg,
                                                const std::vector<double>& inductance_scales);

// The same with the full-resolution steps it visits (k = 0, every, 2 every, ... below
// n_steps, every = loop_check_every(header)) from `detail_at(k)` instead of table.full, for a
// table generated without `full` (Diagnose::kLoopCheck).
template <int N>
std::vector<LoopStability> check_loop_stability(const GeneratedTable<N>& table, const ControllerConfig<N>& cfg,
                                                const std::vector<double>& inductance_scales,
                                                const std::function<const StepDetail<N>&(std::size_t k)>& detail_at);

// rho(m), the largest eigenvalue modulus. One dynamic-size solver serves every joint
// count and every caller (the diagnostics, the loop check), so it compiles once.
double spectral_radius(const Eigen::MatrixXd& m);

// The spacing of the steps the check visits: at most 100 stored steps, evenly spread
// over the period (every 200 ms of the paper's 20 s period).
template <int N>
std::size_t loop_check_every(const TableHeader<N>& h) {
  constexpr std::uint32_t kCheckPoints = 100u;
  return h.stride * std::max(1u, h.n_stored / kCheckPoints);
}

}  // namespace repetita::gaingen
