#include "repetita/sim/plant.hpp"

#include <Eigen/Cholesky>

#include <cmath>
#include <stdexcept>
#include <string>

namespace repetita::sim {

namespace {
constexpr double kTwoPi = 6.283185307179586476925286766559;

Vec3 per_motor(const model::RobotParams& p, double (*f)(const model::Motor&)) {
  return Vec3(f(p.motors[0]), f(p.motors[1]), f(p.motors[2]));
}
}  // namespace

Plant::Plant(model::RobotParams true_params, PlantOptions options, const Vec3& q0_rad, const Vec3& qd0_radps)
    : p_(std::move(true_params)), opt_(options) {
  if (opt_.substeps < 1) throw std::invalid_argument("Plant: substeps must be >= 1, got " + std::to_string(opt_.substeps));
  if (!q0_rad.allFinite() || !qd0_radps.allFinite()) throw std::invalid_argument("Plant: initial state must be finite");
  Kb_over_r_ = per_motor(p_, [](const model::Motor& m) { return m.K_b / m.r; });
  Km_over_r_ = per_motor(p_, [](const model::Motor& m) { return m.K_m / m.r; });
  Jm_over_r2_ = per_motor(p_, [](const model::Motor& m) { return m.J_m / (m.r * m.r); });
  Bm_over_r2_ = per_motor(p_, [](const model::Motor& m) { return m.B_m / (m.r * m.r); });
  Ra_ = per_motor(p_, [](const model::Motor& m) { return m.R_a; });
  if (!(opt_.inductance_scale > 0.0) || !std::isfinite(opt_.inductance_scale)) {
    throw std::invalid_argument("Plant: inductance_scale must be finite and > 0");
  }
  if (opt_.actuation_delay_steps != 0 && opt_.actuation_delay_steps != 1) {
    throw std::invalid_argument("Plant: actuation_delay_steps must be 0 or 1, got " +
                                std::to_string(opt_.actuation_delay_steps));
  }
  La_ = opt_.inductance_scale * per_motor(p_, [](const model::Motor& m) { return m.L_a; });
  if (opt_.inductance && !(La_.minCoeff() > 0.0)) {
    throw std::invalid_argument("Plant: inductance modelled but some motor has L_a <= 0");
  }
  x_.q_rad = q0_rad;
  x_.qd_radps = qd0_radps;
  if (opt_.inductance && !opt_.open_circuit) x_.i_a = -Kb_over_r_.cwiseProduct(qd0_radps).cwiseQuotient(Ra_);
}

Vec3 Plant::current(const State& x, const Vec3& u_v) const {
  if (opt_.open_circuit) return Vec3::Zero();
  if (opt_.inductance) return x.i_a;
  return (u_v - Kb_over_r_.cwiseProduct(x.qd_radps)).cwiseQuotient(Ra_);  // eq. (1), d = 0
}

Plant::Deriv Plant::derivative(const State& x, const Vec3& u_v) const {
  // Torque balance divided by r (joint side), symmetric positive definite:
  // (D + J_m/r^2) qdd = (K_m/r) i - (B_m/r^2) qd - C qd - g.
  const Vec3& q = x.q_rad;
  const Vec3& qd = x.qd_radps;
  const Vec3 i = current(x, u_v);
  const model::RigidBodyTerms rb = model::rigid_body_terms(p_, q, qd);
  Mat3 H = rb.D;
  H.diagonal() += Jm_over_r2_;
  const Vec3 rhs = Km_over_r_.cwiseProduct(i) - Bm_over_r2_.cwiseProduct(qd) - rb.C * qd - rb.g;
  Deriv d;
  d.qd = qd;
  d.qdd = H.ldlt().solve(rhs);
  d.di = Vec3::Zero();
  if (opt_.inductance && !opt_.open_circuit) {
    d.di = (u_v - Ra_.cwiseProduct(x.i_a) - Kb_over_r_.cwiseProduct(qd)).cwiseQuotient(La_);
  }
  return d;
}

void Plant::step(const Vec3& V_v, const Vec3& xi_v, double dt_s) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) throw std::invalid_argument("Plant::step: dt_s must be finite and > 0");
  Vec3 applied = V_v;
  if (opt_.actuation_delay_steps == 1) {
    applied = pending_V_v_;
    pending_V_v_ = V_v;
  }
  const Vec3 u = applied + xi_v;
  const double h = dt_s / opt_.substeps;
  const auto add = [](const State& x, const Deriv& d, double s) {
    State y;
    y.q_rad = x.q_rad + s * d.qd;
    y.qd_radps = x.qd_radps + s * d.qdd;
    y.i_a = x.i_a + s * d.di;
    return y;
  };
  for (int k = 0; k < opt_.substeps; ++k) {
    const Deriv k1 = derivative(x_, u);
    const Deriv k2 = derivative(add(x_, k1, 0.5 * h), u);
    const Deriv k3 = derivative(add(x_, k2, 0.5 * h), u);
    const Deriv k4 = derivative(add(x_, k3, h), u);
    x_.q_rad += h / 6.0 * (k1.qd + 2.0 * k2.qd + 2.0 * k3.qd + k4.qd);
    x_.qd_radps += h / 6.0 * (k1.qdd + 2.0 * k2.qdd + 2.0 * k3.qdd + k4.qdd);
    x_.i_a += h / 6.0 * (k1.di + 2.0 * k2.di + 2.0 * k3.di + k4.di);
  }
  t_s_ += dt_s;
  last_u_v_ = u;
}

Vec3 Plant::current_a() const { return current(x_, last_u_v_); }

Vec3 Plant::acceleration(const Vec3& V_v, const Vec3& xi_v) const { return derivative(x_, V_v + xi_v).qdd; }

double Plant::energy_j() const {
  const Vec3& qd = x_.qd_radps;
  Mat3 H = model::D(p_, x_.q_rad);
  H.diagonal() += Jm_over_r2_;  // rotor: J_m (qd/r)^2 / 2
  return 0.5 * qd.dot(H * qd) + model::potential_energy(p_, x_.q_rad);
}

DisturbanceGenerator::DisturbanceGenerator(std::uint64_t seed, double amplitude_v, double hold_s)
    : rng_(seed), amplitude_v_(amplitude_v), hold_s_(hold_s) {
  if (!(amplitude_v >= 0.0) || !std::isfinite(amplitude_v)) {
    throw std::invalid_argument("DisturbanceGenerator: amplitude_v must be finite and >= 0");
  }
  if (!(hold_s > 0.0) || !std::isfinite(hold_s)) {
    throw std::invalid_argument("DisturbanceGenerator: hold_s must be finite and > 0");
  }
}

std::size_t DisturbanceGenerator::level_index(double t_s) const {
  if (!(t_s >= 0.0) || !std::isfinite(t_s)) throw std::invalid_argument("DisturbanceGenerator: t_s must be finite and >= 0");
  return static_cast<std::size_t>(std::floor(t_s / hold_s_ * (1.0 + 1e-9)));
}

Vec3 DisturbanceGenerator::at(double t_s) {
  const std::size_t n = level_index(t_s);
  while (levels_.size() <= n) {
    Vec3 v;
    for (int j = 0; j < 3; ++j) {
      const double u = static_cast<double>(rng_() >> 11) * 0x1.0p-53;  // [0, 1), 53 bits
      v(j) = amplitude_v_ * (2.0 * u - 1.0);
    }
    levels_.push_back(v);
  }
  return levels_[n];
}

MeasurementModel::MeasurementModel(MeasurementOptions options) : opt_(options) {
  for (long long cpr : opt_.counts_per_rev) {
    if (opt_.position == MeasurementOptions::Position::encoder && cpr <= 0) {
      throw std::invalid_argument("MeasurementModel: counts_per_rev must be > 0 with an encoder, got " +
                                  std::to_string(cpr));
    }
  }
}

long long MeasurementModel::counts(double q_rad, long long counts_per_rev) {
  return std::llround(q_rad / kTwoPi * static_cast<double>(counts_per_rev));
}

Measurement MeasurementModel::measure(const Plant& plant) {
  Measurement m;
  m.t_s = plant.time_s();
  const State& x = plant.state();
  if (opt_.position == MeasurementOptions::Position::encoder) {
    for (std::size_t j = 0; j < 3; ++j) {
      const long long cpr = opt_.counts_per_rev[j];
      m.counts[j] = counts(x.q_rad(static_cast<int>(j)), cpr);
      m.q_rad(static_cast<int>(j)) = static_cast<double>(m.counts[j]) * (kTwoPi / static_cast<double>(cpr));
    }
  } else {
    m.q_rad = x.q_rad;
  }
  if (opt_.velocity == MeasurementOptions::Velocity::exact) {
    m.qd_radps = x.qd_radps;
  } else if (have_previous_ && m.t_s > previous_.t_s) {
    m.qd_radps = (m.q_rad - previous_.q_rad) / (m.t_s - previous_.t_s);
  } else if (have_previous_) {
    m.qd_radps = previous_.qd_radps;  // same instant again: same estimate
  } else {
    m.qd_radps = Vec3::Zero();
  }
  if (opt_.current) m.i_a = plant.current_a();
  previous_ = m;
  have_previous_ = true;
  return m;
}

}  // namespace repetita::sim
