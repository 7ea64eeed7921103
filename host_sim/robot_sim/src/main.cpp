// repetita-sim: the simulated robot (a joint drive per joint of the scenario's robot,
// sharing the true plant) as CAN nodes on a SocketCAN interface, classic or CAN FD as the
// controller configuration's [bus] kind says. Runs until the controller stops it (NMT stop or its
// heartbeat "stopped"), --duration is reached, or the controller is lost (every drive's
// watchdog tripped and no SYNC for --idle-exit-s). Writes the plant truth to
// DIR/trace.csv and DIR/summary.json (same keys as repetita-sil), DIR/sim_stats.json
// (frame counters, end reason) and DIR/events.log, through temporaries renamed at the
// end (repetita/cli/cli.hpp). Exit status: see --help (the footer).
#include "repetita/can/protocol_fd.hpp"
#include "repetita/can/socketcan.hpp"
#include "repetita/cli/cli.hpp"
#include "repetita/model/robot.hpp"
#include "repetita/model/toml_fields.hpp"
#include "repetita/robot_sim/robot_sim.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <csignal>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include <time.h>

namespace {

volatile std::sig_atomic_t g_signal = 0;
void on_signal(int s) { g_signal = s; }

std::uint64_t realtime_now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000'000u + static_cast<std::uint64_t>(ts.tv_nsec);
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot open for writing");
  f << text;
  if (!f) throw std::runtime_error(path + ": write failed");
}

}  // namespace

int main(int argc, char** argv) {
  namespace rs = repetita::robot_sim;
  CLI::App app{"repetita-sim: the simulated robot (one joint drive per joint + true plant) on a CAN or CAN FD bus"};
  std::string iface = "vcan0", scenario_path, out_dir, mode = "lockstep", controller;
  double duration_s = -1.0;
  rs::Options opt;
  app.add_option("--iface", iface, "CAN interface")->capture_default_str();
  app.add_option("--scenario", scenario_path, "scenario TOML (gains/sim*.toml)")->required();
  app.add_option("--out", out_dir, "output directory")->required();
  app.add_option("--mode", mode, "lockstep | realtime")->check(CLI::IsMember({"lockstep", "realtime"}))->capture_default_str();
  app.add_option("--controller", controller, "controller TOML replacing the scenario's (trajectory for the error)");
  app.add_option("--duration", duration_s, "stop after this many seconds of SYNC ticks (default: when the controller stops)")
      ->check(repetita::cli::duration());
  app.add_option("--watchdog-s", opt.watchdog_s, "drive watchdog: no valid command for this long -> 0 V")
      ->check(repetita::cli::finite_positive(repetita::cli::kMaxWaitS))->capture_default_str();
  app.add_option("--voltage-limit-v", opt.voltage_limit_v,
                 "the drives' voltage limit: a command beyond it is clamped, counted and reported (EMCY 0x8612)")
      ->check(repetita::cli::finite_range(0.001, 1000.0))->capture_default_str();
  app.add_option("--heartbeat-consumer-s", opt.heartbeat_consumer_s,
                 "no controller heartbeat for this long -> 0 V, EMCY 0x8130 (0 = not watched)")
      ->check(repetita::cli::finite_non_negative(repetita::cli::kMaxWaitS))->capture_default_str();
  app.add_option("--max-missed-commands", opt.max_missed_commands,
                 "SYNC periods in a row without a command that a drive bridges with the last one (-1 = not counted)")
      ->check(CLI::Range(-1, 1000))->capture_default_str();
  app.add_option("--position-margin-rad", opt.position_margin_rad,
                 "a joint this far outside the true robot file's limits turns its drive off (EMCY 0xFF10)")
      ->check(repetita::cli::finite_non_negative(10.0))->capture_default_str();
  app.add_option("--idle-exit-s", opt.idle_exit_s, "exit when every drive is off and no SYNC came for this long")
      ->check(repetita::cli::finite_positive(repetita::cli::kMaxWaitS))->capture_default_str();
  app.add_option("--time-scale", opt.time_scale, "real time: wall seconds per plant second (as repetita-ctrl)")
      ->check(repetita::cli::finite_range(1e-3, 1e3))->capture_default_str();
  std::string bus_log;
  app.add_option("--bus-log", bus_log, "also log every frame this node sends or receives, candump -L format "
                 "(faster than a candump process in UML; error/RTR/29-bit frames are counted, not logged)");
  app.add_option("--inject-every", opt.inject_every, "test: every N ticks drive 1 also sends a stale and a repeated feedback with a wrong position")
      ->check(CLI::Range(0, 1'000'000))->capture_default_str();
  app.footer(repetita::cli::exit_status_footer(
      {{0, "the controller stopped the run (or --duration reached)"},
       {1, "a bus or I/O error"},
       {2, "usage error or bad input (scenario, controller, --out), one line on stderr"},
       {3, "ended without a controller stop (controller lost, or a signal)"},
       {5, "the plant state became non-finite: the run ended there (summary.json plant_non_finite_t_s)"}}));
  if (const auto rc = repetita::cli::parse(app, argc, argv, "repetita-sim")) return *rc;
  opt.realtime = mode == "realtime";

  try {
    // The scenario's robot gives the joint count (as repetita-sil), the controller
    // configuration the bus kind ([bus] kind: classic, or fd for the broadcast command).
    const int joint_count = repetita::scenario::scenario_joint_count(scenario_path);
    return repetita::model::with_joint_count(scenario_path, joint_count, [&](auto count) -> int {
    constexpr int N = decltype(count)::value;
    const auto sc = repetita::scenario::load_scenario<N>(scenario_path);
    // The trajectory only, not the whole gain table (see ControllerInfo): start-up in
    // a loaded UML guest is what a babbling node delayed past the controller's wait.
    const auto info = rs::load_controller_info_n<N>(controller.empty() ? sc.controller_config : controller);
    if (duration_s >= 0) {
      opt.max_ticks = std::llround(duration_s / info.sigma_s) + 1;
    }
    repetita::cli::Outputs outputs("repetita-sim");
    outputs.input("--scenario", scenario_path);
    outputs.input("--controller", controller.empty() ? sc.controller_config : controller);
    outputs.dir("--out", out_dir);
    const std::string trace_tmp = outputs.add("--out", out_dir + "/trace.csv");
    const std::string summary_tmp = outputs.add("--out", out_dir + "/summary.json");
    const std::string stats_tmp = outputs.add("--out", out_dir + "/sim_stats.json");
    const std::string events_tmp = outputs.add("--out", out_dir + "/events.log");
    // tools/hil reads the bus log while the run goes: written in place
    if (!bus_log.empty()) outputs.add_live("--bus-log", bus_log);
    // No receive filter: every frame is classified by the codec so that unknown ids,
    // wrong lengths and bad values are counted, not silently filtered by the kernel.
    repetita::can::SocketCanOptions so;
    // FD: every frame comes back (fd_frames_only off) for the FD codec to check, so a
    // classic frame, no BRS or a bad length is counted in sim_stats.json frames.fd_*.
    so.fd = info.fd;
    so.fd_frames_only = false;
    // Lockstep: the feedback to a SYNC (and any heartbeat) leaves in one sendmmsg when
    // the loop next reads the bus (issue 17). Real time: each frame when it is made.
    so.batch_sends = !opt.realtime;
    std::string err;
    auto bus = repetita::can::SocketCan::open(iface, so, err);
    if (!bus) {
      std::fprintf(stderr, "repetita-sim: %s\n", err.c_str());
      return 2;
    }
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> log(nullptr, &std::fclose);
    if (!bus_log.empty()) {
      log.reset(std::fopen(bus_log.c_str(), "w"));
      if (!log) {
        std::fprintf(stderr, "repetita-sim: --bus-log %s: cannot open for writing\n", bus_log.c_str());
        return 2;
      }
      std::setvbuf(log.get(), nullptr, _IOFBF, 1 << 20);
    }
    auto log_frame = [&](std::uint64_t realtime_ns, const auto& f) {
      if (log) std::fprintf(log.get(), "%s\n", repetita::can::candump_line(realtime_ns, iface, f).c_str());
    };
    // Syscalls cost ~70 us each in a User-Mode Linux guest (clock_gettime included: no
    // vDSO there), so the loop reuses the transport's receive times instead of reading
    // the clocks again: frames sent in answer to a frame are logged at its kernel time.
    std::uint64_t answer_realtime_ns = 0;
    rs::RobotSimN<N> sim(sc, info, opt, [&](const repetita::hal::CanFrame& f) {
      repetita::hal::Status st;
      if (info.fd) {  // the classic payload as an FD frame with BRS
        repetita::hal::CanFdFrame g{};
        repetita::can::to_fd(f, g);
        st = bus->send(g);
        if (st == repetita::hal::Status::kOk && log) log_frame(answer_realtime_ns != 0 ? answer_realtime_ns : realtime_now_ns(), g);
        return st;
      }
      st = bus->send(f);
      if (st == repetita::hal::Status::kOk && log) {
        log_frame(answer_realtime_ns != 0 ? answer_realtime_ns : realtime_now_ns(), f);
      }
      return st;
    });
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    using repetita::can::monotonic_now_ns;
    sim.start(monotonic_now_ns());
    int status = 0;
    while (sim.end() == rs::End::kRunning && g_signal == 0) {
      repetita::hal::CanFrame f{};
      repetita::hal::CanFdFrame fd{};
      repetita::can::RxInfo rx;
      const auto st = info.fd ? bus->receive(fd, sim.next_deadline_ns(), rx) : bus->receive(f, sim.next_deadline_ns(), rx);
      const std::uint64_t now = st == repetita::hal::Status::kOk ? rx.monotonic_ns : monotonic_now_ns();
      if (st == repetita::hal::Status::kOk) {
        answer_realtime_ns = rx.kernel_time_ns;
        const std::uint64_t rt = rx.kernel_time_ns != 0 ? rx.kernel_time_ns : realtime_now_ns();
        if (info.fd) {
          if (log) log_frame(rt, fd);
          sim.on_fd_frame(fd, now);
        } else {
          if (log) log_frame(rt, f);
          sim.on_frame(f, now);
        }
        answer_realtime_ns = 0;
      } else if (st == repetita::hal::Status::kError) {
        std::fprintf(stderr, "repetita-sim: %s\n", bus->last_error().c_str());
        status = 1;
        break;
      }
      sim.poll(now);
    }
    bus->flush();
    const rs::End end = sim.end();
    if (status == 0 && (g_signal != 0 || end == rs::End::kControllerLost)) status = 3;
    if (end == rs::End::kPlantNonFinite) status = repetita::trace::kExitPlantNonFinite;

    const auto run = sim.finish();
    repetita::trace::write_trace_csv(run.trace, trace_tmp);
    repetita::trace::write_summary_json(run.summary, summary_tmp);
    const auto& c = sim.counters();
    const auto& bs = bus->stats();
    nlohmann::json j;
    j["end"] = g_signal != 0 ? std::string("signal") : std::string(rs::end_name(end));
    j["mode"] = mode;
    j["ticks"] = run.summary.ticks;
    j["watchdog_s"] = opt.watchdog_s;
    j["frames"] = {{"syncs", c.syncs}, {"sync_lost", c.sync_lost}, {"sync_repeated", c.sync_repeated},
                   {"syncs_not_operational", c.syncs_not_operational},
                   {"commands_applied", c.commands_applied}, {"commands_repeated", c.commands_repeated},
                   {"commands_stale", c.commands_stale}, {"commands_not_operational", c.commands_not_operational},
                   {"bad_unknown_id", c.bad_unknown_id}, {"bad_length", c.bad_length}, {"bad_value", c.bad_value},
                   {"other_frames", c.other_frames}, {"feedback_encode_failed", c.feedback_encode_failed},
                   {"send_failed", c.send_failed}, {"injected", c.injected}, {"controller_emcy", c.controller_emcy},
                   {"commands_over_limit", c.commands_over_limit}, {"commands_missed", c.commands_missed},
                   {"id_collisions", c.id_collisions}, {"position_limit_trips", c.position_limit_trips},
                   {"fd_not_fd", c.fd_not_fd}, {"fd_no_brs", c.fd_no_brs}, {"fd_bad_length", c.fd_bad_length},
                   {"fd_commands", c.fd_commands}};
    j["bus"] = info.fd ? "fd" : "classic";
    j["joints"] = N;
    j["watchdog_trips"] = c.watchdog_trips;
    j["heartbeat_losses"] = c.heartbeat_losses;
    j["voltage_limit_v"] = opt.voltage_limit_v;
    j["socket"] = {{"tx_frames", bs.tx_frames}, {"tx_failed", bs.tx_failed}, {"rx_frames", bs.rx_frames},
                   {"rx_error_frames", bs.rx_error_frames}, {"rx_ignored", bs.rx_ignored}, {"rx_dropped", bs.rx_dropped},
                   {"rx_not_fd", bs.rx_not_fd}, {"rx_no_brs", bs.rx_no_brs}, {"rx_bad_fd_length", bs.rx_bad_fd_length}};
    write_text(stats_tmp, j.dump(2) + "\n");
    write_text(events_tmp, sim.events());
    if (log && std::fflush(log.get()) != 0) throw std::runtime_error(bus_log + ": write failed");
    outputs.commit();
    const auto& s = run.summary;
    std::string max_e;
    for (int i = 0; i < N; ++i) {
      char b[32];
      std::snprintf(b, sizeof b, "%s%.3g", i == 0 ? "" : ", ", s.max_abs_error_rad[i]);
      max_e += b;
    }
    std::printf("repetita-sim: %s after %lld ticks: plant max|e| = [%s] rad; bad frames %llu "
                "(unknown id %llu, length %llu, value %llu, error frames %llu), stale/repeated commands %llu/%llu, "
                "watchdog trips %llu\n",
                j["end"].get<std::string>().c_str(), s.ticks, max_e.c_str(),
                static_cast<unsigned long long>(c.bad_unknown_id + c.bad_length + c.bad_value + bs.rx_error_frames +
                                                bs.rx_ignored + c.fd_not_fd + c.fd_no_brs + c.fd_bad_length),
                static_cast<unsigned long long>(c.bad_unknown_id), static_cast<unsigned long long>(c.bad_length),
                static_cast<unsigned long long>(c.bad_value), static_cast<unsigned long long>(bs.rx_error_frames),
                static_cast<unsigned long long>(c.commands_stale), static_cast<unsigned long long>(c.commands_repeated),
                static_cast<unsigned long long>(c.watchdog_trips));
    if (status == 3) std::fprintf(stderr, "repetita-sim: ended without a controller stop (%s)\n", j["end"].get<std::string>().c_str());
    if (status == repetita::trace::kExitPlantNonFinite)
      std::fprintf(stderr, "repetita-sim: the plant state became non-finite after %lld ticks; the run ended there "
                   "(summary.json: plant_non_finite_t_s)\n", s.ticks);
    return status;
    });
  } catch (const repetita::config::ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const repetita::cli::UsageError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "repetita-sim: %s\n", e.what());
    return 1;
  }
}
