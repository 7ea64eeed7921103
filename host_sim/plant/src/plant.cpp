#include "repetita/sim/plant.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <cmath>
#include <stdexcept>
#include <string>

namespace repetita::sim {

namespace {
constexpr double kTwoPi = 6.283185307179586476925286766559;

template <int N>
Vec<N> per_motor(const model::RobotParams<N>& p, double (*f)(const model::Motor&)) {
  Vec<N> v;
  for (int j = 0; j < N; ++j) v(j) = f(p.motors[static_cast<std::size_t>(j)]);
  return v;
}
}  // namespace

template <int N>
Plant<N>::Plant(model::RobotParams<N> true_params, PlantOptions options, const Vec<N>& q0_rad, const Vec<N>& qd0_radps)
    : p_(std::move(true_params)), opt_(options) {
  if (opt_.substeps < 1) throw std::invalid_argument("Plant: substeps must be >= 1, got " + std::to_string(opt_.substeps));
  if (!q0_rad.allFinite() || !qd0_radps.allFinite()) throw std::invalid_argument("Plant: initial state must be finite");
  Kb_over_r_ = per_motor(p_, [](const model::Motor& m) { return m.K_b / m.r; });
  Km_over_r_ = per_motor(p_, [](const model::Motor& m) { return m.K_m / m.r; });
  Jm_over_r2_ = per_motor(p_, [](const model::Motor& m) { return m.J_m / (m.r * m.r); });
  Bm_over_r2_ = per_motor(p_, [](const model::Motor& m) { return m.B_m / (m.r * m.r); });
  Ra_ = per_motor(p_, [](const model::Motor& m) { return m.R_a; });
  Km_over_rRa_ = Km_over_r_.cwiseQuotient(Ra_);
  damping_ = Bm_over_r2_;
  if (!options.open_circuit && !options.inductance) damping_ += Km_over_rRa_.cwiseProduct(Kb_over_r_);
  r_ = per_motor(p_, [](const model::Motor& m) { return m.r; });
  coulomb_pos_ = per_motor(p_, [](const model::Motor& m) { return m.coulomb_pos_Nm; });
  coulomb_neg_ = per_motor(p_, [](const model::Motor& m) { return m.coulomb_neg_Nm; });
  coulomb_ = coulomb_pos_.maxCoeff() > 0.0 || coulomb_neg_.maxCoeff() > 0.0;
  if (coulomb_ && !(opt_.coulomb_band_radps > 0.0 && std::isfinite(opt_.coulomb_band_radps))) {
    throw std::invalid_argument("Plant: coulomb_band_radps must be finite and > 0");
  }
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
  if constexpr (N == 3) {
    if (p_.closed_form) closed_form_ = std::make_shared<const model::ClosedFormArm>(p_);
  }
  x_.q_rad = q0_rad;
  x_.qd_radps = qd0_radps;
  if (opt_.inductance && !opt_.open_circuit) x_.i_a = -Kb_over_r_.cwiseProduct(qd0_radps).cwiseQuotient(Ra_);
}

// Motor-side Coulomb friction c(omega_m) = c_+- tanh(omega_m / band), omega_m = qd / r,
// seen at the joint through the gear: c(omega_m) / r (it always opposes the motion:
// its power c(omega_m) omega_m is >= 0 whatever the sign of r).
template <int N>
Vec<N> Plant<N>::coulomb_joint_torque(const Vec<N>& qd) const {
  Vec<N> tau;
  for (int j = 0; j < N; ++j) {
    const double omega_m = qd(j) / r_(j);
    const double c = omega_m >= 0.0 ? coulomb_pos_(j) : coulomb_neg_(j);
    tau(j) = c * std::tanh(omega_m / opt_.coulomb_band_radps) / r_(j);
  }
  return tau;
}

template <int N>
Vec<N> Plant<N>::current(const State<N>& x, const Vec<N>& u_v) const {
  if (opt_.open_circuit) return Vec<N>::Zero();
  if (opt_.inductance) return x.i_a;
  return (u_v - Kb_over_r_.cwiseProduct(x.qd_radps)).cwiseQuotient(Ra_);  // eq. (1), d = 0
}

// The motor torque at the joint, K_m/r i - B_m/r^2 qd, is drive - damping .* qd. With the
// current from eq. (1) (d = 0), i = (u - K_b/r qd) / R_a: drive = K_m/(r R_a) u, fixed over a
// step, and damping = K_m K_b/(r^2 R_a) + B_m/r^2. With inductance, drive = K_m/r i_a.
template <int N>
Vec<N> Plant<N>::drive(const Vec<N>& u_v) const {
  if (opt_.open_circuit || opt_.inductance) return Vec<N>::Zero();
  return Km_over_rRa_.cwiseProduct(u_v);
}

template <int N>
typename Plant<N>::Deriv Plant<N>::derivative(const State<N>& x, const Vec<N>& u_v, const Vec<N>& drive_nm) const {
  // Torque balance divided by r (joint side), symmetric positive definite:
  // (D + J_m/r^2) qdd = (K_m/r) i - (B_m/r^2) qd - C qd - g.
  const Vec<N>& q = x.q_rad;
  const Vec<N>& qd = x.qd_radps;
  const bool di = opt_.inductance && !opt_.open_circuit;
  Vec<N> rhs = drive_nm - damping_.cwiseProduct(qd);
  if (di) rhs += Km_over_r_.cwiseProduct(x.i_a);
  Mat<N> H;  // D; rhs -= C qd + g
  if constexpr (N == 3) {
    H = closed_form_ ? closed_form_->inertia_subtracting_bias(q, qd, rhs) : model::inertia_subtracting_bias(p_, q, qd, rhs);
  } else {
    H = model::inertia_subtracting_bias(p_, q, qd, rhs);
  }
  H.diagonal() += Jm_over_r2_;
  if (coulomb_) rhs -= coulomb_joint_torque(qd);
  Deriv d;
  if constexpr (N <= 4) {
    d.qdd = H.inverse() * rhs;  // Eigen's closed-form cofactor inverse for small fixed sizes
  } else {
    d.qdd = H.llt().solve(rhs);  // Cholesky: H is SPD, no pivoting needed
  }
  if (di) d.di = (u_v - Ra_.cwiseProduct(x.i_a) - Kb_over_r_.cwiseProduct(qd)).cwiseQuotient(La_);
  return d;
}

template <int N>
void Plant<N>::step(const Vec<N>& V_v, const Vec<N>& xi_v, double dt_s) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) throw std::invalid_argument("Plant::step: dt_s must be finite and > 0");
  Vec<N> applied = V_v;
  if (opt_.actuation_delay_steps == 1) {
    applied = pending_V_v_;
    pending_V_v_ = V_v;
  }
  const Vec<N> u = applied + xi_v;
  const Vec<N> dr = drive(u);
  const double h = dt_s / opt_.substeps;
  // The current is a state only with inductance; otherwise i_a stays as it is (zero).
  const bool di = opt_.inductance && !opt_.open_circuit;
  // Stage s's dq/dt is its own state's qd (stage 1's is x_'s), so only qdd and di are derived.
  const auto add = [di, this](const State<N>& ks, const Deriv& d, double s) {
    State<N> y;
    y.q_rad = x_.q_rad + s * ks.qd_radps;
    y.qd_radps = x_.qd_radps + s * d.qdd;
    if (di) y.i_a = x_.i_a + s * d.di;
    return y;
  };
  for (int k = 0; k < opt_.substeps; ++k) {
    const Deriv k1 = derivative(x_, u, dr);
    const State<N> x2 = add(x_, k1, 0.5 * h);
    const Deriv k2 = derivative(x2, u, dr);
    const State<N> x3 = add(x2, k2, 0.5 * h);
    const Deriv k3 = derivative(x3, u, dr);
    const State<N> x4 = add(x3, k3, h);
    const Deriv k4 = derivative(x4, u, dr);
    x_.q_rad += h / 6.0 * (x_.qd_radps + 2.0 * x2.qd_radps + 2.0 * x3.qd_radps + x4.qd_radps);
    x_.qd_radps += h / 6.0 * (k1.qdd + 2.0 * k2.qdd + 2.0 * k3.qdd + k4.qdd);
    if (di) x_.i_a += h / 6.0 * (k1.di + 2.0 * k2.di + 2.0 * k3.di + k4.di);
  }
  t_s_ += dt_s;
  last_u_v_ = u;
}

template <int N>
Vec<N> Plant<N>::current_a() const { return current(x_, last_u_v_); }

template <int N>
Vec<N> Plant<N>::acceleration(const Vec<N>& V_v, const Vec<N>& xi_v) const {
  const Vec<N> u = V_v + xi_v;
  return derivative(x_, u, drive(u)).qdd;
}

template <int N>
double Plant<N>::energy_j() const {
  const Vec<N>& qd = x_.qd_radps;
  Mat<N> H = model::D(p_, x_.q_rad);
  H.diagonal() += Jm_over_r2_;  // rotor: J_m (qd/r)^2 / 2
  return 0.5 * qd.dot(H * qd) + model::potential_energy(p_, x_.q_rad);
}

template <int N>
DisturbanceGenerator<N>::DisturbanceGenerator(std::uint64_t seed, double amplitude_v, double hold_s)
    : rng_(seed), amplitude_v_(amplitude_v), hold_s_(hold_s) {
  if (!(amplitude_v >= 0.0) || !std::isfinite(amplitude_v)) {
    throw std::invalid_argument("DisturbanceGenerator: amplitude_v must be finite and >= 0");
  }
  if (!(hold_s > 0.0) || !std::isfinite(hold_s)) {
    throw std::invalid_argument("DisturbanceGenerator: hold_s must be finite and > 0");
  }
}

template <int N>
std::size_t DisturbanceGenerator<N>::level_index(double t_s) const {
  if (!(t_s >= 0.0) || !std::isfinite(t_s)) throw std::invalid_argument("DisturbanceGenerator: t_s must be finite and >= 0");
  return static_cast<std::size_t>(std::floor(t_s / hold_s_ * (1.0 + 1e-9)));
}

template <int N>
Vec<N> DisturbanceGenerator<N>::at(double t_s) {
  const std::size_t n = level_index(t_s);
  while (levels_.size() <= n) {
    Vec<N> v;
    for (int j = 0; j < N; ++j) {
      const double u = static_cast<double>(rng_() >> 11) * 0x1.0p-53;  // [0, 1), 53 bits
      v(j) = amplitude_v_ * (2.0 * u - 1.0);
    }
    levels_.push_back(v);
  }
  return levels_[n];
}

template <int N>
MeasurementModel<N>::MeasurementModel(MeasurementOptions<N> options) : opt_(options) {
  for (long long cpr : opt_.counts_per_rev) {
    if (opt_.position == MeasurementKinds::Position::encoder && cpr <= 0) {
      throw std::invalid_argument("MeasurementModel: counts_per_rev must be > 0 with an encoder, got " +
                                  std::to_string(cpr));
    }
  }
}

template <int N>
long long MeasurementModel<N>::counts(double q_rad, long long counts_per_rev) {
  return std::llround(q_rad / kTwoPi * static_cast<double>(counts_per_rev));
}

template <int N>
Measurement<N> MeasurementModel<N>::measure(const Plant<N>& plant) {
  Measurement<N> m;
  m.t_s = plant.time_s();
  const State<N>& x = plant.state();
  if (opt_.position == MeasurementKinds::Position::encoder) {
    for (std::size_t j = 0; j < static_cast<std::size_t>(N); ++j) {
      const long long cpr = opt_.counts_per_rev[j];
      m.counts[j] = counts(x.q_rad(static_cast<int>(j)), cpr);
      m.q_rad(static_cast<int>(j)) = static_cast<double>(m.counts[j]) * (kTwoPi / static_cast<double>(cpr));
    }
  } else {
    m.q_rad = x.q_rad;
  }
  if (opt_.velocity == MeasurementKinds::Velocity::exact) {
    m.qd_radps = x.qd_radps;
  } else if (have_previous_ && m.t_s > previous_.t_s) {
    m.qd_radps = (m.q_rad - previous_.q_rad) / (m.t_s - previous_.t_s);
  } else if (have_previous_) {
    m.qd_radps = previous_.qd_radps;  // same instant again: same estimate
  } else {
    m.qd_radps = Vec<N>::Zero();
  }
  if (opt_.current) m.i_a = plant.current_a();
  previous_ = m;
  have_previous_ = true;
  return m;
}

#define REPETITA_PLANT_INSTANTIATE(n) \
  template class Plant<n>;               \
  template class DisturbanceGenerator<n>; \
  template class MeasurementModel<n>;
REPETITA_HOST_JOINT_COUNTS(REPETITA_PLANT_INSTANTIATE)
#undef REPETITA_PLANT_INSTANTIATE

}  // namespace repetita::sim
