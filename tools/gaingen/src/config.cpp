#include "repetita/gaingen/config.hpp"

#include "repetita/can/protocol.hpp"
#include "repetita/model/chain.hpp"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

namespace repetita::gaingen {

namespace {

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

template <int N>
[[noreturn]] void fail(const ControllerConfig<N>& cfg, const std::string& key, const std::string& expected,
                       const std::string& got) {
  throw ConfigError(cfg.file + ": " + key + ": expected " + expected + ", got " + got);
}

// The weights' eigenvalues, for validation only: one dynamic-size solver serves Q and R
// of every joint count (fixed-size ones would each compile separately).
Eigen::VectorXd symmetric_eigenvalues(const Eigen::MatrixXd& m) {
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(m, Eigen::EigenvaluesOnly).eigenvalues();
}

// A square matrix given either as `<key>_diag = [n numbers]` or `<key> = [[n] x n]`.
template <int n>
Eigen::Matrix<double, n, n> read_weight(const config::Fields& f, const toml::table& t, const std::string& key) {
  const std::string diag_key = key + "_diag";
  const bool has_full = f.has(key);
  const bool has_diag = f.has(diag_key);
  if (has_full == has_diag) {
    f.fail(key, "exactly one of " + f.key_path(key) + " (" + std::to_string(n) + "x" + std::to_string(n) +
                    ") or " + f.key_path(diag_key) + " (" + std::to_string(n) + " numbers)",
           has_full ? "both" : "neither (missing key)");
  }
  Eigen::Matrix<double, n, n> m = Eigen::Matrix<double, n, n>::Zero();
  if (has_diag) {
    const auto d = f.numbers(diag_key, static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) m(i, i) = d[static_cast<std::size_t>(i)];
    return m;
  }
  const std::string expected = "an array of " + std::to_string(n) + " rows of " + std::to_string(n) + " numbers";
  const toml::array* rows = t.get(key)->as_array();
  if (rows == nullptr || rows->size() != static_cast<std::size_t>(n)) {
    f.fail(key, expected, config::describe(*t.get(key)));
  }
  for (int i = 0; i < n; ++i) {
    const toml::array* row = rows->get(static_cast<std::size_t>(i))->as_array();
    if (row == nullptr || row->size() != static_cast<std::size_t>(n)) {
      f.fail(key, expected, config::describe(*rows->get(static_cast<std::size_t>(i))) + " at row " + std::to_string(i));
    }
    for (int j = 0; j < n; ++j) {
      const toml::node& e = *row->get(static_cast<std::size_t>(j));
      double v = 0.0;
      if (auto x = e.value_exact<int64_t>()) {
        v = static_cast<double>(*x);
      } else if (auto y = e.value_exact<double>()) {
        v = *y;
      } else {
        f.fail(key, expected, config::describe(e) + " at [" + std::to_string(i) + "][" + std::to_string(j) + "]");
      }
      if (!std::isfinite(v)) f.fail(key, expected + " (finite)", num(v));
      m(i, j) = v;
    }
  }
  return m;
}

// Which key a weight came from, for messages.
std::string weight_key(const std::string& table_key) { return "lqr." + table_key; }

}  // namespace

const char* to_string(fw::DisturbanceEstimator e) {
  switch (e) {
    case fw::DisturbanceEstimator::kPaper: return "paper";
    case fw::DisturbanceEstimator::kFiltered: return "filtered";
    case fw::DisturbanceEstimator::kObserver: return "observer";
  }
  return "unknown";
}

const char* to_string(fw::CurrentLag c) {
  switch (c) {
    case fw::CurrentLag::kNone: return "none";
    case fw::CurrentLag::kModel: return "model";
    case fw::CurrentLag::kMeasured: return "measured";
  }
  return "unknown";
}

const char* to_string(BusKind b) { return b == BusKind::kFd ? "fd" : "classic"; }

unsigned long long bus_tick_ns(BusKind b, int joints) {
  if (b == BusKind::kFd) return can::fd_tick_ns_worst_case(joints);
  return 1000ull * can::tick_bits_worst_case(joints);  // 1 bit = 1000 ns at 1 Mbit/s
}

const char* to_string(Riccati r) { return r == Riccati::kPaperForward ? "paper-forward" : "periodic"; }

template <int N>
int ControllerConfig<N>::n_steps() const { return static_cast<int>(std::llround(trajectory.period_s / sigma_s)); }

template <int N>
ControllerConfig<N> load_controller_config(const std::string& path) {
  const toml::table root = config::parse_file(path);
  ControllerConfig<N> cfg;
  cfg.file = path;
  cfg.name = std::filesystem::path(path).stem().string();

  const config::Fields top(root, path);
  top.only({"nominal", "trajectory", "sigma_s", "v_max_v", "lqr", "table", "estimator", "bus"});

  const config::Fields nominal = top.table("nominal");
  nominal.only({"robot", "scale"});
  cfg.robot_file = nominal.existing_file("robot", "robot file");
  // A scale this far from 1 is no model of the robot (1e200 overflowed V_d to NaN).
  cfg.nominal_scale = nominal.in_range("scale", 1e-3, 1e3);

  cfg.trajectory = trajectory::read<N>(top);

  cfg.sigma_s = top.positive("sigma_s");
  cfg.v_max_v = top.positive("v_max_v");

  const config::Fields lqr = top.table("lqr");
  lqr.only({"riccati", "Q", "Q_diag", "R", "R_diag", "periodicity_tol", "max_periods"});
  cfg.riccati = lqr.one_of("riccati", {"paper-forward", "periodic"}) == "paper-forward" ? Riccati::kPaperForward
                                                                                       : Riccati::kPeriodic;
  const toml::table& lqr_table = *root.get("lqr")->as_table();
  cfg.Q = read_weight<2 * N>(lqr, lqr_table, "Q");
  cfg.R = read_weight<N>(lqr, lqr_table, "R");
  cfg.periodicity_tol = lqr.has("periodicity_tol") ? lqr.positive("periodicity_tol") : 1e-9;
  if (lqr.has("max_periods")) {
    const long long m = lqr.integer("max_periods");
    if (m < 2 || m > 100000) lqr.fail("max_periods", "an integer in [2, 100000]", std::to_string(m));
    cfg.max_periods = static_cast<int>(m);
  }

  const config::Fields table = top.table("table");
  table.only({"stride", "interpolation"});
  const long long stride = table.integer("stride");
  if (stride < 1 || stride > 1000000) table.fail("stride", "an integer >= 1", std::to_string(stride));
  cfg.stride = static_cast<int>(stride);
  cfg.interpolation =
      table.one_of("interpolation", {"linear", "hold"}) == "linear" ? fw::Interpolation::kLinear : fw::Interpolation::kHold;

  if (top.has("estimator")) {
    const config::Fields est = top.table("estimator");
    est.only({"tde", "tde_bandwidth_hz", "observer_bandwidth_hz", "current_lag", "actuation_delay_steps"});
    EstimatorConfig& e = cfg.estimator;
    const std::string tde = est.one_of("tde", {"paper", "filtered", "observer"});
    e.tde = tde == "paper" ? fw::DisturbanceEstimator::kPaper : tde == "filtered" ? fw::DisturbanceEstimator::kFiltered : fw::DisturbanceEstimator::kObserver;
    // Each constant belongs to one variant: given for another, it is a mistake.
    const auto only_for = [&](const char* key, fw::DisturbanceEstimator owner, double* dst) {
      if (e.tde == owner) {
        *dst = est.positive(key);
      } else if (est.has(key)) {
        est.fail(key, std::string("no value unless tde = \"") + to_string(owner) + "\"", "a value");
      }
    };
    only_for("tde_bandwidth_hz", fw::DisturbanceEstimator::kFiltered, &e.tde_bandwidth_hz);
    only_for("observer_bandwidth_hz", fw::DisturbanceEstimator::kObserver, &e.observer_bandwidth_hz);
    const std::string c = est.one_of("current_lag", {"none", "model", "measured"});
    e.current_lag = c == "none" ? fw::CurrentLag::kNone : c == "model" ? fw::CurrentLag::kModel : fw::CurrentLag::kMeasured;
    const long long d = est.integer("actuation_delay_steps");
    if (d != 0 && d != 1) est.fail("actuation_delay_steps", "0 or 1", std::to_string(d));
    e.actuation_delay_steps = static_cast<int>(d);
  }

  if (top.has("bus")) {
    const config::Fields bus = top.table("bus");
    bus.only({"kind"});
    cfg.bus = bus.one_of("kind", {"classic", "fd"}) == "fd" ? BusKind::kFd : BusKind::kClassic;
  }

  validate(cfg);  // before the robot: cheaper checks first, each naming its key
  cfg.nominal = model::load_robot<N>(cfg.robot_file).nominal(cfg.nominal_scale);
  // The table's voltage limit is the controller's clamp (eq. 18); it may not exceed what
  // the drives can apply (the motors' v_max_V, when the robot file gives it).
  for (int j = 0; j < N; ++j) {
    const double drive_v = cfg.nominal.motors[static_cast<std::size_t>(j)].v_max_V;
    if (cfg.v_max_v > drive_v) {
      fail(cfg, "v_max_v", "a limit <= the drive's v_max_V = " + num(drive_v) + " V of joint " + std::to_string(j + 1) +
                               " (" + cfg.robot_file + ")", num(cfg.v_max_v));
    }
  }
  return cfg;
}

template <int N>
void validate(const ControllerConfig<N>& cfg) {
  if (!(cfg.sigma_s > 0.0) || !std::isfinite(cfg.sigma_s)) fail(cfg, "sigma_s", "a number > 0", num(cfg.sigma_s));
  if (!(cfg.v_max_v > 0.0) || !std::isfinite(cfg.v_max_v)) fail(cfg, "v_max_v", "a number > 0", num(cfg.v_max_v));
  trajectory::validate(cfg.trajectory, cfg.sigma_s, cfg.file);

  // Q symmetric positive semi-definite, R symmetric positive definite.
  auto sym_check = [&](const auto& m, const std::string& key) {
    const double scale = std::max(1.0, m.cwiseAbs().maxCoeff());
    if ((m - m.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale) {
      fail(cfg, key, "a symmetric matrix", "an asymmetric one (max |M - M^T| = " +
                                               num((m - m.transpose()).cwiseAbs().maxCoeff()) + ")");
    }
  };
  sym_check(cfg.Q, weight_key("Q"));
  sym_check(cfg.R, weight_key("R"));
  const Eigen::VectorXd q_eig = symmetric_eigenvalues(cfg.Q);
  {
    const double lo = q_eig.minCoeff();
    const double hi = std::max(1.0, q_eig.cwiseAbs().maxCoeff());
    if (lo < -1e-12 * hi) fail(cfg, weight_key("Q"), "a positive semi-definite matrix", "min eigenvalue " + num(lo));
  }
  // A design worth running: Q penalises some state (Q = 0 is no feedback at all), and
  // the weights stay where the Riccati recursion and the float32 gains are meaningful
  // (the paper: Q = 1e8 I, R = 10 I, a ratio of 1e7).
  const double q_max = q_eig.maxCoeff();
  if (!(q_max > 0.0)) fail(cfg, weight_key("Q"), "a weight that penalises some state", "Q = 0");
  if (!(q_max <= 1e15)) fail(cfg, weight_key("Q"), "eigenvalues <= 1e15", "max eigenvalue " + num(q_max));
  {
    const Eigen::VectorXd r_eig = symmetric_eigenvalues(cfg.R);
    const double lo = r_eig.minCoeff();
    if (!(lo > 0.0)) fail(cfg, weight_key("R"), "a positive definite matrix", "min eigenvalue " + num(lo));
    if (!(lo >= 1e-9) || !(r_eig.maxCoeff() <= 1e12))
      fail(cfg, weight_key("R"), "eigenvalues in [1e-9, 1e12]",
           "[" + num(lo) + ", " + num(r_eig.maxCoeff()) + "]");
    if (!(q_max / lo <= 1e14))
      fail(cfg, weight_key("Q"), "max eig(Q) / min eig(R) <= 1e14 (the paper: 1e7)", num(q_max / lo));
  }
  if (!(cfg.periodicity_tol > 0.0)) fail(cfg, "lqr.periodicity_tol", "a number > 0", num(cfg.periodicity_tol));
  if (cfg.max_periods < 2) fail(cfg, "lqr.max_periods", "an integer >= 2", std::to_string(cfg.max_periods));

  const int n_steps = cfg.n_steps();
  if (cfg.stride < 1 || n_steps % cfg.stride != 0) {
    fail(cfg, "table.stride", "a divisor of n_steps = " + std::to_string(n_steps), std::to_string(cfg.stride));
  }
  if (!(cfg.nominal_scale >= 1e-3 && cfg.nominal_scale <= 1e3))
    fail(cfg, "nominal.scale", "a number in [0.001, 1000]", num(cfg.nominal_scale));

  // The bus must carry one tick's frames within the tick (issue 15): a classic bus stops
  // at 4 joints at 1 kHz, the PUMA's 6 need FD.
  {
    const double tick_us = static_cast<double>(bus_tick_ns(cfg.bus, N)) / 1000.0;
    const double limit_us = cfg.sigma_s * 1e6;
    if (!(tick_us <= limit_us)) {
      const BusKind other = cfg.bus == BusKind::kFd ? BusKind::kClassic : BusKind::kFd;
      const double other_us = static_cast<double>(bus_tick_ns(other, N)) / 1000.0;
      fail(cfg, "bus.kind",
           "a bus whose worst-case tick fits the sampling period (limit " + num(limit_us) + " us = 100 % of sigma_s)",
           std::string("\"") + to_string(cfg.bus) + "\": " + std::to_string(N) + " joints need " + num(tick_us) +
               " us per tick = " + num(100.0 * tick_us / limit_us) + " % (" + to_string(other) + ": " +
               num(other_us) + " us = " + num(100.0 * other_us / limit_us) + " %)");
    }
  }

  // Discrete poles must stay inside the unit circle and be representable: below Nyquist.
  const EstimatorConfig& e = cfg.estimator;
  const double nyquist_hz = 0.5 / cfg.sigma_s;
  if (e.tde == fw::DisturbanceEstimator::kFiltered && !(e.tde_bandwidth_hz > 0.0 && e.tde_bandwidth_hz < nyquist_hz)) {
    fail(cfg, "estimator.tde_bandwidth_hz", "a number in (0, " + num(nyquist_hz) + ") Hz", num(e.tde_bandwidth_hz));
  }
  if (e.tde == fw::DisturbanceEstimator::kObserver && !(e.observer_bandwidth_hz > 0.0 && e.observer_bandwidth_hz < nyquist_hz)) {
    fail(cfg, "estimator.observer_bandwidth_hz", "a number in (0, " + num(nyquist_hz) + ") Hz", num(e.observer_bandwidth_hz));
  }
  if (e.actuation_delay_steps != 0 && e.actuation_delay_steps != 1) {
    fail(cfg, "estimator.actuation_delay_steps", "0 or 1", std::to_string(e.actuation_delay_steps));
  }
}

template <int N>
std::string canonical_text(const ControllerConfig<N>& cfg) {
  std::ostringstream os;
  auto hx = [&os](double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%a ", v);
    os << buf;
  };
  auto mat = [&](const auto& m) {
    for (int i = 0; i < m.rows(); ++i)
      for (int j = 0; j < m.cols(); ++j) hx(m(i, j));
    os << '\n';
  };
  os << "repetita-gaingen config v1\n";
  os << "riccati " << to_string(cfg.riccati) << '\n';
  os << "scale ";
  hx(cfg.nominal_scale);
  os << "\nrobot g ";
  const model::RobotParams<N>& p = cfg.nominal;
  hx(p.g_mps2);
  os << '\n';
  for (int i = 0; i < N; ++i) {
    const auto& dh = p.dh[static_cast<std::size_t>(i)];
    const auto& l = p.links[static_cast<std::size_t>(i)];
    const auto& m = p.motors[static_cast<std::size_t>(i)];
    os << "dh ";
    hx(dh.d_m), hx(dh.a_m), hx(dh.alpha_rad);
    os << "\nlink ";
    hx(l.mass_kg);
    mat(l.com_m.transpose());
    mat(l.inertia_kgm2);
    os << "motor ";
    hx(m.K_b), hx(m.K_m), hx(m.J_m), hx(m.B_m), hx(m.r), hx(m.R_a), hx(m.L_a);
    os << '\n';
    // A URDF link has no DH row: its frames are what place it (DH links, the paper
    // arm's among them, are fully given by the row above).
    const model::ChainLink& c = p.chain->description().links[static_cast<std::size_t>(i)];
    if (!c.dh) {
      os << "frames ";
      mat(c.joint_origin.matrix());
      mat(c.axis.transpose());
      mat(c.tip.matrix());
    }
  }
  const Trajectory<N>& t = cfg.trajectory;
  os << "trajectory ";
  if (t.kind != trajectory::Kind::kCosine) os << trajectory::to_string(t.kind) << ' ';  // cosine: as before kinds existed
  hx(t.period_s);
  switch (t.kind) {
    case trajectory::Kind::kCosine:
      mat(t.offset_rad.transpose());
      mat(t.amplitude_rad.transpose());
      mat(t.omega_radps.transpose());
      mat(t.phase_rad.transpose());
      break;
    case trajectory::Kind::kFourier:
      hx(t.fourier.omega_f_radps);
      os << '\n';
      for (std::size_t j = 0; j < t.fourier.q0_rad.size(); ++j) {
        os << "joint ";
        hx(t.fourier.q0_rad[j]);
        os << "a ";
        for (double v : t.fourier.a_radps[j]) hx(v);
        os << "b ";
        for (double v : t.fourier.b_radps[j]) hx(v);
        os << '\n';
      }
      break;
    case trajectory::Kind::kSpline:
    case trajectory::Kind::kCsv:  // the samples, not the file name, determine the table
      os << "\nknots ";
      for (double v : t.spline.knot_t_s()) hx(v);
      os << '\n';
      for (const auto& qj : t.spline.knot_q_rad()) {
        os << "joint ";
        for (double v : qj) hx(v);
        os << '\n';
      }
      break;
  }
  os << "sigma ";
  hx(cfg.sigma_s);
  os << "v_max ";
  hx(cfg.v_max_v);
  os << "\nQ ";
  mat(cfg.Q);
  os << "R ";
  mat(cfg.R);
  os << "tol ";
  hx(cfg.periodicity_tol);
  os << "max_periods " << cfg.max_periods << "\nstride " << cfg.stride << " interpolation "
     << static_cast<unsigned>(cfg.interpolation) << '\n';
  const EstimatorConfig& e = cfg.estimator;
  os << "estimator " << to_string(e.tde) << ' ';
  hx(e.tde_bandwidth_hz);
  hx(e.observer_bandwidth_hz);
  os << to_string(e.current_lag) << " delay " << e.actuation_delay_steps << '\n';
  return os.str();
}

int controller_joint_count(const std::string& path) {
  const toml::table root = config::parse_file(path);
  const config::Fields top(root, path);
  const config::Fields nominal = top.table("nominal");
  return model::robot_joint_count(nominal.existing_file("robot", "robot file"));
}

#define REPETITA_CONFIG_INSTANTIATE(n)                                           \
  template struct ControllerConfig<n>;                                          \
  template ControllerConfig<n> load_controller_config<n>(const std::string&);   \
  template void validate<n>(const ControllerConfig<n>&);                        \
  template std::string canonical_text<n>(const ControllerConfig<n>&);
REPETITA_HOST_JOINT_COUNTS(REPETITA_CONFIG_INSTANTIATE)
#undef REPETITA_CONFIG_INSTANTIATE

}  // namespace repetita::gaingen
