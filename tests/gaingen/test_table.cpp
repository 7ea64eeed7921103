// The generator on the robot: the table compiled from a generated source equals the
// in-memory one bit for bit; CRC (against zlib) and header; periodicity; interpolation;
// closed-loop stability of the paper's tables for both Riccati variants.
#include "repetita/firmware/crc32.hpp"
#include "repetita/gaingen/emit.hpp"
#include "repetita/gaingen/generate.hpp"
#include "repetita/gaingen/riccati.hpp"
#include "repetita/gaingen/stability.hpp"
#include "repetita/tables/gaingen_small.hpp"
#include "repetita/tables/paper_70.hpp"
#include "repetita/tables/paper_95.hpp"

#include <catch2/catch.hpp>
#include <zlib.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <random>

// The paper arm's 3 joints: state 6, input 3.
using Mat3 = repetita::model::Mat3;
using Vec3 = repetita::model::Vec3;


// The paper arm's 3 joints: state 6, input 3.
using Mat6 = repetita::gaingen::StateMat<3>;
using Mat36 = repetita::gaingen::GainMat<3>;
using Mat63 = repetita::gaingen::InputMat<3>;


using namespace repetita;
using namespace repetita::gaingen;

namespace {

const std::string kSmall = REPETITA_TEST_DATA "/small.toml";

const GeneratedTable<3>& small_table() {
  static const GeneratedTable<3> t = generate(load_controller_config<3>(kSmall));
  return t;
}

// Step k as the generator's recursion takes it (riccati.hpp ErrorSystem, eq. 16 blocks).
ErrorSystem<3> system_at(const StepDetail<3>& s, double sigma) {
  return {sigma, s.A.bottomRightCorner<3, 3>(), s.B.bottomRows<3>()};
}

Mat36 k_of(const TableStep<3>& s) {
  Mat36 k;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 6; ++j) k(i, j) = s.K[i * 6 + j];
  return k;
}

}  // namespace

TEST_CASE("CRC-32 equals zlib's crc32", "[gaingen][crc]") {
  const char check[] = "123456789";
  CHECK(fw::crc32(check, 9) == 0xCBF43926u);  // the CRC-32/IEEE check value
  std::mt19937 rng(7);
  for (std::size_t n : {0u, 1u, 3u, 64u, 1000u, 4097u}) {
    std::vector<unsigned char> buf(n);
    for (auto& b : buf) b = static_cast<unsigned char>(rng());
    const auto z = static_cast<std::uint32_t>(::crc32(0uL, buf.data(), static_cast<uInt>(n)));
    CHECK(fw::crc32(buf.data(), n) == z);
  }
  const GeneratedTable<3>& t = small_table();
  const auto z = static_cast<std::uint32_t>(
      ::crc32(0uL, reinterpret_cast<const Bytef*>(t.steps.data()), static_cast<uInt>(t.steps.size() * sizeof(TableStep<3>))));
  CHECK(t.header.data_crc32 == z);
}

TEST_CASE("Header record of a generated table", "[gaingen][header]") {
  const ControllerConfig<3> cfg = load_controller_config<3>(kSmall);
  const GeneratedTable<3>& t = small_table();
  const TableHeader<3>& h = t.header;
  CHECK(h.magic == fw::kTableMagic);
  CHECK(h.format_version == fw::kTableFormatVersion);
  CHECK(h.n_steps == 200u);
  CHECK(h.stride == 4u);
  CHECK(h.n_stored == 50u);
  CHECK(t.steps.size() == 50u);
  CHECK(h.interpolation == static_cast<std::uint32_t>(fw::Interpolation::kLinear));
  CHECK(h.sigma_s == 0.01f);
  CHECK(h.v_max_v == 40.0f);
  CHECK(h.config_hash == fw::crc32(t.canonical_config.data(), t.canonical_config.size()));
  CHECK(t.name == "small");
  CHECK(t.bytes() == sizeof(TableHeader<3>) + 50 * 216);

  // The hash follows every effective value, and only those.
  ControllerConfig<3> other = cfg;
  other.R(1, 1) = 11.0;
  CHECK(fw::crc32(canonical_text(other).data(), canonical_text(other).size()) != h.config_hash);
  other = cfg;
  other.nominal.motors[2].R_a *= 1.0 + 1e-12;
  CHECK(canonical_text(other) != canonical_text(cfg));
  CHECK(canonical_text(cfg) == t.canonical_config);
}

TEST_CASE("The generated source, compiled, equals the in-memory table bit for bit", "[gaingen][emit]") {
  // tests/gaingen/CMakeLists.txt builds data/small.toml with repetita_add_gain_table.
  const GeneratedTable<3>& t = small_table();
  const GainTable<3>& c = tables::gaingen_small;
  REQUIRE(c.header != nullptr);
  REQUIRE(c.steps != nullptr);
  CHECK(std::string(c.name) == "small");
  CHECK(std::memcmp(c.header, &t.header, sizeof(TableHeader<3>)) == 0);
  REQUIRE(c.header->n_stored == t.steps.size());
  CHECK(std::memcmp(c.steps, t.steps.data(), t.steps.size() * sizeof(TableStep<3>)) == 0);
  CHECK(fw::crc32(c.steps, c.header->n_stored * sizeof(TableStep<3>)) == c.header->data_crc32);
}

TEST_CASE("Emission is deterministic and float literals round-trip", "[gaingen][emit]") {
  const ControllerConfig<3> cfg = load_controller_config<3>(kSmall);
  const std::string a = emit_source(generate(cfg), "x", "small.toml");
  const std::string b = emit_source(generate(cfg), "x", "small.toml");
  CHECK(a == b);
  CHECK(a.find("/work") == std::string::npos);  // no absolute path
  std::mt19937 rng(3);
  std::uniform_int_distribution<std::uint32_t> bits;
  for (int i = 0; i < 20000; ++i) {
    std::uint32_t u = bits(rng);
    float f;
    std::memcpy(&f, &u, sizeof f);
    if (!std::isfinite(f)) continue;
    const std::string lit = float_literal(f);
    REQUIRE(lit.back() == 'f');
    const float back = std::strtof(lit.c_str(), nullptr);
    std::uint32_t v;
    std::memcpy(&v, &back, sizeof v);
    REQUIRE(v == u);
  }
  CHECK(float_literal(-0.0f) == "-0.0f");
  CHECK(float_literal(1.0f) == "1.0f");
  CHECK(float_literal(1e8f) == "100000000.0f");
  CHECK(float_literal(1e-8f) == "9.99999994e-09f");
}

TEST_CASE("Table steps hold the matrices of eqs. (16) and (25)", "[gaingen][generate]") {
  const ControllerConfig<3> cfg = load_controller_config<3>(kSmall);
  const GeneratedTable<3>& t = small_table();
  for (std::size_t i = 0; i < t.steps.size(); ++i) {
    const StepDetail<3>& s = t.full[i * 4];
    const TableStep<3>& f = t.steps[i];
    const Mat3 Mh = model::M(cfg.nominal, s.q_d);
    const Mat3 B_lower = cfg.sigma_s * Mh.inverse();
    const Mat3 A_lower = Mat3::Identity() - cfg.sigma_s * Mh.inverse() * model::N(cfg.nominal, s.q_d, s.qd_d);
    const Vec3 V_d = Mh * s.qdd_d + model::N(cfg.nominal, s.q_d, s.qd_d) * s.qd_d + model::W(cfg.nominal, s.q_d);
    for (int r = 0; r < 3; ++r) {
      CHECK(f.q_d_rad[r] == Approx(cfg.trajectory.q(s.t_s)(r)).epsilon(1e-6).margin(1e-7));
      CHECK(f.V_d_v[r] == Approx(V_d(r)).epsilon(1e-6).margin(1e-6));
      for (int c = 0; c < 3; ++c) {
        CHECK(f.pinvB_lower[r * 3 + c] == Approx(Mh(r, c) / cfg.sigma_s).epsilon(1e-6).margin(1e-6));
        CHECK(f.B_lower[r * 3 + c] == Approx(B_lower(r, c)).epsilon(1e-6).margin(1e-9));
        CHECK(f.A_lower[r * 3 + c] == Approx(A_lower(r, c)).epsilon(1e-6).margin(1e-9));
      }
    }
    // pinv(B_k) B_k = I: the time-delay term's identity (25).
    Mat3 pinvB, Bl;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) pinvB(r, c) = f.pinvB_lower[r * 3 + c], Bl(r, c) = f.B_lower[r * 3 + c];
    CHECK((pinvB * Bl - Mat3::Identity()).norm() < 1e-5);
  }
}

TEST_CASE("K is periodic within the reported residual", "[gaingen][periodicity]") {
  ControllerConfig<3> cfg = load_controller_config<3>(kSmall);
  for (const Riccati ric : {Riccati::kPaperForward, Riccati::kPeriodic}) {
    cfg.riccati = ric;
    const GeneratedTable<3> t = generate(cfg);
    INFO(to_string(ric) << ": " << t.diag.periods_iterated << " periods, residual " << t.diag.periodicity_residual);
    REQUIRE(t.diag.periods_iterated >= 2);
    CHECK(t.diag.periodicity_residual < cfg.periodicity_tol);
    // One more period of the same recursion (the structured steps), from where the
    // generator stopped.
    const std::size_t n = t.full.size();
    const double sigma = cfg.sigma_s;
    std::vector<Mat36> K(n);
    if (ric == Riccati::kPaperForward) {
      Mat6 p = t.full[n - 1].P;
      for (std::size_t k = 0; k < n; ++k) p = paper_forward_step(p, system_at(t.full[k], sigma), cfg.Q, cfg.R, &K[k]);
    } else {
      Mat6 P = backward_step<3>(t.full[0].P, system_at(t.full[0], sigma), cfg.Q, cfg.R, nullptr);  // P_0
      for (std::size_t k = n; k-- > 0;) P = backward_step(P, system_at(t.full[k], sigma), cfg.Q, cfg.R, &K[k]);
    }
    double diff = 0.0, size = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      diff = std::max(diff, (K[k] - t.full[k].K).norm());
      size = std::max(size, t.full[k].K.norm());
    }
    CHECK(diff / size <= t.diag.periodicity_residual);
    // And the first period's transient really differs (the rule is doing something).
    if (ric == Riccati::kPaperForward) {
      Mat36 K0;
      paper_forward_step(Mat6::Zero(), t.full[0].A, t.full[0].B, cfg.Q, cfg.R, &K0);
      CHECK((K0 - t.full[0].K).norm() > 1e-3 * size);
    }
  }
}

TEST_CASE("Interpolation at the stride reproduces the full table within the reported error", "[gaingen][interp]") {
  ControllerConfig<3> cfg = load_controller_config<3>(kSmall);
  const GeneratedTable<3>& t = small_table();
  cfg.stride = 1;
  const GeneratedTable<3> full = generate(cfg);  // an independent full-resolution run
  REQUIRE(full.steps.size() == 200u);
  CHECK(full.diag.max_rel_interp_error < 1e-6);  // stride 1: float rounding only
  double k_max = 0.0, k_err = 0.0, v_err = 0.0, mid_err = 0.0;
  for (int k = 0; k < 200; ++k) {
    const TableStep<3> ip = interpolate(t.header, t.steps.data(), k);
    const TableStep<3>& ref = full.steps[static_cast<std::size_t>(k)];
    k_max = std::max(k_max, k_of(ref).norm());
    const double e = (k_of(ip) - k_of(ref)).norm();
    k_err = std::max(k_err, e);
    if (k % 4 == 2) mid_err = std::max(mid_err, e);
    if (k % 4 == 0) CHECK(std::memcmp(&ip, &t.steps[static_cast<std::size_t>(k / 4)], sizeof ip) == 0);
    for (int j = 0; j < 3; ++j) v_err = std::max(v_err, static_cast<double>(std::abs(ip.V_d_v[j] - ref.V_d_v[j])));
  }
  const double slack = 1e-6;  // float32 rounding of the reference
  CHECK(k_err / k_max <= t.diag.max_rel_interp_error + slack);
  CHECK(v_err <= t.diag.max_interp_error_V_d_v + slack * t.diag.max_abs_V_d_v);
  // The reported error is not vacuous: between samples the interpolation is off.
  CHECK(mid_err / k_max > 10.0 * slack);
  CHECK(t.diag.max_rel_interp_error >= 0.5 * mid_err / k_max);
}

TEST_CASE("The paper's tables: closed loop stable for both recursions, within flash budget", "[gaingen][paper]") {
  for (const char* name : {"paper-95", "paper-70"}) {
    ControllerConfig<3> cfg = load_controller_config<3>(std::string(REPETITA_GAINS_DIR) + "/" + name + ".toml");
    CHECK(cfg.n_steps() == 20000);
    for (const Riccati ric : {Riccati::kPaperForward, Riccati::kPeriodic}) {
      cfg.riccati = ric;
      const GeneratedTable<3> t = generate(cfg);
      INFO(name << ", " << to_string(ric) << ": rho step " << t.diag.max_step_spectral_radius << ", log10 rho monodromy "
                << t.diag.monodromy_log10_spectral_radius);
      CHECK(t.diag.max_step_spectral_radius < 1.0);
      CHECK(t.diag.monodromy_log10_spectral_radius < 0.0);
      CHECK(t.diag.monodromy_spectral_radius < 1.0);
      CHECK(t.bytes() <= 256u * 1024u);
      CHECK(t.diag.max_abs_V_d_v <= 40.0);
      if (ric == Riccati::kPaperForward) {
        // The build-time tables are exactly this generation.
        const GainTable<3>& c = std::string(name) == "paper-95" ? tables::paper_95 : tables::paper_70;
        CHECK(std::memcmp(c.header, &t.header, sizeof(TableHeader<3>)) == 0);
        CHECK(std::memcmp(c.steps, t.steps.data(), t.steps.size() * sizeof(TableStep<3>)) == 0);
      }
    }
  }
}

TEST_CASE("Monodromy spectral radius: rescaled product equals the plain one where that does not underflow",
          "[gaingen][stability]") {
  const GeneratedTable<3>& t = small_table();
  Mat6 phi = Mat6::Identity();
  for (const StepDetail<3>& s : t.full) phi = (s.A - s.B * s.K) * phi;
  const double rho = spectral_radius(phi);  // of the plain product: what is checked is the rescaling
  REQUIRE(rho > 1e-250);  // no underflow at this size
  CHECK(t.diag.monodromy_spectral_radius == Approx(rho).epsilon(1e-6));
  CHECK(t.diag.monodromy_spectral_radius < 1.0);
}

TEST_CASE("The structured Riccati steps equal the general ones up to rounding", "[gaingen][riccati]") {
  // The generator's steps leave the zero and identity blocks of eq. (16) out of the
  // products and solve by LLT: the same update, so only the last bits may differ.
  const ControllerConfig<3> cfg = load_controller_config<3>(kSmall);
  const GeneratedTable<3>& t = small_table();
  double worst = 0.0;
  for (std::size_t k = 0; k < t.full.size(); k += 7) {
    const StepDetail<3>& s = t.full[k];
    for (const Mat6& p : {Mat6(Mat6::Zero()), s.P, Mat6(1e-3 * s.P + cfg.Q)}) {
      Mat36 K_general, K_structured;
      const Mat6 f_general = paper_forward_step<3>(p, s.A, s.B, cfg.Q, cfg.R, &K_general);
      const Mat6 f_structured = paper_forward_step<3>(p, system_at(s, cfg.sigma_s), cfg.Q, cfg.R, &K_structured);
      worst = std::max({worst, (f_structured - f_general).norm() / f_general.norm(),
                        (K_structured - K_general).norm() / K_general.norm()});
      const Mat6 b_general = backward_step<3>(p, s.A, s.B, cfg.Q, cfg.R, &K_general);
      const Mat6 b_structured = backward_step<3>(p, system_at(s, cfg.sigma_s), cfg.Q, cfg.R, &K_structured);
      worst = std::max(worst, (b_structured - b_general).norm() / b_general.norm());
      if (K_general.norm() > 0.0) worst = std::max(worst, (K_structured - K_general).norm() / K_general.norm());
    }
  }
  CHECK(worst < 1e-12);
}

namespace {

// The period iteration as it was before the repeat shortcut (periods.hpp): every period
// in full, the residuals over the whole of it.
struct Reference {
  std::vector<Mat36> K;
  std::vector<Mat6> P;
  int periods = 0;
  double residual = 0.0, p_residual = 0.0;
  bool converged = false;
};
template <class M>
double rel_change(const std::vector<M>& now, const std::vector<M>& before) {
  double diff = 0.0, size = 0.0;
  for (std::size_t k = 0; k < now.size(); ++k) {
    diff = std::max(diff, (now[k] - before[k]).norm());
    size = std::max(size, now[k].norm());
  }
  return size > 0.0 ? diff / size : diff;
}
Reference every_period_in_full(Riccati ric, const std::vector<StepDetail<3>>& full, const ControllerConfig<3>& cfg, double tol) {
  const std::size_t n = full.size();
  Reference r;
  r.K.assign(n, Mat36::Zero());
  r.P.assign(n, Mat6::Zero());
  Mat6 p = Mat6::Zero();
  for (int period = 1; period <= cfg.max_periods; ++period) {
    std::vector<Mat36> K_before = r.K;
    std::vector<Mat6> P_before = r.P;
    if (ric == Riccati::kPaperForward) {
      for (std::size_t k = 0; k < n; ++k) r.P[k] = p = paper_forward_step(p, full[k].A, full[k].B, cfg.Q, cfg.R, &r.K[k]);
    } else {
      for (std::size_t k = n; k-- > 0;) {
        r.P[k] = p;
        p = backward_step(p, full[k].A, full[k].B, cfg.Q, cfg.R, &r.K[k]);
      }
    }
    r.periods = period;
    if (period >= 2) {
      r.residual = rel_change(r.K, K_before);
      r.p_residual = rel_change(r.P, P_before);
      if (r.residual < tol && r.p_residual < tol) {
        r.converged = true;
        break;
      }
    }
  }
  return r;
}

}  // namespace

TEST_CASE("Stopping where a period repeats the last one bit for bit changes no K, p, period count or residual",
          "[gaingen][periodicity]") {
  const ControllerConfig<3> cfg = load_controller_config<3>(kSmall);
  const std::vector<StepDetail<3>>& full = small_table().full;
  std::vector<Mat6> A;
  std::vector<Mat63> B;
  for (const StepDetail<3>& s : full) A.push_back(s.A), B.push_back(s.B);
  // 1e-300: only an exact repeat (residual 0) stops the recursion, the shortcut's case.
  for (const double tol : {cfg.periodicity_tol, 1e-300}) {
    for (const Riccati ric : {Riccati::kPaperForward, Riccati::kPeriodic}) {
      INFO(to_string(ric) << ", tol " << tol);
      const Reference ref = every_period_in_full(ric, full, cfg, tol);
      const RiccatiResult<3> r = ric == Riccati::kPaperForward ? paper_forward(A, B, cfg.Q, cfg.R, tol, cfg.max_periods)
                                                               : periodic_backward(A, B, cfg.Q, cfg.R, tol, cfg.max_periods);
      CHECK(r.periods == ref.periods);
      CHECK(r.converged == ref.converged);
      CHECK(r.residual == ref.residual);
      CHECK(r.p_residual == ref.p_residual);
      bool same = true;
      for (std::size_t k = 0; k < full.size(); ++k) {
        same = same && std::memcmp(r.K[k].data(), ref.K[k].data(), sizeof(Mat36)) == 0 &&
               std::memcmp(r.P[k].data(), ref.P[k].data(), sizeof(Mat6)) == 0;
      }
      CHECK(same);
      if (tol < 1e-200) {
        REQUIRE(ref.converged);  // the small table does repeat exactly within max_periods
        CHECK(r.steps < static_cast<long long>(r.periods) * static_cast<long long>(full.size()));  // and that was skipped
      }
    }
  }
}

TEST_CASE("Diagnose::kLoopCheck (the CLI without --report) gives the table and loop check of kFull, without full",
          "[gaingen][generate]") {
  ControllerConfig<3> cfg = load_controller_config<3>(kSmall);
  for (const int variant : {0, 1}) {
    if (variant == 1) {  // the observer (its gains come from the mean of A_k) behind a late drive
      cfg.estimator.tde = fw::DisturbanceEstimator::kObserver;
      cfg.estimator.observer_bandwidth_hz = 20.0;
      cfg.estimator.current_lag = fw::CurrentLag::kModel;
      cfg.estimator.actuation_delay_steps = 1;
      cfg.riccati = Riccati::kPeriodic;
    }
    INFO("variant " << variant);
    const GeneratedTable<3> all = generate(cfg, {0.5, 1.0}, Diagnose::kFull);
    const GeneratedTable<3> lean = generate(cfg, {0.5, 1.0}, Diagnose::kLoopCheck);
    CHECK(lean.full.empty());
    REQUIRE(lean.steps.size() == all.steps.size());
    CHECK(std::memcmp(&lean.header, &all.header, sizeof all.header) == 0);
    CHECK(std::memcmp(lean.steps.data(), all.steps.data(), all.steps.size() * sizeof(TableStep<3>)) == 0);
    REQUIRE(lean.diag.loop.size() == 2);
    for (std::size_t i = 0; i < 2; ++i) {
      CHECK(lean.diag.loop[i].inductance_scale == all.diag.loop[i].inductance_scale);
      CHECK(lean.diag.loop[i].max_spectral_radius == all.diag.loop[i].max_spectral_radius);
      CHECK(lean.diag.loop[i].worst_t_s == all.diag.loop[i].worst_t_s);
    }
    CHECK(lean.diag.periods_iterated == all.diag.periods_iterated);
    CHECK(lean.diag.periodicity_residual == all.diag.periodicity_residual);
    CHECK(lean.diag.max_abs_V_d_v == all.diag.max_abs_V_d_v);
    CHECK(lean.diag.max_step_spectral_radius == 0.0);  // not computed
  }
}
