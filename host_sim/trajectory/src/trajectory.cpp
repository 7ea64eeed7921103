#include "repetita/trajectory/trajectory.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_spline.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace repetita::trajectory {

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

[[noreturn]] void fail(const std::string& file, const std::string& key, const std::string& expected,
                       const std::string& got) {
  throw config::ConfigError(file + ": " + key + ": expected " + expected + ", got " + got);
}

template <int N>
Vec<N> vector_or(const config::Fields& f, const char* key, const Vec<N>& dflt) {
  if (!f.has(key)) return dflt;
  const std::vector<double> v = f.numbers(key, static_cast<std::size_t>(N));
  return Eigen::Map<const Vec<N>>(v.data());
}

std::string joint_name(int j) { return "joint " + std::to_string(j + 1); }

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split_commas(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  for (const char c : line) {
    if (c == ',') {
      out.push_back(trim(cell));
      cell.clear();
    } else {
      cell += c;
    }
  }
  out.push_back(trim(cell));
  return out;
}

// A sample file: header "t_s,q1_rad,...,qN_rad", then one row per sample covering one
// period with both ends (t = 0 and t = period_s); blank lines and '#' comments skipped.
template <int N>
PeriodicSpline read_csv(const config::Fields& traj, const std::string& csv, double period_s, double end_tol_rad) {
  const std::string where = traj.file() + ": " + traj.key_path("file") + ": " + csv;
  auto bad = [&](long line, const std::string& expected, const std::string& got) {
    throw config::ConfigError(where + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": expected " + expected +
                              ", got " + got);
  };
  // A regular file of bounded size: a device or a FIFO named here must not hang the tools.
  constexpr std::uintmax_t kMaxBytes = 256u << 20;
  if (const std::string problem = config::input_file_problem(csv, kMaxBytes, "a CSV file"); !problem.empty()) {
    bad(0, "a readable CSV file of at most 256 MiB (relative to the config's directory)", problem);
  }
  std::ifstream in(csv);
  if (!in) bad(0, "a readable CSV file (relative to the config's directory)", "a file that cannot be opened");

  std::vector<std::string> columns{"t_s"};
  for (int j = 0; j < N; ++j) columns.push_back("q" + std::to_string(j + 1) + "_rad");
  std::string header_text;
  for (const auto& c : columns) header_text += (header_text.empty() ? "" : ",") + c;

  std::vector<double> t;
  std::vector<std::vector<double>> q(static_cast<std::size_t>(N));
  std::vector<long> line_of;
  bool have_header = false;
  std::string line;
  long n = 0;
  while (std::getline(in, line)) {
    ++n;
    const std::string s = trim(line);
    if (s.empty() || s[0] == '#') continue;
    const auto cells = split_commas(s);
    if (!have_header) {
      if (cells != columns) bad(n, "the header " + header_text + " (one position column per joint of the robot)", "\"" + s + "\"");
      have_header = true;
      continue;
    }
    if (cells.size() != columns.size()) {
      bad(n, std::to_string(columns.size()) + " columns (" + header_text + ")", std::to_string(cells.size()));
    }
    std::vector<double> v;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const char* b = cells[c].c_str();
      char* e = nullptr;
      errno = 0;
      const double x = std::strtod(b, &e);
      if (cells[c].empty() || *e != '\0' || errno == ERANGE || !std::isfinite(x)) {
        bad(n, "a finite number in column " + columns[c], "\"" + cells[c] + "\"");
      }
      v.push_back(x);
    }
    if (t.empty()) {
      if (std::abs(v[0]) > 1e-9 * period_s) bad(n, "the first sample at t_s = 0", num(v[0]));
      v[0] = 0.0;
    } else if (!(v[0] > t.back())) {
      bad(n, "t_s > " + num(t.back()) + " (the previous row's; strictly increasing)", num(v[0]));
    }
    t.push_back(v[0]);
    for (int j = 0; j < N; ++j) q[static_cast<std::size_t>(j)].push_back(v[static_cast<std::size_t>(j) + 1]);
    line_of.push_back(n);
  }
  if (!have_header) bad(0, "the header " + header_text + " and the samples", "an empty file");
  const auto rows = static_cast<long>(t.size());
  if (rows < PeriodicSpline::kMinKnots + 1) {
    bad(0, "at least " + std::to_string(PeriodicSpline::kMinKnots + 1) +
               " samples (t_s = 0 .. period_s, both ends included)", std::to_string(rows) + " rows");
  }
  const long last = line_of.back();
  if (std::abs(t.back() - period_s) > 1e-9 * period_s) {
    bad(last, "the last sample at t_s = period_s = " + num(period_s) + " (the samples cover one period, both ends included)",
        num(t.back()));
  }
  // The ends must meet: the sample at period_s repeats the one at 0; the spline wraps
  // through the first sample's value.
  for (int j = 0; j < N; ++j) {
    const auto& qj = q[static_cast<std::size_t>(j)];
    const double gap = std::abs(qj.back() - qj.front());
    if (!(gap <= end_tol_rad)) {
      bad(last, columns[static_cast<std::size_t>(j) + 1] + " equal to the first sample's (line " + std::to_string(line_of.front()) +
                    ") within trajectory.end_tolerance_rad = " + num(end_tol_rad) + " rad (the ends must meet)",
          "a gap of " + num(gap) + " rad");
    }
  }
  t.pop_back();
  for (auto& qj : q) qj.pop_back();
  try {
    return PeriodicSpline(std::move(t), std::move(q), period_s);
  } catch (const std::invalid_argument& e) {
    throw config::ConfigError(where + ": expected samples a periodic cubic spline can pass through, got " + e.what());
  }
}

}  // namespace

const char* to_string(Kind k) {
  switch (k) {
    case Kind::kCosine: return "cosine";
    case Kind::kFourier: return "fourier";
    case Kind::kSpline: return "spline";
    case Kind::kCsv: return "csv";
  }
  return "unknown";
}

// ---- the periodic spline ----------------------------------------------------------

struct PeriodicSpline::Gsl {
  std::vector<gsl_spline*> joints;
  Gsl() = default;
  Gsl(const Gsl&) = delete;
  Gsl& operator=(const Gsl&) = delete;
  ~Gsl() {
    for (gsl_spline* s : joints) gsl_spline_free(s);
  }
};

PeriodicSpline::PeriodicSpline(std::vector<double> t_s, std::vector<std::vector<double>> knot_q_rad, double period_s)
    : t_(std::move(t_s)), knot_q_(std::move(knot_q_rad)), period_s_(period_s) {
  const std::size_t n = t_.size();
  if (n < static_cast<std::size_t>(kMinKnots) || !(period_s_ > 0.0) || !std::isfinite(period_s_)) {
    throw std::invalid_argument("PeriodicSpline: at least 3 knots and a period > 0");
  }
  for (std::size_t i = 1; i < n; ++i) {
    if (!(t_[i] > t_[i - 1])) throw std::invalid_argument("PeriodicSpline: knot times must increase strictly");
  }
  if (!(t_.back() < t_.front() + period_s_)) throw std::invalid_argument("PeriodicSpline: knots must lie within one period");
  // GSL's default error handler aborts the process; every call here checks its status
  // instead (nothing may crash on bad input).
  static const bool handler_off = (gsl_set_error_handler_off(), true);
  (void)handler_off;
  // GSL's periodic spline takes the period closed: x_n = x_0 + T with y_n = y_0.
  std::vector<double> x(t_);
  x.push_back(t_.front() + period_s_);
  auto g = std::make_shared<Gsl>();
  for (const auto& qj : knot_q_) {
    if (qj.size() != n) throw std::invalid_argument("PeriodicSpline: one value per knot and joint");
    std::vector<double> y(qj);
    y.push_back(qj.front());
    gsl_spline* s = gsl_spline_alloc(gsl_interp_cspline_periodic, x.size());
    if (s == nullptr) throw std::bad_alloc();
    g->joints.push_back(s);
    if (gsl_spline_init(s, x.data(), y.data(), x.size()) != GSL_SUCCESS) {
      throw std::invalid_argument("PeriodicSpline: gsl_spline_init failed");
    }
  }
  gsl_ = std::move(g);
}

namespace {

double spline_at(const gsl_spline* s, int deriv, double x) {
  double y = 0.0;
  // The _e forms return an error code instead of calling GSL's (aborting) error handler;
  // x is within [x_0, x_0 + T] by construction.
  int rc = GSL_SUCCESS;
  switch (deriv) {
    case 0: rc = gsl_spline_eval_e(s, x, nullptr, &y); break;
    case 1: rc = gsl_spline_eval_deriv_e(s, x, nullptr, &y); break;
    default: rc = gsl_spline_eval_deriv2_e(s, x, nullptr, &y); break;
  }
  return rc == GSL_SUCCESS ? y : std::nan("");
}

}  // namespace

double PeriodicSpline::eval(int joint, int deriv, double t_s) const {
  double u = std::fmod(t_s - t_.front(), period_s_);
  if (u < 0.0) u += period_s_;
  const double x = std::min(t_.front() + u, t_.front() + period_s_);
  return spline_at(gsl_->joints[static_cast<std::size_t>(joint)], deriv, x);
}

double PeriodicSpline::eval_wrap_end(int joint, int deriv) const {
  // GSL evaluates x = x_max with the last piece.
  return spline_at(gsl_->joints[static_cast<std::size_t>(joint)], deriv, t_.front() + period_s_);
}

// ---- sampling ---------------------------------------------------------------------

namespace {

// Swevers et al. 1997: q = q0 + sum a_l/(w l) sin(w l t) - b_l/(w l) cos(w l t);
// qd = sum a_l cos(w l t) + b_l sin(w l t); qdd = sum w l (-a_l sin(w l t) + b_l cos(w l t)).
double fourier_at(const FourierSeries& f, int j, int deriv, double t_s) {
  const auto& a = f.a_radps[static_cast<std::size_t>(j)];
  const auto& b = f.b_radps[static_cast<std::size_t>(j)];
  double out = deriv == 0 ? f.q0_rad[static_cast<std::size_t>(j)] : 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double wl = f.omega_f_radps * static_cast<double>(i + 1);
    const double s = std::sin(wl * t_s), c = std::cos(wl * t_s);
    if (deriv == 0) {
      out += (a[i] * s - b[i] * c) / wl;
    } else if (deriv == 1) {
      out += a[i] * c + b[i] * s;
    } else {
      out += wl * (-a[i] * s + b[i] * c);
    }
  }
  return out;
}

template <int N>
Vec<N> non_cosine(const Trajectory<N>& tr, int deriv, double t_s) {
  Vec<N> out;
  for (int j = 0; j < N; ++j) {
    out(j) = tr.kind == Kind::kFourier ? fourier_at(tr.fourier, j, deriv, t_s) : tr.spline.eval(j, deriv, t_s);
  }
  return out;
}

}  // namespace

template <int N>
Vec<N> Trajectory<N>::q(double t_s) const {
  if (kind != Kind::kCosine) return non_cosine(*this, 0, t_s);
  Vec<N> out;
  for (int j = 0; j < N; ++j) out(j) = offset_rad(j) + amplitude_rad(j) * std::cos(omega_radps(j) * t_s + phase_rad(j));
  return out;
}

template <int N>
Vec<N> Trajectory<N>::qd(double t_s) const {
  if (kind != Kind::kCosine) return non_cosine(*this, 1, t_s);
  Vec<N> out;
  for (int j = 0; j < N; ++j) out(j) = -amplitude_rad(j) * omega_radps(j) * std::sin(omega_radps(j) * t_s + phase_rad(j));
  return out;
}

template <int N>
Vec<N> Trajectory<N>::qdd(double t_s) const {
  if (kind != Kind::kCosine) return non_cosine(*this, 2, t_s);
  Vec<N> out;
  for (int j = 0; j < N; ++j) {
    out(j) = -amplitude_rad(j) * omega_radps(j) * omega_radps(j) * std::cos(omega_radps(j) * t_s + phase_rad(j));
  }
  return out;
}

template <int N>
void Trajectory<N>::sample(double t_s, Vec<N>& q_out, Vec<N>& qd_out, Vec<N>& qdd_out) const {
  if (kind != Kind::kCosine) {
    q_out = q(t_s);
    qd_out = qd(t_s);
    qdd_out = qdd(t_s);
    return;
  }
  for (int j = 0; j < N; ++j) {  // the expressions of q, qd, qdd above
    const double arg = omega_radps(j) * t_s + phase_rad(j);
    const double c = std::cos(arg);
    q_out(j) = offset_rad(j) + amplitude_rad(j) * c;
    qd_out(j) = -amplitude_rad(j) * omega_radps(j) * std::sin(arg);
    qdd_out(j) = -amplitude_rad(j) * omega_radps(j) * omega_radps(j) * c;
  }
}

template <int N>
typename Trajectory<N>::Wrap Trajectory<N>::wrap(int deriv) const {
  Wrap w;
  if (kind == Kind::kSpline || kind == Kind::kCsv) {
    w.t_s = spline.knot_t_s().front();
    for (int j = 0; j < N; ++j) {
      w.before(j) = spline.eval_wrap_end(j, deriv);
      w.after(j) = spline.eval(j, deriv, w.t_s);
    }
    return w;
  }
  const auto at = [&](double t) { return deriv == 0 ? q(t) : deriv == 1 ? qd(t) : qdd(t); };
  w.before = at(period_s);
  w.after = at(0.0);
  return w;
}

// ---- reading ----------------------------------------------------------------------

template <int N>
Trajectory<N> read(const config::Fields& top) {
  Trajectory<N> out;
  const config::Fields traj = top.table("trajectory");
  const std::string kind = traj.has("kind") ? traj.one_of("kind", {"cosine", "fourier", "spline", "csv"}) : "cosine";
  if (!traj.has("kind")) {
    // Another kind's key without `kind`: the missing key is kind, not that one.
    const std::vector<std::pair<const char*, const char*>> owned{
        {"omega_f_radps", "fourier"}, {"q0_rad", "fourier"}, {"a_radps", "fourier"}, {"b_radps", "fourier"},
        {"waypoint", "spline"},       {"file", "csv"},       {"end_tolerance_rad", "csv"}};
    for (const auto& [key, owner] : owned) {
      if (traj.has(key)) {
        traj.fail("kind", std::string("kind = \"") + owner + "\" for " + traj.key_path(key) + " (no kind is a cosine)",
                  "nothing (missing key)");
      }
    }
  }
  const std::vector<std::string> common{"kind", "period_s", "max_feedforward_share"};
  auto only = [&](std::vector<std::string> own) {
    own.insert(own.begin(), common.begin(), common.end());
    traj.only(own);
  };
  out.period_s = traj.positive("period_s");
  if (traj.has("max_feedforward_share")) {
    out.max_feedforward_share = traj.number("max_feedforward_share");
    if (!(out.max_feedforward_share > 0.0 && out.max_feedforward_share <= 1.0)) {
      traj.fail("max_feedforward_share", "a share of v_max_v in (0, 1]", num(out.max_feedforward_share));
    }
  }

  if (kind == "cosine") {
    only({"offset_rad", "amplitude_rad", "omega_radps", "phase_rad"});
    const Trajectory<N> paper;
    out.offset_rad = vector_or<N>(traj, "offset_rad", paper.offset_rad);
    out.amplitude_rad = vector_or<N>(traj, "amplitude_rad", paper.amplitude_rad);
    out.omega_radps = vector_or<N>(traj, "omega_radps", paper.omega_radps);
    out.phase_rad = vector_or<N>(traj, "phase_rad", paper.phase_rad);
    return out;
  }

  if (kind == "fourier") {
    only({"omega_f_radps", "q0_rad", "a_radps", "b_radps"});
    out.kind = Kind::kFourier;
    FourierSeries& f = out.fourier;
    // Default: the fundamental is the period itself.
    f.omega_f_radps = traj.has("omega_f_radps") ? traj.positive("omega_f_radps") : 2.0 * kPi / out.period_s;
    f.q0_rad = traj.numbers("q0_rad", N);
    f.a_radps = traj.number_rows("a_radps", N);
    f.b_radps = traj.number_rows("b_radps", N);
    for (int j = 0; j < N; ++j) {
      const auto na = f.a_radps[static_cast<std::size_t>(j)].size();
      const auto nb = f.b_radps[static_cast<std::size_t>(j)].size();
      if (na != nb) {
        traj.fail("b_radps", "row " + std::to_string(j) + " of " + std::to_string(na) + " numbers (as many harmonics as a_radps)",
                  std::to_string(nb));
      }
    }
    return out;
  }

  std::vector<double> t;
  std::vector<std::vector<double>> q(static_cast<std::size_t>(N));
  if (kind == "spline") {
    only({"waypoint"});
    out.kind = Kind::kSpline;
    const auto wps = traj.array_of_tables("waypoint");
    if (wps.size() < static_cast<std::size_t>(PeriodicSpline::kMinKnots)) {
      traj.fail("waypoint", "at least " + std::to_string(PeriodicSpline::kMinKnots) + " waypoints ([[trajectory.waypoint]]) for a periodic cubic spline",
                std::to_string(wps.size()));
    }
    for (std::size_t i = 0; i < wps.size(); ++i) {
      const config::Fields& w = wps[i];
      w.only({"t_s", "q_rad"});
      const double ti = w.number("t_s");
      if (!(ti >= 0.0 && ti < out.period_s)) w.fail("t_s", "a time in [0, period_s = " + num(out.period_s) + ") s", num(ti));
      if (!t.empty() && !(ti > t.back())) {
        w.fail("t_s", "a time > the previous waypoint's " + num(t.back()) + " s (strictly increasing)", num(ti));
      }
      t.push_back(ti);
      const auto qi = w.numbers("q_rad", N);
      for (int j = 0; j < N; ++j) q[static_cast<std::size_t>(j)].push_back(qi[static_cast<std::size_t>(j)]);
    }
    try {
      out.spline = PeriodicSpline(std::move(t), std::move(q), out.period_s);
    } catch (const std::invalid_argument& e) {
      traj.fail("waypoint", "waypoints a periodic cubic spline can pass through", e.what());
    }
    return out;
  }

  // csv
  only({"file", "end_tolerance_rad"});
  out.kind = Kind::kCsv;
  out.csv_file = config::path_next_to(traj.file(), traj.string("file"));
  const double tol = traj.has("end_tolerance_rad") ? traj.positive("end_tolerance_rad") : 1e-6;
  out.spline = read_csv<N>(traj, out.csv_file, out.period_s, tol);
  return out;
}

template <int N>
void validate(const Trajectory<N>& tr, double sigma_s, const std::string& file) {
  if (!(tr.period_s > 0.0) || !std::isfinite(tr.period_s)) {
    fail(file, "trajectory.period_s", "a number > 0", num(tr.period_s));
  }

  // Period a whole number of sampling periods (docs/design.md §2.4), within 1e-9 relative.
  const double steps = tr.period_s / sigma_s;
  const double n = std::round(steps);
  if (n < 2.0 || std::abs(steps - n) > 1e-9 * n) {
    fail(file, "trajectory.period_s",
         "a whole number (>= 2) of sigma_s = " + num(sigma_s) + " s", num(tr.period_s) + " s = " + num(steps) + " steps");
  }
  if (n > 10'000'000.0) fail(file, "trajectory.period_s", "at most 1e7 steps of sigma_s", num(n) + " steps");

  if (tr.kind == Kind::kFourier) {
    // The series repeats every 2 pi / omega_f: period_s must hold a whole number of those.
    const double cycles = tr.fourier.omega_f_radps * tr.period_s / (2.0 * kPi);
    const double c = std::round(cycles);
    if (!std::isfinite(cycles) || c < 1.0 || std::abs(cycles - c) > 1e-9 * c) {
      fail(file, "trajectory.omega_f_radps",
           "omega_f * period_s / (2 pi) a whole number >= 1 (default omega_f = 2 pi / period_s = " + num(2.0 * kPi / tr.period_s) + " rad/s)",
           num(tr.fourier.omega_f_radps) + " rad/s (" + num(cycles) + " cycles per period)");
    }
    return;
  }
  if (tr.kind != Kind::kCosine) {
    if (tr.spline.empty() || std::abs(tr.spline.period_s() - tr.period_s) > 1e-12 * tr.period_s) {
      fail(file, "trajectory.period_s", "the period the spline was built with", num(tr.period_s) + " s");
    }
    return;
  }

  // The trajectory must repeat with period_s: omega_j T / (2 pi) whole (any omega if
  // the amplitude is 0).
  for (int j = 0; j < N; ++j) {
    if (tr.amplitude_rad(j) == 0.0) continue;
    const double cycles = tr.omega_radps(j) * tr.period_s / (2.0 * kPi);
    const double c = std::round(cycles);
    if (!std::isfinite(cycles) || std::abs(cycles - c) > 1e-9 * std::max(1.0, std::abs(c))) {
      fail(file, "trajectory.omega_radps",
           "omega[" + std::to_string(j) + "] * period_s / (2 pi) a whole number (the trajectory must repeat every period_s)",
           num(tr.omega_radps(j)) + " rad/s (" + num(cycles) + " cycles per period)");
    }
  }
}

template <int N>
int n_steps(const Trajectory<N>& tr, double sigma_s) { return static_cast<int>(std::llround(tr.period_s / sigma_s)); }

// ---- feasibility ------------------------------------------------------------------

template <int N>
FeasibilityCheck<N>::FeasibilityCheck() : joints_(static_cast<std::size_t>(N)) {}

template <int N>
void FeasibilityCheck<N>::add(int k, double t, const Vec<N>& q, const Vec<N>& qd, const Vec<N>& qdd) {
  for (int j = 0; j < N; ++j) {
    JointReport& r = joints_[static_cast<std::size_t>(j)];
    // NaN compares false: a non-finite sample is caught as an excess below.
    if (k == 0 || q(j) < r.q_min_rad || std::isnan(q(j))) r.q_min_rad = q(j), r.q_min_t_s = t;
    if (k == 0 || q(j) > r.q_max_rad || std::isnan(q(j))) r.q_max_rad = q(j), r.q_max_t_s = t;
    if (std::abs(qd(j)) > r.qd_max_abs_radps || std::isnan(qd(j))) r.qd_max_abs_radps = std::abs(qd(j)), r.qd_max_t_s = t;
    r.qdd_max_abs_radps2 = std::max(r.qdd_max_abs_radps2, std::abs(qdd(j)));
    const auto uj = static_cast<std::size_t>(j);
    scale_q_[uj] = std::max(scale_q_[uj], std::abs(q(j)));
    scale_qd_[uj] = std::max(scale_qd_[uj], std::abs(qd(j)));
    scale_qdd_[uj] = std::max(scale_qdd_[uj], std::abs(qdd(j)));
  }
}

template <int N>
FeasibilityReport check_feasibility(const Trajectory<N>& tr, double sigma_s,
                                    const std::array<model::JointLimits, N>& limits, const std::string& file) {
  FeasibilityCheck<N> check;
  const int n = n_steps(tr, sigma_s);
  for (int k = 0; k < n; ++k) {
    const double t = k * sigma_s;  // as the generator samples
    check.add(k, t, tr.q(t), tr.qd(t), tr.qdd(t));
  }
  return check.report(tr, limits, file);
}

template <int N>
FeasibilityReport FeasibilityCheck<N>::report(const Trajectory<N>& tr, const std::array<model::JointLimits, N>& limits,
                                              const std::string& file) const {
  FeasibilityReport rep;
  rep.joints = joints_;
  const std::array<double, N>& scale_q = scale_q_;
  const std::array<double, N>& scale_qd = scale_qd_;
  const std::array<double, N>& scale_qdd = scale_qdd_;
  const std::string head = file + ": trajectory: expected ";
  const std::array<typename Trajectory<N>::Wrap, 3> wrap{tr.wrap(0), tr.wrap(1), tr.wrap(2)};
  const char* names[3] = {"q_d", "qd_d", "qdd_d"};
  const char* units[3] = {"rad", "rad/s", "rad/s^2"};
  for (int j = 0; j < N; ++j) {
    const auto uj = static_cast<std::size_t>(j);
    JointReport& r = rep.joints[uj];
    const model::JointLimits& lim = limits[uj];
    const std::string on = " on " + joint_name(j);
    if (!(r.q_min_rad >= lim.q_min_rad)) {
      rep.failures.push_back(head + "q_d >= q_min_rad = " + num(lim.q_min_rad) + " rad (robot file)" + on + ", got " +
                             num(r.q_min_rad) + " rad at t = " + num(r.q_min_t_s) + " s (the lowest step)");
    }
    if (!(r.q_max_rad <= lim.q_max_rad)) {
      rep.failures.push_back(head + "q_d <= q_max_rad = " + num(lim.q_max_rad) + " rad (robot file)" + on + ", got " +
                             num(r.q_max_rad) + " rad at t = " + num(r.q_max_t_s) + " s (the highest step)");
    }
    if (!(r.qd_max_abs_radps <= lim.qd_max_radps)) {
      rep.failures.push_back(head + "|qd_d| <= qd_max_radps = " + num(lim.qd_max_radps) + " rad/s (robot file)" + on + ", got " +
                             num(r.qd_max_abs_radps) + " rad/s at t = " + num(r.qd_max_t_s) + " s (the fastest step)");
    }
    const std::array<double, 3> scale{scale_q[uj], scale_qd[uj], scale_qdd[uj]};
    for (int d = 0; d < 3; ++d) {
      const typename Trajectory<N>::Wrap& w = wrap[static_cast<std::size_t>(d)];
      const double jump = std::abs(w.before(j) - w.after(j));
      r.wrap_jump[static_cast<std::size_t>(d)] = jump;
      const double tol = kWrapTol * std::max(1.0, scale[static_cast<std::size_t>(d)]);
      if (!(jump <= tol)) {
        rep.failures.push_back(head + names[d] + " continuous at the wrap (a jump <= " + num(tol) + " " + units[d] + ")" + on +
                               ", got a jump of " + num(jump) + " " + units[d] + " at t = " + num(w.t_s) + " s (period_s = " +
                               num(tr.period_s) + " s)");
      }
    }
  }
  return rep;
}

#define REPETITA_TRAJECTORY_INSTANTIATE(n)                                                         \
  template struct Trajectory<n>;                                                                   \
  template Trajectory<n> read<n>(const config::Fields&);                                           \
  template void validate<n>(const Trajectory<n>&, double, const std::string&);                     \
  template int n_steps<n>(const Trajectory<n>&, double);                                           \
  template FeasibilityReport check_feasibility<n>(const Trajectory<n>&, double,                    \
                                                  const std::array<model::JointLimits, n>&, const std::string&); \
  template class FeasibilityCheck<n>;
REPETITA_HOST_JOINT_COUNTS(REPETITA_TRAJECTORY_INSTANTIATE)
#undef REPETITA_TRAJECTORY_INSTANTIATE

}  // namespace repetita::trajectory
