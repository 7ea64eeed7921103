#include "repetita/gaingen/stability.hpp"

#include "repetita/firmware/controller.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <unsupported/Eigen/MatrixFunctions>

#include <algorithm>
#include <future>
#include <utility>
#include <stdexcept>

namespace repetita::gaingen {

namespace {

using MatX = Eigen::MatrixXd;
using VecX = Eigen::VectorXd;
template <int N>
using Controller = fw::Controller<N>;
template <int N>
using State = typename Controller<N>::State;

// The plant over one period, z = [e, ed, u~] (u~ = V_d - V_eff, V_eff = R_a i + K_b qd/r
// the voltage the current-free model sees): z' = Ad z + Bd u, u = V_d - V applied.
// Dynamic sizes (3N x 3N, 3N x N): the matrix exponential and the products are in a
// diagnostic, not in a table, and one dynamic instance compiles for every N in a
// fraction of the time fixed 24 x 24 exponentials take.
struct DiscretePlant {
  MatX Ad;
  MatX Bd;
};

template <int N>
DiscretePlant discretise(const StepDetail<N>& s, const model::RobotParams<N>& nominal, double scale, double sigma) {
  const Mat<N> Minv = inverse_of_M(s.Mh);
  // Continuous: e' = ed; ed' = -Minv N ed + Minv u~; and, with the current a state,
  // u~' = (u - u~) / tau + (K_b/r) ed' (from L_a di/dt = V - V_eff).
  MatX F = MatX::Zero(4 * N, 4 * N);
  F.block(0, N, N, N) = Mat<N>::Identity();
  F.block(N, N, N, N) = -Minv * s.Nh;
  F.block(N, 2 * N, N, N) = Minv;
  DiscretePlant p;
  if (scale > 0.0) {
    Mat<N> Kbr = Mat<N>::Zero(), inv_tau = Mat<N>::Zero();
    for (int j = 0; j < N; ++j) {
      const model::Motor& m = nominal.motors[static_cast<std::size_t>(j)];
      Kbr(j, j) = m.K_b / m.r;
      inv_tau(j, j) = m.R_a / (scale * m.L_a);
    }
    F.block(2 * N, N, N, N) = Kbr * F.block(N, N, N, N);
    F.block(2 * N, 2 * N, N, N) = Kbr * Minv - inv_tau;
    F.block(2 * N, 3 * N, N, N) = inv_tau;
    const MatX E = (F * sigma).exp();
    p.Ad = E.block(0, 0, 3 * N, 3 * N);
    p.Bd = E.block(0, 3 * N, 3 * N, N);
  } else {
    // No current state: u~ is the input itself, held over the period.
    MatX G = MatX::Zero(3 * N, 3 * N);
    G.block(0, 0, 2 * N, 2 * N) = F.block(0, 0, 2 * N, 2 * N);
    G.block(0, 2 * N, 2 * N, N) = F.block(0, 2 * N, 2 * N, N);
    const MatX E = (G * sigma).exp();
    p.Ad = MatX::Zero(3 * N, 3 * N);
    p.Ad.block(0, 0, 2 * N, 2 * N) = E.block(0, 0, 2 * N, 2 * N);
    p.Bd = MatX::Zero(3 * N, N);
    p.Bd.block(0, 0, 2 * N, N) = E.block(0, 2 * N, 2 * N, N);
    p.Bd.block(2 * N, 0, N, N) = Mat<N>::Identity();
  }
  return p;
}

// The controller's carried values that are state of its variant, as one vector: the
// components name them (Controller::State::visit_loop_state), not this check.
template <int N>
int loop_state_size(State<N>& st) {
  int n = 0;
  st.visit_loop_state([&](float*, int count) { n += count; });
  return n;
}
template <int N>
void load(State<N>& st, const VecX& v, int at) {
  st.visit_loop_state([&](float* values, int count) {
    for (int i = 0; i < count; ++i) values[i] = static_cast<float>(v(at + i));
    at += count;
  });
}
template <int N>
void store(State<N>& st, VecX& v, int at) {
  st.visit_loop_state([&](float* values, int count) {
    for (int i = 0; i < count; ++i) v(at + i) = static_cast<double>(values[i]);
    at += count;
  });
}

}  // namespace

double spectral_radius(const Eigen::MatrixXd& m) {
  return Eigen::EigenSolver<Eigen::MatrixXd>(m, false).eigenvalues().cwiseAbs().maxCoeff();
}

template <int N>
std::vector<LoopStability> check_loop_stability(const GeneratedTable<N>& table, const ControllerConfig<N>& cfg,
                                                const std::vector<double>& inductance_scales) {
  return check_loop_stability<N>(table, cfg, inductance_scales,
                                 [&](std::size_t k) -> const StepDetail<N>& { return table.full[k]; });
}

template <int N>
std::vector<LoopStability> check_loop_stability(const GeneratedTable<N>& table, const ControllerConfig<N>& cfg,
                                                const std::vector<double>& inductance_scales,
                                                const std::function<const StepDetail<N>&(std::size_t k)>& detail_at) {
  const LawVariant<N>& est = table.header.law;
  const bool delay = est.actuation_delay_steps == 1u;
  TableHeader<N> unlimited = table.header;
  unlimited.v_max_v = 1e30f;  // the linear loop: no clamp
  const GainTable<N> view{&unlimited, table.steps.data(), table.name.c_str(), table.view().increments};
  fw::Settings settings;
  settings.check_deadline = false;
  const std::uint32_t n = table.header.n_steps;
  // The loop changes slowly along the trajectory: check at most 100 stored steps
  // (loop_check_every). Each point costs ~40 ticks and an eigenvalue problem.
  const auto every = static_cast<std::uint32_t>(loop_check_every(table.header));
  std::vector<std::pair<double, std::uint32_t>> points;  // (inductance scale, k)
  for (double scale : inductance_scales)
    for (std::uint32_t k = 0; k < n; k += every) points.emplace_back(scale, k);

  // The spectral radius of the loop over one period at each point, points [begin, end)
  // on one controller (each thread its own: tick() changes its state).
  std::vector<double> rho(points.size(), 0.0);
  const auto check_points = [&](std::size_t begin, std::size_t end) {
    Controller<N> ctl;
    if (ctl.init(view, settings) != fw::TableError::kOk) throw std::runtime_error(table.name + ": stability check: table rejected");
    State<N> probe = ctl.state();
    const int plant_dim = 3 * N + (delay ? N : 0);  // [e, ed, u~] and, for a late drive, the pending u
    const int dim = plant_dim + loop_state_size<N>(probe);
    for (std::size_t p = begin; p < end; ++p) {
      const double scale = points[p].first;
      const std::uint32_t k = points[p].second;
      const StepDetail<N>& detail = detail_at(k);
      const DiscretePlant plant = discretise(detail, cfg.nominal, scale, cfg.sigma_s);
      TableStep<N> now;
      fw::table_values_at(view, k, now);
      TableStep<N> command_phase = now;
      if (delay) fw::table_values_at(view, (k + 1u) % n, command_phase);
      ctl.reset(k);
      State<N> base = ctl.state();  // configured for the table's variant
      base.started = true;
      base.last_timestamp_ns = 1u;  // the model of step k-1 is the table's at phase k-1
      // One period of the loop from state s.
      const auto step = [&](const VecX& s) {
        State<N> st = base;
        load<N>(st, s, plant_dim);
        ctl.reset(k);
        ctl.set_state(st);
        fw::Measurement<N> m{};
        for (int j = 0; j < N; ++j) {
          m.q_rad[j] = static_cast<float>(static_cast<double>(now.q_d_rad[j]) - s(j));
          m.qd_radps[j] = static_cast<float>(static_cast<double>(now.qd_d_radps[j]) - s(N + j));
          const double V_eff = static_cast<double>(now.V_d_v[j]) - s(2 * N + j);
          m.i_a[j] = static_cast<float>((V_eff - static_cast<double>(est.K_b_over_r[j]) * m.qd_radps[j]) /
                                        static_cast<double>(est.R_a_ohm[j]));
        }
        m.has_current = true;
        m.timestamp_ns = 2u;
        const fw::Command<N> c = ctl.tick(m, table.header.sigma_s);
        if (c.faults != 0u) throw std::runtime_error(table.name + ": stability check: tick() faulted while probing");
        Vec<N> u_new;
        for (int j = 0; j < N; ++j) u_new(j) = static_cast<double>(command_phase.V_d_v[j]) - static_cast<double>(c.V_v[j]);
        const Vec<N> applied = delay ? Vec<N>(s.template segment<N>(3 * N)) : u_new;
        VecX next = VecX::Zero(dim);
        next.head(3 * N) = plant.Ad * s.head(3 * N) + plant.Bd * applied;
        if (delay) next.template segment<N>(3 * N) = u_new;
        State<N> after = ctl.state();
        store<N>(after, next, plant_dim);
        return next;
      };

      const VecX zero = VecX::Zero(dim);
      const VecX f0 = step(zero);
      MatX phi(dim, dim);
      for (int i = 0; i < dim; ++i) {
        VecX e = zero;
        e(i) = 1.0;  // the map is affine: a unit probe is exact up to float32 rounding
        phi.col(i) = step(e) - f0;
      }
      rho[p] = spectral_radius(phi);
    }
  };
  // Two threads when there is enough to share (the CLI's check: 100 points); the verdict
  // is reduced in point order below, as one loop would.
  const std::size_t half = points.size() >= 16 ? points.size() / 2 : points.size();
  std::future<void> rest;
  if (half < points.size()) rest = std::async(std::launch::async, check_points, half, points.size());
  check_points(0, half);
  if (rest.valid()) rest.get();

  std::vector<LoopStability> out;
  std::size_t p = 0;
  for (double scale : inductance_scales) {
    LoopStability r;
    r.inductance_scale = scale;
    for (std::uint32_t k = 0; k < n; k += every, ++p) {
      if (rho[p] > r.max_spectral_radius) {
        r.max_spectral_radius = rho[p];
        r.worst_t_s = detail_at(k).t_s;
      }
    }
    out.push_back(r);
  }
  return out;
}

#define REPETITA_STABILITY_INSTANTIATE(n)                                                                  \
  template std::vector<LoopStability> check_loop_stability<n>(const GeneratedTable<n>&, const ControllerConfig<n>&, \
                                                              const std::vector<double>&);                  \
  template std::vector<LoopStability> check_loop_stability<n>(                                              \
      const GeneratedTable<n>&, const ControllerConfig<n>&, const std::vector<double>&,                     \
      const std::function<const StepDetail<n>&(std::size_t)>&);
REPETITA_HOST_JOINT_COUNTS(REPETITA_STABILITY_INSTANTIATE)
#undef REPETITA_STABILITY_INSTANTIATE

}  // namespace repetita::gaingen
