// The gain-table generator: from a controller configuration to the float32 table the
// firmware reads (repetita::fw::TableHeader<N> + TableStep<N>[]), in double precision, with
// the full-resolution double data and the diagnostics kept for other tools (the SIL
// runner builds its tables in memory through generate()).
#pragma once

#include "repetita/firmware/table.hpp"
#include "repetita/gaingen/config.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace repetita::gaingen {

// Everything at one step k of the period (t = k sigma), full resolution, double.
template <int N>
struct StepDetail {
  // Members uninitialised but t_s (as an Eigen matrix is): generate() writes every field,
  // and a vector of 20 000 is not zero-filled first (value-initialisation would be).
  StepDetail() {}
  double t_s = 0.0;
  Vec<N> q_d, qd_d, qdd_d;  // desired trajectory, analytic
  Mat<N> Mh, Nh;            // nominal M(q_d), N(q_d, qd_d), eqs. (3)-(4)
  Vec<N> V_d_v;             // eq. (10), nominal terms: Mh qdd_d + Nh qd_d + Wh
  StateMat<N> A;                 // A_k = I + sigma A(k sigma), eq. (16)
  InputMat<N> B;                // B_k = sigma B(k sigma)
  GainMat<N> K;                // DLQ gain K_k, eq. (34)
  StateMat<N> P;                 // the Riccati p K_k was computed from (see RiccatiResult::P)
};

// The frozen-time check of the complete sampled loop at one true inductance
// (stability.hpp): max over up to 100 stored steps k spread over the period of rho(Phi_k), Phi_k the one-period map
// of plant (L_a modelled) + controller + estimator + delay.
struct LoopStability {
  double inductance_scale = 0.0;  // true L_a / nominal L_a; 0 = inductance neglected
  double max_spectral_radius = 0.0;
  double worst_t_s = 0.0;         // where the maximum is
};

template <int N>
struct Diagnostics {
  std::string riccati;                    // "paper-forward" | "periodic"
  int periods_iterated = 0;               // periods the recursion ran until periodic
  double periodicity_residual = 0.0;      // see RiccatiResult::residual; < periodicity_tol
  double p_periodicity_residual = 0.0;    // the same rule on the Riccati p
  double periodicity_tol = 0.0;
  double max_step_spectral_radius = 0.0;  // max_k rho(A_k - B_k K_k)
  // rho(Phi), Phi = prod_{k=N-1..0} (A_k - B_k K_k), computed with rescaling; its log10
  // is kept as well because rho itself can underflow a double.
  double monodromy_spectral_radius = 0.0;
  double monodromy_log10_spectral_radius = 0.0;
  // Stored (float32) table, interpolated back to every step, against the double
  // full-resolution values: max_k ||K~_k - K_k||_F / max_k ||K_k||_F, and for V_d the
  // max absolute error [V] and that over max_k |V_d,k|_inf.
  double max_rel_interp_error = 0.0;
  double max_interp_error_V_d_v = 0.0;
  double max_rel_interp_error_V_d = 0.0;
  double max_abs_V_d_v = 0.0;             // max over k, joints of |V_d|
  std::vector<LoopStability> loop;        // per true inductance, see LoopStability
  // Feasibility of the trajectory (checked before the table is made): per joint its
  // range, speed, wrap continuity, and the peak |V_d| as a share of v_max_v.
  std::vector<trajectory::JointReport> trajectory_joints;
  std::array<model::JointLimits, N> joint_limits{};  // the robot file's (infinite: none)
  std::vector<double> max_abs_V_d_joint_v;  // per joint
  double max_feedforward_share = 0.0;     // the configured bound on max |V_d| / v_max_v
  double generation_s = 0.0;              // wall time of generate()
};

template <int N>
struct GeneratedTable {
  std::string name;                    // config.name, e.g. "paper-95"
  double sigma_s = 0.0;                // the configured sampling period, in double (the
                                       // header stores it rounded to float32)
  TableHeader<N> header{};                // as stored, CRC and hash filled in
  std::vector<TableStep<N>> steps;        // header.n_stored entries, step i = k = i*stride
  std::vector<StepDetail<N>> full;        // N entries, k = 0..N-1
  Trajectory<N> trajectory;               // config.trajectory: full[k].q_d = trajectory.q(k sigma)
  Diagnostics<N> diag;
  std::string canonical_config;        // canonical_text(config); CRC32 = header.config_hash

  std::size_t bytes() const { return sizeof(TableHeader<N>) + steps.size() * sizeof(TableStep<N>); }
  // The view for the firmware; for arms that store them (fw::stores_increments), with the
  // increments of `steps` (recomputed here, so that they follow any edit of the steps).
  GainTable<N> view() const {
    if constexpr (!fw::stores_increments(N)) {
      return {&header, steps.data(), name.c_str()};
    } else {
      increments.resize(steps.size());
      for (std::size_t i = 0; i < steps.size(); ++i)
        fw::table_increment(steps.data(), static_cast<std::uint32_t>(steps.size()), static_cast<std::uint32_t>(i),
                            increments[i]);
      return {&header, steps.data(), name.c_str(), increments.data()};
    }
  }
  mutable std::vector<TableStep<N>> increments;  // view()'s
};

// Mh^-1 of eq. (15). M = R_a K_m^-1 (r D + J_m r^-1) (eq. 3) is symmetric positive
// definite when every joint has the same R_a r / K_m (the paper arm: Cholesky, as its
// tables were always built); with different gears or motors (the PUMA) it is a
// row-scaled SPD matrix, not symmetric: LU with partial pivoting.
template <int N>
inline Mat<N> inverse_of_M(const Mat<N>& M) {
  if (M == M.transpose()) return M.llt().solve(Mat<N>::Identity());
  return M.partialPivLu().solve(Mat<N>::Identity());
}

// Every failed feasibility check of one trajectory (generate()), one line each, each
// naming the file, the joint, the time and the quantity. what() is the first line and
// how many more there are; the CLI prints every line.
class FeasibilityError : public ConfigError {
 public:
  explicit FeasibilityError(std::vector<std::string> lines);
  const std::vector<std::string>& lines() const { return lines_; }

 private:
  std::vector<std::string> lines_;
};

// Builds the table. Throws ConfigError on bad input, FeasibilityError (a ConfigError)
// when the trajectory leaves the robot file's joint limits, is not continuous at the
// wrap, or needs |V_d| > trajectory.max_feedforward_share v_max_v (eq. 10, nominal
// model) at some t and joint, all checked before the Riccati recursion; and (key
// "lqr.max_periods") a recursion that does not become periodic within max_periods.
// `check_inductance_scales`: the true L_a / nominal L_a at which the loop-stability
// check runs (stability.hpp; 0 = inductance neglected).
// `diagnose`: kFull fills every Diagnostics field; kTableOnly (a run that only needs the
// table and the full-resolution steps, e.g. the SIL) leaves the diagnostics-only ones
// at their defaults: max_step_spectral_radius, monodromy_*, *interp_error* and loop (check_inductance_scales is then ignored). The table is the same either way.
// kLoopCheck (repetita-gaingen without --report or --dump-csv: its warning reads the loop
// check): the table and `loop` at check_inductance_scales only, and `full` left EMPTY: the
// recursion then runs on compact per-step blocks (a third of the memory). The table is
// the same in all three.
enum class Diagnose { kFull, kTableOnly, kLoopCheck };
template <int N>
GeneratedTable<N> generate(const ControllerConfig<N>& cfg,
                        const std::vector<double>& check_inductance_scales = {0.0, 0.5, 1.0, 2.0},
                        Diagnose diagnose = Diagnose::kFull);

// The loop check at one true-inductance scale, or nullptr when it did not run there.
template <int N>
const LoopStability* find_loop_check(const Diagnostics<N>& d, double inductance_scale);

// The float32 step stored for full-resolution step k (no interpolation).
template <int N>
TableStep<N> to_table_step(const StepDetail<N>& s, double sigma_s);

// The firmware's reading rule, in double: step k (0 <= k < N) from the stored steps,
// index i = k / stride, fraction f = (k % stride) / stride, linear between stored i and
// (i + 1) mod n_stored (the period wraps); kHold returns stored i.
template <int N>
TableStep<N> interpolate(const TableHeader<N>& h, const TableStep<N>* steps, int k);

// The CRC32 the header carries over the stored steps.
template <int N>
std::uint32_t data_crc32(const std::vector<TableStep<N>>& steps);

}  // namespace repetita::gaingen
