#include "repetita/gaingen/stability.hpp"

#include "repetita/firmware/controller.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <unsupported/Eigen/MatrixFunctions>

#include <algorithm>
#include <stdexcept>

namespace repetita::gaingen {

namespace {

using MatX = Eigen::MatrixXd;
using VecX = Eigen::VectorXd;
using Controller = fw::Controller<kJoints>;
using State = Controller::State;

// The plant over one period, z = [e, ed, u~] (u~ = V_d - V_eff, V_eff = R_a i + K_b qd/r
// the voltage the current-free model sees): z' = Ad z + Bd u, u = V_d - V applied.
struct DiscretePlant {
  Eigen::Matrix<double, 9, 9> Ad;
  Eigen::Matrix<double, 9, 3> Bd;
};

DiscretePlant discretise(const StepDetail& s, const model::RobotParams& nominal, double scale, double sigma) {
  const Mat3 Minv = s.Mh.llt().solve(Mat3::Identity());
  // Continuous: e' = ed; ed' = -Minv N ed + Minv u~; and, with the current a state,
  // u~' = (u - u~) / tau + (K_b/r) ed' (from L_a di/dt = V - V_eff).
  Eigen::Matrix<double, 12, 12> F = Eigen::Matrix<double, 12, 12>::Zero();
  F.block<3, 3>(0, 3) = Mat3::Identity();
  F.block<3, 3>(3, 3) = -Minv * s.Nh;
  F.block<3, 3>(3, 6) = Minv;
  DiscretePlant p;
  if (scale > 0.0) {
    Mat3 Kbr = Mat3::Zero(), inv_tau = Mat3::Zero();
    for (int j = 0; j < 3; ++j) {
      const model::Motor& m = nominal.motors[static_cast<std::size_t>(j)];
      Kbr(j, j) = m.K_b / m.r;
      inv_tau(j, j) = m.R_a / (scale * m.L_a);
    }
    F.block<3, 3>(6, 3) = Kbr * F.block<3, 3>(3, 3);
    F.block<3, 3>(6, 6) = Kbr * Minv - inv_tau;
    F.block<3, 3>(6, 9) = inv_tau;
    const Eigen::Matrix<double, 12, 12> E = (F * sigma).exp();
    p.Ad = E.block<9, 9>(0, 0);
    p.Bd = E.block<9, 3>(0, 9);
  } else {
    // No current state: u~ is the input itself, held over the period.
    Eigen::Matrix<double, 9, 9> G = Eigen::Matrix<double, 9, 9>::Zero();
    G.block<6, 6>(0, 0) = F.block<6, 6>(0, 0);
    G.block<6, 3>(0, 6) = F.block<6, 3>(0, 6);
    const Eigen::Matrix<double, 9, 9> E = (G * sigma).exp();
    p.Ad.setZero();
    p.Ad.block<6, 6>(0, 0) = E.block<6, 6>(0, 0);
    p.Bd.setZero();
    p.Bd.block<6, 3>(0, 0) = E.block<6, 3>(0, 6);
    p.Bd.block<3, 3>(6, 0) = Mat3::Identity();
  }
  return p;
}

// The controller's carried values that are state of its variant, as one vector: the
// components name them (Controller::State::visit_loop_state), not this check.
int loop_state_size(State& st) {
  int n = 0;
  st.visit_loop_state([&](float*, int count) { n += count; });
  return n;
}
void load(State& st, const VecX& v, int at) {
  st.visit_loop_state([&](float* values, int count) {
    for (int i = 0; i < count; ++i) values[i] = static_cast<float>(v(at + i));
    at += count;
  });
}
void store(State& st, VecX& v, int at) {
  st.visit_loop_state([&](float* values, int count) {
    for (int i = 0; i < count; ++i) v(at + i) = static_cast<double>(values[i]);
    at += count;
  });
}

}  // namespace

std::vector<LoopStability> check_loop_stability(const GeneratedTable& table, const ControllerConfig& cfg,
                                                const std::vector<double>& inductance_scales) {
  const LawVariant& est = table.header.law;
  const bool delay = est.actuation_delay_steps == 1u;
  TableHeader unlimited = table.header;
  unlimited.v_max_v = 1e30f;  // the linear loop: no clamp
  const GainTable view{&unlimited, table.steps.data(), table.name.c_str()};
  Controller ctl;
  fw::Settings settings;
  settings.check_deadline = false;
  if (ctl.init(view, settings) != fw::TableError::kOk) throw std::runtime_error(table.name + ": stability check: table rejected");
  const std::uint32_t n = table.header.n_steps;
  State probe = ctl.state();
  const int plant_dim = 9 + (delay ? 3 : 0);  // [e, ed, u~] and, for a late drive, the pending u
  const int dim = plant_dim + loop_state_size(probe);
  // The loop changes slowly along the trajectory: check at most kCheckPoints stored steps,
  // evenly spread over the period (every 200 ms of the paper's 20 s period). Each point
  // costs ~40 ticks and an eigenvalue problem; this keeps a table at ~0.1 s (Release).
  constexpr std::uint32_t kCheckPoints = 100u;
  const std::uint32_t every = table.header.stride * std::max(1u, table.header.n_stored / kCheckPoints);

  std::vector<LoopStability> out;
  for (double scale : inductance_scales) {
    LoopStability r;
    r.inductance_scale = scale;
    for (std::uint32_t k = 0; k < n; k += every) {
      const DiscretePlant plant = discretise(table.full[k], cfg.nominal, scale, cfg.sigma_s);
      TableStep now, before;
      fw::table_values_at(view, k, now);
      fw::table_values_at(view, (k == 0u) ? n - 1u : k - 1u, before);
      TableStep command_phase = now;
      if (delay) fw::table_values_at(view, (k + 1u) % n, command_phase);
      ctl.reset(k);
      State base = ctl.state();  // configured for the table's variant
      base.started = true;
      base.last_timestamp_ns = 1u;
      base.set_previous_step(before);

      // One period of the loop from state s.
      const auto step = [&](const VecX& s) {
        State st = base;
        load(st, s, plant_dim);
        ctl.reset(k);
        ctl.set_state(st);
        fw::Measurement<kJoints> m{};
        for (int j = 0; j < kJoints; ++j) {
          m.q_rad[j] = static_cast<float>(static_cast<double>(now.q_d_rad[j]) - s(j));
          m.qd_radps[j] = static_cast<float>(static_cast<double>(now.qd_d_radps[j]) - s(3 + j));
          const double V_eff = static_cast<double>(now.V_d_v[j]) - s(6 + j);
          m.i_a[j] = static_cast<float>((V_eff - static_cast<double>(est.K_b_over_r[j]) * m.qd_radps[j]) /
                                        static_cast<double>(est.R_a_ohm[j]));
        }
        m.has_current = true;
        m.timestamp_ns = 2u;
        const fw::Command<kJoints> c = ctl.tick(m, table.header.sigma_s);
        if (c.faults != 0u) throw std::runtime_error(table.name + ": stability check: tick() faulted while probing");
        Eigen::Vector3d u_new;
        for (int j = 0; j < 3; ++j) u_new(j) = static_cast<double>(command_phase.V_d_v[j]) - static_cast<double>(c.V_v[j]);
        const Eigen::Vector3d applied = delay ? Eigen::Vector3d(s.segment<3>(9)) : u_new;
        VecX next = VecX::Zero(dim);
        next.head<9>() = plant.Ad * s.head<9>() + plant.Bd * applied;
        if (delay) next.segment<3>(9) = u_new;
        State after = ctl.state();
        store(after, next, plant_dim);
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
      const double rho = Eigen::EigenSolver<MatX>(phi, false).eigenvalues().cwiseAbs().maxCoeff();
      if (rho > r.max_spectral_radius) {
        r.max_spectral_radius = rho;
        r.worst_t_s = table.full[k].t_s;
      }
    }
    out.push_back(r);
  }
  return out;
}

}  // namespace repetita::gaingen
