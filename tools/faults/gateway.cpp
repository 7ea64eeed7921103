// repetita-fault-gateway: forwards every frame between the controller's bus and the
// plant's bus (two SocketCAN interfaces, e.g. vcan0 and vcan1) and injects one fault by
// rule, counting exactly what it did, so that a fault run can check that every
// injected fault is counted by the receivers (tools/faults/run, invariant I3).
//
//   repetita-fault-gateway --ctrl vcan0 --plant vcan1 --fault loss --param 0.01 --stats FILE
//
// Faults: none; loss P (each forwarded frame dropped with probability P, seeded);
// delay S (every frame forwarded S seconds late, order kept); duplicate N (every N-th
// forwarded frame per direction sent twice); babble R (a node floods the controller's
// bus with unknown-id frames 0x7E5, R per second, not forwarded); error R (R error frames per second
// on the controller's bus); burst N (once, 0.3 s into the run: the next N feedback frames
// of drive 1 dropped in a row, the lost-reading limit's test). Stops on SIGTERM/SIGINT and
// writes the statistics as JSON
// (per direction: received, forwarded, dropped, dropped_id_XXX, delayed, duplicated...).
//
// Why a gateway rather than tc netem: the qdisc sees vcan traffic only with vcan's
// echo=1 module parameter, and netem cannot duplicate or babble by CAN id; a gateway
// counts per frame what it did. Why C++ (it was a Python process): in the User-Mode
// Linux guest the Python gateway added up to 0.5 s (error frames) and 2.4 s (babble)
// of latency per frame, more than the controller's feedback timeout, so the injector
// itself caused faults. This one is a single-threaded poll() loop on raw sockets: one
// recv and one send per forwarded frame. Raw sockets rather than repetita::can::SocketCan
// because the gateway must see and send error frames and poll two sockets at once.
#include "repetita/cli/cli.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <deque>
#include <fstream>
#include <map>
#include <random>
#include <string>

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

std::uint64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000'000u + static_cast<std::uint64_t>(ts.tv_nsec);
}

// A raw CAN socket on `iface` that also receives error frames; -1 and `err` on failure.
int open_raw(const std::string& iface, std::string& err) {
  const int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) {
    err = iface + ": socket(PF_CAN): " + std::strerror(errno);
    return -1;
  }
  const can_err_mask_t mask = CAN_ERR_MASK;
  const int big = 4 << 20;  // a burst (babble) must not overflow the queue while we send
  ::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &mask, sizeof mask);
  ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &big, sizeof big);
  const unsigned index = if_nametoindex(iface.c_str());
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(index);
  if (index == 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
    err = iface + ": " + (index == 0 ? std::string("no such interface") : std::string("bind: ") + std::strerror(errno));
    ::close(fd);
    return -1;
  }
  return fd;
}

struct Direction {
  const char* name;  // "to_plant" | "to_ctrl"
  int src, dst;
  std::map<std::string, long long> count;
  std::deque<std::pair<std::uint64_t, can_frame>> pending;  // delay: (release time, frame)
  long long n = 0;
  void add(const std::string& key, long long k = 1) { count[key] += k; }
  void send(const can_frame& f) {
    // vcan never blocks for long; a full queue (ENOBUFS) is counted, not retried.
    if (::write(dst, &f, sizeof f) == static_cast<ssize_t>(sizeof f)) add("forwarded");
    else add("send_failed");
  }
};

std::string id_key(const char* what, canid_t id) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%s_id_%03x", what, static_cast<unsigned>(id & CAN_SFF_MASK));
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"repetita-fault-gateway: forwards frames between two CAN buses and injects one fault"};
  std::string ctrl_if = "vcan0", plant_if = "vcan1", fault = "none", stats_path;
  double param = 0.0;
  unsigned seed = 1;
  app.add_option("--ctrl", ctrl_if, "the controller's interface")->capture_default_str();
  app.add_option("--plant", plant_if, "the plant's interface")->capture_default_str();
  app.add_option("--fault", fault, "none | loss | delay | duplicate | babble | error | burst")
      ->check(CLI::IsMember({"none", "loss", "delay", "duplicate", "babble", "error", "burst"}))->capture_default_str();
  app.add_option("--param", param, "loss: probability; delay: seconds; duplicate: every N-th; babble/error: frames/s")
      ->check(repetita::cli::finite_non_negative(1e6))->capture_default_str();
  app.add_option("--seed", seed, "loss: random seed")->capture_default_str();
  unsigned flood_after_id = 0;
  app.add_option("--flood-after-id", flood_after_id,
                 "babble/error: start the flood when a frame with this id came from the plant's bus "
                 "(e.g. 0x701, drive 1's boot-up heartbeat); default at once")->check(CLI::Range(0u, 0x7FFu));
  app.add_option("--stats", stats_path, "statistics JSON written on exit")->required();
  app.footer(repetita::cli::exit_status_footer({{0, "stopped by SIGTERM/SIGINT, statistics written"},
                                                {1, "a bus or I/O error"},
                                                {2, "usage error or bad argument, one line on stderr"}}));
  if (const auto rc = repetita::cli::parse(app, argc, argv, "repetita-fault-gateway")) return *rc;
  if (fault == "loss" && param > 1.0) {
    std::fprintf(stderr, "repetita-fault-gateway: --param: expected a probability in [0, 1] for loss, got %g\n", param);
    return 2;
  }
  if ((fault == "duplicate" || fault == "babble" || fault == "error" || fault == "burst") && param < 1.0) {
    std::fprintf(stderr, "repetita-fault-gateway: --param: expected >= 1 for %s, got %g\n", fault.c_str(), param);
    return 2;
  }

  // The statistics file through a temporary renamed at the end (checked before the run).
  repetita::cli::Outputs outputs("repetita-fault-gateway");
  std::string stats_tmp;
  try {
    stats_tmp = outputs.add("--stats", stats_path);
  } catch (const repetita::cli::UsageError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
  std::string err;
  const int ctrl = open_raw(ctrl_if, err);
  const int plant = ctrl < 0 ? -1 : open_raw(plant_if, err);
  if (ctrl < 0 || plant < 0) {
    std::fprintf(stderr, "repetita-fault-gateway: %s\n", err.c_str());
    return 2;
  }
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);

  Direction dirs[2] = {{"to_plant", ctrl, plant, {}, {}, 0}, {"to_ctrl", plant, ctrl, {}, {}, 0}};
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const bool flood = fault == "babble" || fault == "error";
  constexpr long long kBurstAfter = 300;  // drive 1 feedback frames before the burst
  long long burst_seen = 0;
  const std::uint64_t flood_period_ns = flood ? static_cast<std::uint64_t>(1e9 / param) : 0;
  const std::uint64_t delay_ns = fault == "delay" ? static_cast<std::uint64_t>(param * 1e9) : 0;
  std::uint64_t next_flood = now_ns();
  bool flooding = flood && flood_after_id == 0;
  long long flood_sent = 0, flood_failed = 0;
  can_frame flood_frame{};
  if (fault == "babble") {
    flood_frame.can_id = 0x7E5;  // no node of the protocol uses it
    flood_frame.len = 8;
  } else if (fault == "error") {
    // CAN_ERR_CRTL | CAN_ERR_PROT (class bits), as can-utils' cansend 20000004#0004...
    flood_frame.can_id = CAN_ERR_FLAG | CAN_ERR_CRTL | CAN_ERR_PROT;
    flood_frame.len = CAN_ERR_DLC;
    flood_frame.data[1] = CAN_ERR_CRTL_RX_WARNING;
  }
  // The flood goes out on the forwarding socket itself, which does not hear its own
  // frames (CAN_RAW_RECV_OWN_MSGS off): it stays on the controller's bus. Forwarding it
  // to the plant's bus too was tried: every frame costs ~10 syscalls across the five
  // processes of the one-CPU User-Mode Linux guest, which then ran ~1 lockstep tick/s
  // and overflowed both nodes' socket queues -- a limit of the emulator, not a result.

  pollfd pfd[2] = {{ctrl, POLLIN, 0}, {plant, POLLIN, 0}};
  while (g_stop == 0) {
    std::uint64_t t = now_ns();
    std::uint64_t wake = t + 50'000'000u;  // re-check the stop flag
    for (Direction& d : dirs) {
      while (!d.pending.empty() && d.pending.front().first <= t) {
        d.send(d.pending.front().second);
        d.pending.pop_front();
      }
      if (!d.pending.empty()) wake = std::min(wake, d.pending.front().first);
    }
    if (flooding) {
      // Catch up at most a few frames after a stall rather than bursting the backlog.
      for (int burst = 0; next_flood <= t && burst < 4; ++burst) {
        if (::write(ctrl, &flood_frame, sizeof flood_frame) == static_cast<ssize_t>(sizeof flood_frame)) ++flood_sent;
        else ++flood_failed;
        next_flood += flood_period_ns;
      }
      if (next_flood + 4 * flood_period_ns < t) next_flood = t;
      wake = std::min(wake, next_flood);
    }
    const std::uint64_t left_ns = wake > t ? wake - t : 0;
    const timespec ts{static_cast<time_t>(left_ns / 1'000'000'000u), static_cast<long>(left_ns % 1'000'000'000u)};
    const int r = ::ppoll(pfd, 2, &ts, nullptr);
    if (r < 0) {
      if (errno == EINTR) continue;
      std::fprintf(stderr, "repetita-fault-gateway: ppoll: %s\n", std::strerror(errno));
      return 1;
    }
    t = now_ns();
    for (int i = 0; i < 2; ++i) {
      if (!(pfd[i].revents & POLLIN)) continue;
      Direction& d = dirs[i];
      // Drain what is queued (bounded, so the other direction is not starved).
      for (int k = 0; k < 64; ++k) {
        can_frame f{};
        const ssize_t n = ::recv(d.src, &f, sizeof f, MSG_DONTWAIT);
        if (n != static_cast<ssize_t>(sizeof f)) break;
        if (f.can_id & CAN_ERR_FLAG) {
          d.add("error_frames_seen");
          continue;
        }
        ++d.n;
        d.add("received");
        if (flood && !flooding && i == 1 && (f.can_id & CAN_SFF_MASK) == flood_after_id) {
          flooding = true;
          next_flood = t;
        }
        // burst: drive 1's feedback (0x181) from the plant, 300 frames (0.3 s) in
        const bool burst_frame = fault == "burst" && i == 1 && (f.can_id & CAN_SFF_MASK) == 0x181u &&
                                 ++burst_seen > kBurstAfter && burst_seen <= kBurstAfter + static_cast<long long>(param);
        if ((fault == "loss" && uniform(rng) < param) || burst_frame) {
          d.add("dropped");
          d.add(id_key("dropped", f.can_id));
          continue;
        }
        if (fault == "delay") {
          d.pending.emplace_back(t + delay_ns, f);
          d.add("delayed");
          continue;
        }
        d.send(f);
        if (fault == "duplicate" && d.n % static_cast<long long>(param) == 0) {
          d.send(f);
          d.add("duplicated");
          d.add(id_key("duplicated", f.can_id));
        }
      }
    }
  }
  for (Direction& d : dirs) {
    for (const auto& p : d.pending) d.send(p.second);  // a delayed frame is late, not lost
    d.pending.clear();
  }

  nlohmann::json j;
  j["fault"] = fault;
  j["param"] = param;
  j["seed"] = seed;
  for (const Direction& d : dirs) j[d.name] = d.count;
  if (flood) {
    const std::string key = fault == "babble" ? "babble_frames" : "error_frames";
    j["to_ctrl"][key] = flood_sent;
    j["to_ctrl"][key + "_send_failed"] = flood_failed;
  }
  std::ofstream out(stats_tmp);
  out << j.dump(2) << "\n";
  out.close();
  try {
    if (out) outputs.commit();
  } catch (const repetita::cli::UsageError&) {
    out.setstate(std::ios::failbit);
  }
  if (!out) {
    std::fprintf(stderr, "repetita-fault-gateway: --stats %s: cannot write\n", stats_path.c_str());
    return 1;
  }
  ::close(ctrl);
  ::close(plant);
  return 0;
}
