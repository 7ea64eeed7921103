#include "repetita/gaingen/generate.hpp"

#include "repetita/firmware/crc32.hpp"
#include "repetita/gaingen/riccati.hpp"
#include "repetita/gaingen/stability.hpp"

#include "periods.hpp"

#include <Eigen/Cholesky>
#include <zlib.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <optional>

namespace repetita::gaingen {

namespace {

std::string num(double v, const char* fmt = "%.6g") {
  char buf[40];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

template <int R, int C>
void put(float* dst, const Eigen::Matrix<double, R, C>& m) {  // row-major float32
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < C; ++j) dst[i * C + j] = static_cast<float>(m(i, j));
}

// Fields of a TableStep as one flat float array (the struct is unpadded float32).
template <int N>
constexpr int kFloats = fw::table_step_floats(N);
template <int N>
const float* flat(const TableStep<N>& s) {
  static_assert(sizeof(TableStep<N>) == kFloats<N> * sizeof(float), "TableStep must be unpadded float32");
  return reinterpret_cast<const float*>(&s);
}
template <int N>
float* flat(TableStep<N>& s) { return reinterpret_cast<float*>(&s); }

// Observer gains [l_e, l_v, l_w] for one joint (docs/derivation.md §11.3): the model
// e' = e + sigma ed, ed' = a_v ed + w, w' = w, position measured, correction form
// x^ = x^- + l (y - C x^-). The estimation error then evolves by (A - l C A), whose three
// poles Ackermann's formula puts at z0 = exp(-2 pi f sigma): l = phi(A) O^-1 [0 0 1]^T,
// phi(z) = (z - z0)^3, O = [CA; CA^2; CA^3].
Eigen::Vector3d observer_gain(double a_v, double sigma, double bandwidth_hz) {
  Eigen::Matrix3d A;
  A << 1.0, sigma, 0.0, 0.0, a_v, 1.0, 0.0, 0.0, 1.0;
  const Eigen::RowVector3d C(1.0, 0.0, 0.0);
  Eigen::Matrix3d O;
  O.row(0) = C * A;
  O.row(1) = C * A * A;
  O.row(2) = C * A * A * A;
  const double z0 = std::exp(-2.0 * 3.14159265358979323846 * bandwidth_hz * sigma);
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d phi = (A - z0 * I) * (A - z0 * I) * (A - z0 * I);
  return phi * O.inverse() * Eigen::Vector3d(0.0, 0.0, 1.0);
}

// The header's law-variant block: the configured variant and its constants, from the
// NOMINAL model (the controller knows nothing else).
// a_v_mean[j]: the mean over the period of A_k(N + j, N + j), the velocity's own decay per
// step (the observer's model).
template <int N>
LawVariant<N> law_variant(const ControllerConfig<N>& cfg, const std::array<double, N>& a_v_mean) {
  const EstimatorConfig& e = cfg.estimator;
  const double sigma = cfg.sigma_s;
  LawVariant<N> p{};
  p.disturbance = static_cast<std::uint32_t>(e.tde);
  p.current_lag = static_cast<std::uint32_t>(e.current_lag);
  p.actuation_delay_steps = static_cast<std::uint32_t>(e.actuation_delay_steps);
  p.tde_beta = e.tde == fw::DisturbanceEstimator::kFiltered
                   ? static_cast<float>(1.0 - std::exp(-2.0 * 3.14159265358979323846 * e.tde_bandwidth_hz * sigma))
                   : 1.f;
  for (int j = 0; j < N; ++j) {
    const model::Motor& m = cfg.nominal.motors[static_cast<std::size_t>(j)];
    if (e.tde == fw::DisturbanceEstimator::kObserver) {
      const Eigen::Vector3d l = observer_gain(a_v_mean[static_cast<std::size_t>(j)], sigma, e.observer_bandwidth_hz);
      for (int i = 0; i < 3; ++i) p.observer_gain[j][i] = static_cast<float>(l(i));
    }
    if (e.current_lag != fw::CurrentLag::kNone) {
      if (!(m.L_a > 0.0)) {
        throw ConfigError(cfg.file + ": estimator.current_lag: expected a nominal robot with L_a > 0 on every motor, got L_a = " +
                          num(m.L_a) + " H on motor " + std::to_string(j + 1));
      }
      const double tau = m.L_a / m.R_a;
      const double a = std::exp(-sigma / tau);
      const double c = tau / sigma * (1.0 - a);  // mean of the current's step response over one period
      p.lag_decay[j] = static_cast<float>(a);
      p.lag_inversion_gain[j] = static_cast<float>(c / (1.0 - c));
    }
    p.R_a_ohm[j] = static_cast<float>(m.R_a);
    p.K_b_over_r[j] = static_cast<float>(m.K_b / m.r);
  }
  return p;
}

// what() of a FeasibilityError: its first line, and how many more follow.
std::string feasibility_what(const std::vector<std::string>& lines) {
  if (lines.empty()) return "trajectory: infeasible";
  return lines.size() == 1 ? lines.front()
                           : lines.front() + " (and " + std::to_string(lines.size() - 1) + " more feasibility failures)";
}

}  // namespace

FeasibilityError::FeasibilityError(std::vector<std::string> lines)
    : ConfigError(feasibility_what(lines)), lines_(std::move(lines)) {}

template <int N>
const LoopStability* find_loop_check(const Diagnostics<N>& d, double inductance_scale) {
  for (const LoopStability& l : d.loop)
    if (l.inductance_scale == inductance_scale) return &l;
  return nullptr;
}

template <int N>
TableStep<N> to_table_step(const StepDetail<N>& s, double sigma_s) {
  TableStep<N> t{};
    put<N, 1>(t.q_d_rad, s.q_d);
  put<N, 1>(t.qd_d_radps, s.qd_d);
  put<N, 2 * N>(t.K, s.K);
  put<N, 1>(t.V_d_v, s.V_d_v);
  put<N, N>(t.pinvB_lower, Mat<N>(s.Mh / sigma_s));                // (25): pinv(B_k) = [0, Mh/sigma]
  put<N, N>(t.A_lower, Mat<N>(s.A.template bottomRightCorner<N, N>()));     // (16)
  put<N, N>(t.B_lower, Mat<N>(s.B.template bottomRows<N>()));               // (16)
  return t;
}

template <int N>
TableStep<N> interpolate(const TableHeader<N>& h, const TableStep<N>* steps, int k) {
  const int stride = static_cast<int>(h.stride);
  const int n_stored = static_cast<int>(h.n_stored);
  const int i = k / stride;
  const int r = k % stride;
  if (r == 0 || h.interpolation == static_cast<std::uint32_t>(fw::Interpolation::kHold)) return steps[i];
  const double f = static_cast<double>(r) / static_cast<double>(stride);
  const float* a = flat(steps[i]);
  const float* b = flat(steps[(i + 1) % n_stored]);
  TableStep<N> out{};
  float* o = flat(out);
  for (int j = 0; j < kFloats<N>; ++j) o[j] = static_cast<float>((1.0 - f) * a[j] + f * b[j]);
  return out;
}

template <int N>
std::uint32_t data_crc32(const std::vector<TableStep<N>>& steps) {
  // zlib's CRC-32, the same value as fw::crc32 (which the firmware checks it with at
  // init), table-driven: the bitwise one takes ~2.4 ms for the paper's 216 KB here.
  return static_cast<std::uint32_t>(
      crc32_z(0uL, reinterpret_cast<const Bytef*>(steps.data()), steps.size() * sizeof(TableStep<N>)));
}

namespace {

// Storage of the Riccati recursion (detail::iterate_periods) when the table keeps its
// full-resolution steps: the blocks of A_k, B_k that are not constant read from (the
// structured steps of riccati.hpp, as CompactSteps) and K_k, p written into them.
template <int N>
struct FullSteps {
  std::vector<StepDetail<N>>& full;
  double sigma;
  std::size_t size() const { return full.size(); }
  ErrorSystem<N> system(std::size_t k) const {
    return {sigma, full[k].A.template bottomRightCorner<N, N>(), full[k].B.template bottomRows<N>()};
  }
  StateMat<N> forward(const StateMat<N>& p, std::size_t k, const StateMat<N>& Q, const Mat<N>& R, GainMat<N>* K) const {
    return paper_forward_step<N>(p, system(k), Q, R, K);
  }
  StateMat<N> backward(const StateMat<N>& P, std::size_t k, const StateMat<N>& Q, const Mat<N>& R, GainMat<N>* K) const {
    return backward_step<N>(P, system(k), Q, R, K);
  }
  GainMat<N>& K(std::size_t k) { return full[k].K; }
  StateMat<N>& P(std::size_t k) { return full[k].P; }
};

// The same without them (Diagnose::kLoopCheck): per step only the blocks of A_k and B_k
// that are not constant (eq. 16: A_k = [I, sigma I; 0, A_lower], B_k = [0; B_lower]),
// (riccati.hpp ErrorSystem, which the structured steps take), and K_k, p. About a third of the memory
// of StepDetail, and fresh memory costs its page faults (~1 ms per MB here).
template <int N>
struct CompactSteps {
  std::vector<ErrorSystem<N>> sys;
  std::vector<GainMat<N>> K_k;
  std::vector<StateMat<N>> P_k;
  explicit CompactSteps(std::size_t n) : sys(n), K_k(n), P_k(n) {}
  std::size_t size() const { return sys.size(); }
  StateMat<N> forward(const StateMat<N>& p, std::size_t k, const StateMat<N>& Q, const Mat<N>& R, GainMat<N>* K) const {
    return paper_forward_step<N>(p, sys[k], Q, R, K);
  }
  StateMat<N> backward(const StateMat<N>& P, std::size_t k, const StateMat<N>& Q, const Mat<N>& R, GainMat<N>* K) const {
    return backward_step<N>(P, sys[k], Q, R, K);
  }
  GainMat<N>& K(std::size_t k) { return K_k[k]; }
  StateMat<N>& P(std::size_t k) { return P_k[k]; }
};

}  // namespace

template <int N>
GeneratedTable<N> generate(const ControllerConfig<N>& cfg, const std::vector<double>& check_inductance_scales,
                           Diagnose diagnose) {
  const auto t0 = std::chrono::steady_clock::now();
  validate(cfg);
  const int n = cfg.n_steps();
  const double sigma = cfg.sigma_s;
  const auto un = static_cast<std::size_t>(n);
  const auto stride = static_cast<std::size_t>(cfg.stride);
  const bool keep_full = diagnose != Diagnose::kLoopCheck;

  GeneratedTable<N> out;
  out.name = cfg.name;
  out.sigma_s = cfg.sigma_s;
  out.trajectory = cfg.trajectory;
  TableHeader<N>& h = out.header;
  h.magic = fw::kTableMagic;
  h.format_version = fw::kTableFormatVersion;
  h.joint_count = static_cast<std::uint32_t>(N);
  h.n_steps = static_cast<std::uint32_t>(n);
  h.stride = static_cast<std::uint32_t>(cfg.stride);
  h.n_stored = static_cast<std::uint32_t>(n / cfg.stride);
  h.interpolation = static_cast<std::uint32_t>(cfg.interpolation);
  h.sigma_s = static_cast<float>(sigma);
  h.v_max_v = static_cast<float>(cfg.v_max_v);

  // Without `full`: the Riccati storage, the stored steps (K filled in after the
  // recursion) and the steps the loop check visits.
  std::optional<CompactSteps<N>> compact;
  std::vector<StepDetail<N>> checked;
  const std::size_t check_every = loop_check_every(h);
  if (keep_full) {
    out.full.resize(un);
  } else {
    compact.emplace(un);
    out.steps.reserve(h.n_stored);
    checked.reserve(un / check_every + 1);
  }

  // Linearised error dynamics and feed-forward along q_d, nominal model throughout
  // (docs/design.md §2.10): A(t), B(t) of (15), discretised by (16); V_d of (10).
  std::vector<double> vd_peak(N, 0.0);  // max_k |V_d,j| (inf if not finite)
  std::vector<int> vd_peak_k(N, 0);
  std::vector<double> vd_peak_value(N, 0.0);  // V_d,j at that step
  double max_abs_V_d_v = 0.0;
  std::array<double, N> a_v_sum{};  // sum_k A_k(N + j, N + j), for the observer (law_variant)
  trajectory::FeasibilityCheck<N> feasibility;  // on the samples below (the trajectory library's check)
  StepDetail<N> local;  // without `full`: the step being computed (K and P stay unused: zero)
  local.K.setZero();
  local.P.setZero();
  for (int k = 0; k < n; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    StepDetail<N>& s = keep_full ? out.full[uk] : local;
    s.t_s = k * sigma;
    cfg.trajectory.sample(s.t_s, s.q_d, s.qd_d, s.qdd_d);
    feasibility.add(k, s.t_s, s.q_d, s.qd_d, s.qdd_d);
    const model::VoltageTerms<N> vt = model::voltage_terms(cfg.nominal, s.q_d, s.qd_d);
    s.Mh = vt.M;
    s.Nh = vt.N;
    s.V_d_v = s.Mh * s.qdd_d + s.Nh * s.qd_d + vt.W;
    for (int j = 0; j < N; ++j) {
      double v = std::abs(s.V_d_v(j));
      max_abs_V_d_v = std::max(max_abs_V_d_v, v);
      if (std::isnan(v)) v = std::numeric_limits<double>::infinity();
      const auto uj = static_cast<std::size_t>(j);
      if (v > vd_peak[uj]) {
        vd_peak[uj] = v;
        vd_peak_k[uj] = k;
        vd_peak_value[uj] = s.V_d_v(j);
      }
    }
    const Mat<N> Minv = inverse_of_M(s.Mh);
    s.A.setIdentity();
    s.A.template topRightCorner<N, N>() = sigma * Mat<N>::Identity();
    s.A.template bottomRightCorner<N, N>() = Mat<N>::Identity() - sigma * Minv * s.Nh;
    s.B.setZero();
    s.B.template bottomRows<N>() = sigma * Minv;
    for (int j = 0; j < N; ++j) a_v_sum[static_cast<std::size_t>(j)] += s.A(N + j, N + j);
    if (!keep_full) {
      compact->sys[uk] = {sigma, s.A.template bottomRightCorner<N, N>(), s.B.template bottomRows<N>()};
      if (uk % stride == 0) out.steps.push_back(to_table_step(s, sigma));  // K_k put in after the recursion
      if (uk % check_every == 0) checked.push_back(s);
    }
  }
  // Feasibility before any gain is computed: joint limits and the wrap (trajectory
  // library), then the feed-forward's share of the voltage range, so that feedback
  // keeps the rest (V = V_d + feedback, eq. 18).
  const trajectory::FeasibilityReport feas = feasibility.report(cfg.trajectory, cfg.nominal.limits, cfg.file);
  std::vector<std::string> failures = feas.failures;
  const double share = cfg.trajectory.max_feedforward_share;
  const double vd_bound = share * cfg.v_max_v;
  for (int j = 0; j < N; ++j) {
    const auto uj = static_cast<std::size_t>(j);
    if (!(vd_peak[uj] <= vd_bound)) {
      const double t_s = vd_peak_k[uj] * sigma;  // as StepDetail::t_s
      failures.push_back(cfg.file + ": trajectory.max_feedforward_share: expected |V_d| <= max_feedforward_share x v_max_v = " +
                         num(share) + " x " + num(cfg.v_max_v) + " = " + num(vd_bound) + " V (eq. 10, nominal model) on joint " +
                         std::to_string(j + 1) + ", got V_d = " + num(vd_peak_value[uj]) + " V (" + num(100.0 * vd_peak[uj] / cfg.v_max_v) +
                         " % of v_max_v) at t = " + num(t_s) + " s (the worst step)");
    }
  }
  if (!failures.empty()) throw FeasibilityError(std::move(failures));
  out.diag.trajectory_joints = feas.joints;
  out.diag.joint_limits = cfg.nominal.limits;
  out.diag.max_abs_V_d_joint_v = vd_peak;
  out.diag.max_feedforward_share = share;

  RiccatiResult<N> ric;
  if (keep_full) {
    FullSteps<N> steps{out.full, sigma};
    ric = detail::iterate_periods<N>(steps, cfg.riccati, cfg.Q, cfg.R, cfg.periodicity_tol, cfg.max_periods);
  } else {
    ric = detail::iterate_periods<N>(*compact, cfg.riccati, cfg.Q, cfg.R, cfg.periodicity_tol, cfg.max_periods);
  }
  if (!ric.converged) {
    throw ConfigError(cfg.file + ": lqr.max_periods: expected enough periods for K to become periodic within " +
                      num(cfg.periodicity_tol) + ", got residual " + num(ric.residual) + " (K), " + num(ric.p_residual) + " (p) after " +
                      std::to_string(ric.periods) + " periods");
  }

  // Stored table.
  out.canonical_config = canonical_text(cfg);
  h.config_hash = fw::crc32(out.canonical_config.data(), out.canonical_config.size());
  std::array<double, N> a_v_mean{};
  for (std::size_t j = 0; j < static_cast<std::size_t>(N); ++j) a_v_mean[j] = a_v_sum[j] / static_cast<double>(un);
  h.law = law_variant<N>(cfg, a_v_mean);
  if (keep_full) {
    out.steps.reserve(h.n_stored);
    for (std::size_t k = 0; k < un; k += stride) out.steps.push_back(to_table_step(out.full[k], sigma));
  } else {
    for (std::size_t i = 0; i < out.steps.size(); ++i) put<N, 2 * N>(out.steps[i].K, compact->K_k[i * stride]);
  }
  h.data_crc32 = data_crc32(out.steps);
  // Extreme (but individually valid) inputs can overflow double or float32; the table
  // must hold finite numbers only.
  for (std::size_t i = 0; i < out.steps.size(); ++i) {
    const float* f = flat(out.steps[i]);
    for (int j = 0; j < kFloats<N>; ++j) {
      if (!std::isfinite(f[j])) {
        throw ConfigError(cfg.file + ": nominal: expected a configuration whose table fits float32, got a non-finite value at k = " +
                          std::to_string(i * stride) + " (field " + std::to_string(j) +
                          " of " + std::to_string(kFloats<N>) + "; check nominal.scale, lqr.Q, lqr.R and the trajectory)");
      }
    }
  }

  // Diagnostics: closed-loop stability along the period and the cost of the stride.
  Diagnostics<N>& d = out.diag;
  d.riccati = to_string(cfg.riccati);
  d.periods_iterated = ric.periods;
  d.periodicity_residual = ric.residual;
  d.p_periodicity_residual = ric.p_residual;
  d.periodicity_tol = cfg.periodicity_tol;
  d.max_abs_V_d_v = max_abs_V_d_v;
  if (diagnose == Diagnose::kLoopCheck) {
    d.loop = check_loop_stability<N>(out, cfg, check_inductance_scales,
                                     [&](std::size_t k) -> const StepDetail<N>& { return checked[k / check_every]; });
  }
  if (diagnose != Diagnose::kFull) {
    d.generation_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
  }
  StateMat<N> phi = StateMat<N>::Identity();
  double log10_scale = 0.0;
  double k_err = 0.0, k_max = 0.0, v_err = 0.0;
  for (int k = 0; k < n; ++k) {
    const StepDetail<N>& s = out.full[static_cast<std::size_t>(k)];
    const StateMat<N> acl = s.A - s.B * s.K;
    d.max_step_spectral_radius = std::max(d.max_step_spectral_radius, spectral_radius(acl));
    phi = acl * phi;
    const double m = phi.cwiseAbs().maxCoeff();  // rescale: the product underflows otherwise
    if (m > 0.0) {
      phi /= m;
      log10_scale += std::log10(m);
    }
    const fw::TableStep<N> ip = interpolate(h, out.steps.data(), k);
    GainMat<N> ki;
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < 2 * N; ++j) ki(i, j) = ip.K[i * 2 * N + j];
    k_err = std::max(k_err, (ki - s.K).norm());
    k_max = std::max(k_max, s.K.norm());
    for (int j = 0; j < N; ++j) v_err = std::max(v_err, std::abs(static_cast<double>(ip.V_d_v[j]) - s.V_d_v(j)));
  }
  const double rho_tilde = spectral_radius(phi);
  d.monodromy_log10_spectral_radius = log10_scale + std::log10(rho_tilde);
  d.monodromy_spectral_radius = std::pow(10.0, d.monodromy_log10_spectral_radius);
  d.max_rel_interp_error = k_max > 0.0 ? k_err / k_max : k_err;
  d.max_interp_error_V_d_v = v_err;
  d.max_rel_interp_error_V_d = d.max_abs_V_d_v > 0.0 ? v_err / d.max_abs_V_d_v : v_err;
  d.loop = check_loop_stability(out, cfg, check_inductance_scales);
  d.generation_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

#define REPETITA_GENERATE_INSTANTIATE(n)                                                                 \
  template GeneratedTable<n> generate<n>(const ControllerConfig<n>&, const std::vector<double>&, Diagnose); \
  template const LoopStability* find_loop_check<n>(const Diagnostics<n>&, double);                       \
  template TableStep<n> to_table_step<n>(const StepDetail<n>&, double);                                  \
  template TableStep<n> interpolate<n>(const TableHeader<n>&, const TableStep<n>*, int);                 \
  template std::uint32_t data_crc32<n>(const std::vector<TableStep<n>>&);
REPETITA_HOST_JOINT_COUNTS(REPETITA_GENERATE_INSTANTIATE)
#undef REPETITA_GENERATE_INSTANTIATE

}  // namespace repetita::gaingen
