#include "repetita/sil/sil.hpp"

#include "repetita/firmware/loop.hpp"
#include "repetita/model/toml_fields.hpp"
#include "repetita/sim/plant.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <stdexcept>

namespace repetita::sil {

namespace {

// The board the firmware loop runs against in SIL: tick source = the simulated clock,
// encoders = the plant's measurement model, motors = the voltage the plant gets next.
class SilBoard {
 public:
  SilBoard(sim::Plant& plant, sim::MeasurementModel& meas, double sigma_s)
      : plant_(plant), meas_(meas), sigma_s_(sigma_s) {}

  hal::Status wait(hal::TickInfo& t) {
    t.now_ns = now_ns();
    t.measured_period_s = static_cast<float>(sigma_s_);
    return hal::Status::kOk;
  }
  hal::Status read(hal::EncoderSample& s) {
    const sim::Measurement m = meas_.measure(plant_);
    for (int j = 0; j < 3; ++j) {
      s.q_rad[j] = static_cast<float>(m.q_rad[j]);
      s.qd_radps[j] = static_cast<float>(m.qd_radps[j]);
      s.i_a[j] = static_cast<float>(m.i_a[j]);
    }
    s.has_current = meas_.options().current;
    s.timestamp_ns = now_ns();
    last_ = s;
    return hal::Status::kOk;
  }
  hal::Status write(const hal::MotorVoltages& v) {
    for (int j = 0; j < 3; ++j) V_v_[j] = static_cast<double>(v.V_v[j]);
    return hal::Status::kOk;
  }

  void advance(long long k) { k_ = k; }
  const Vec3& voltage() const { return V_v_; }
  const hal::EncoderSample& last_sample() const { return last_; }

 private:
  std::uint64_t now_ns() const {
    return static_cast<std::uint64_t>(std::llround(static_cast<double>(k_) * sigma_s_ * 1e9));
  }
  sim::Plant& plant_;
  sim::MeasurementModel& meas_;
  double sigma_s_;
  long long k_ = 0;
  Vec3 V_v_ = Vec3::Zero();
  hal::EncoderSample last_{};
};

Vec3 to_vec3(const float* v) {
  return Vec3(static_cast<double>(v[0]), static_cast<double>(v[1]), static_cast<double>(v[2]));
}


}  // namespace

gaingen::GeneratedTable scenario_table(const scenario::Scenario& sc, const std::string& controller_override) {
  const std::string path = controller_override.empty() ? sc.controller_config : controller_override;
  return gaingen::generate(gaingen::load_controller_config(path));
}

void summarize(const std::vector<TraceRow>& trace, Summary& s) {
  s.max_abs_error_rad.setZero();
  s.max_abs_error_after_5s_rad.setZero();
  s.max_abs_voltage_v.setZero();
  for (const TraceRow& r : trace) {
    s.max_abs_error_rad = s.max_abs_error_rad.cwiseMax(r.e_rad.cwiseAbs());
    if (r.t_s >= 5.0 - 1e-9) s.max_abs_error_after_5s_rad = s.max_abs_error_after_5s_rad.cwiseMax(r.e_rad.cwiseAbs());
    s.max_abs_voltage_v = s.max_abs_voltage_v.cwiseMax(r.V_v.cwiseAbs());
  }
  s.final_error_norm_rad = trace.empty() ? 0.0 : trace.back().e_rad.norm();
  s.settle_1e3_s = 0.0;
  s.saturated_ticks = 0;
  s.saturated_ticks_after_5s = 0;
  double sum_dV2 = 0.0;
  for (std::size_t i = 0; i < trace.size(); ++i) {
    if (trace[i].e_rad.norm() >= 1e-3) s.settle_1e3_s = (i + 1 < trace.size()) ? trace[i + 1].t_s : trace[i].t_s;
    if (i > 0) sum_dV2 += (trace[i].V_v - trace[i - 1].V_v).squaredNorm();
    if (s.v_max_v > 0.0 && trace[i].V_v.cwiseAbs().maxCoeff() >= s.v_max_v - 1e-6) {
      ++s.saturated_ticks;
      if (trace[i].t_s >= 5.0 - 1e-9) ++s.saturated_ticks_after_5s;
    }
  }
  s.rms_dV_v = trace.size() > 1 ? std::sqrt(sum_dV2 / (3.0 * static_cast<double>(trace.size() - 1))) : 0.0;
}

Run run(const scenario::Scenario& sc, const gaingen::GeneratedTable& table) {
  const double sigma_s = table.sigma_s;
  const double ticks_d = sc.duration_s / sigma_s;
  const long long ticks = std::llround(ticks_d);
  if (std::abs(ticks_d - static_cast<double>(ticks)) > 1e-6 * ticks_d) {
    throw config::ConfigError(sc.file + ": duration_s: expected a whole number of sigma_s (" +
                              std::to_string(sigma_s) + " s)");
  }
  if (table.header.estimator.current_lag == static_cast<std::uint32_t>(fw::CurrentLag::kMeasured) &&
      !sc.measurement.current) {
    throw config::ConfigError(sc.file + ": measurement.current: expected true: controller " + table.name +
                              " inverts the current lag with the measured current (current_lag = \"measured\"), got false");
  }
  const model::RobotParams truth = model::load_robot(sc.true_robot).nominal(sc.true_scale);
  const gaingen::StepDetail& k0 = table.full.front();
  const Vec3 q0 = sc.start_on_trajectory ? k0.q_d : sc.q0_rad;
  const Vec3 qd0 = sc.start_on_trajectory ? k0.qd_d : sc.qd0_radps;
  sim::Plant plant(truth, sc.plant, q0, qd0);
  sim::MeasurementModel meas(sc.measurement);
  sim::DisturbanceGenerator dist(sc.disturbance_seed, sc.disturbance_amplitude_v, sc.disturbance_hold_s);

  fw::Controller ctl;
  fw::Settings settings;
  settings.tdc_enabled = sc.tdc;
  const fw::GainTable view = table.view();
  const fw::TableError te = ctl.init(view, settings);
  if (te != fw::TableError::kOk) {
    throw std::runtime_error(table.name + ": controller rejected the table: " + fw::table_error_name(te));
  }
  SilBoard board(plant, meas, sigma_s);

  Run out;
  out.trace.reserve(static_cast<std::size_t>(ticks) + 1);
  const int n = static_cast<int>(table.full.size());
  for (long long k = 0; k <= ticks; ++k) {
    board.advance(k);
    const double t_s = static_cast<double>(k) * sigma_s;
    const fw::LoopResult r = fw::run_one_tick(ctl, board);
    const Vec3 xi = dist.at(t_s);
    const gaingen::StepDetail& d = table.full[static_cast<std::size_t>(k % n)];
    const sim::State& x = plant.state();
    TraceRow row;
    row.t_s = t_s;
    row.q_d_rad = d.q_d;
    row.q_rad = x.q_rad;
    row.e_rad = d.q_d - x.q_rad;
    row.ed_radps = d.qd_d - x.qd_radps;
    row.V_v = board.voltage();
    row.xi_v = xi;
    row.u1_v = to_vec3(r.command.u1_v);
    row.u2_v = to_vec3(r.command.u2_v);
    row.meas_q_rad = to_vec3(board.last_sample().q_rad);
    row.meas_qd_radps = to_vec3(board.last_sample().qd_radps);
    out.trace.push_back(row);
    if (r.command.faults != 0 && out.summary.first_fault_t_s < 0) out.summary.first_fault_t_s = t_s;
    if (k < ticks) plant.step(board.voltage(), xi, sigma_s);
  }

  Summary& s = out.summary;
  s.scenario = sc.name;
  s.controller = table.name;
  s.riccati = table.diag.riccati;
  s.stride = static_cast<int>(table.header.stride);
  s.tdc = sc.tdc;
  s.sigma_s = sigma_s;
  s.duration_s = static_cast<double>(ticks) * sigma_s;
  s.faults = ctl.faults();
  s.ticks = ticks + 1;
  s.v_max_v = static_cast<double>(table.header.v_max_v);
  summarize(out.trace, s);
  return out;
}

namespace {
nlohmann::json summary_json(const Summary& s) {
  auto arr = [](const Vec3& v) { return nlohmann::json::array({v[0], v[1], v[2]}); };
  nlohmann::json j;
  j["scenario"] = s.scenario;
  j["controller"] = s.controller;
  j["riccati"] = s.riccati;
  j["stride"] = s.stride;
  j["tdc"] = s.tdc;
  j["sigma_s"] = s.sigma_s;
  j["duration_s"] = s.duration_s;
  j["ticks"] = s.ticks;
  j["max_abs_error_rad"] = arr(s.max_abs_error_rad);
  j["max_abs_error_after_5s_rad"] = arr(s.max_abs_error_after_5s_rad);
  j["final_error_norm_rad"] = s.final_error_norm_rad;
  j["max_abs_voltage_v"] = arr(s.max_abs_voltage_v);
  j["saturated_ticks"] = s.saturated_ticks;
  j["saturated_ticks_after_5s"] = s.saturated_ticks_after_5s;
  j["settle_1e3_s"] = s.settle_1e3_s;
  j["rms_dV_v"] = s.rms_dV_v;
  j["faults"] = s.faults;
  j["first_fault_t_s"] = s.first_fault_t_s;
  return j;
}

void write_json(const nlohmann::json& j, const std::string& path) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot open for writing");
  f << j.dump(2) << "\n";
  if (!f) throw std::runtime_error(path + ": write failed");
}
}  // namespace

void write_summary_json(const Summary& s, const std::string& path) { write_json(summary_json(s), path); }

void write_summaries_json(const std::vector<Summary>& s, const std::vector<long long>& seeds, const std::string& path) {
  nlohmann::json a = nlohmann::json::array();
  for (std::size_t i = 0; i < s.size(); ++i) a.push_back({{"seed", seeds.at(i)}, {"summary", summary_json(s[i])}});
  write_json(a, path);
}

void write_trace_csv(const std::vector<TraceRow>& trace, const std::string& path) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "w"), &std::fclose);
  if (!f) throw std::runtime_error(path + ": cannot open for writing");
  std::fputs("t_s", f.get());
  for (const char* c : {"q_d", "q", "e", "ed", "V", "xi", "u1", "u2"}) {
    for (int j = 1; j <= 3; ++j) std::fprintf(f.get(), ",%s_%d", c, j);
  }
  std::fputc('\n', f.get());
  for (const TraceRow& r : trace) {
    std::fprintf(f.get(), "%.6f", r.t_s);
    for (const Vec3* v : {&r.q_d_rad, &r.q_rad, &r.e_rad, &r.ed_radps, &r.V_v, &r.xi_v, &r.u1_v, &r.u2_v}) {
      for (int j = 0; j < 3; ++j) std::fprintf(f.get(), ",%.9g", (*v)[j]);
    }
    std::fputc('\n', f.get());
  }
  if (std::ferror(f.get())) throw std::runtime_error(path + ": write failed");
}

void write_measurements_csv(const std::vector<TraceRow>& trace, const std::string& path) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "w"), &std::fclose);
  if (!f) throw std::runtime_error(path + ": cannot open for writing");
  std::fputs("t_s,q0_rad,q1_rad,q2_rad,qd0_radps,qd1_radps,qd2_radps\n", f.get());
  for (const TraceRow& r : trace) {
    std::fprintf(f.get(), "%.6f", r.t_s);
    for (const Vec3* v : {&r.meas_q_rad, &r.meas_qd_radps}) {
      for (int j = 0; j < 3; ++j) std::fprintf(f.get(), ",%.9g", (*v)[j]);
    }
    std::fputc('\n', f.get());
  }
  if (std::ferror(f.get())) throw std::runtime_error(path + ": write failed");
}

}  // namespace repetita::sil
