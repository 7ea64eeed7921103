// Round trip of one 8-byte frame between two processes' worth of sockets on vcan0:
// this thread sends, an echo thread answers on another id. Run through tools/with-vcan:
//   tools/with-vcan build/<dir>/bin/bench_can_roundtrip
// (under User-Mode Linux here: figures are for functional testing, not real-time claims.)
#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

#include "repetita/can/socketcan.hpp"

using repetita::can::monotonic_now_ns;
using repetita::can::SocketCan;
using repetita::can::SocketCanOptions;
using repetita::hal::CanFrame;
using repetita::hal::Status;

static void BM_VcanRoundTrip(benchmark::State& state) {
  SocketCanOptions to_echo, to_main;
  to_echo.receive_ids = {0x080};
  to_main.receive_ids = {0x181};
  SocketCan main_sock("vcan0", to_main);
  SocketCan echo_sock("vcan0", to_echo);
  std::atomic<bool> stop{false};
  std::thread echo([&] {
    CanFrame f{};
    while (!stop.load(std::memory_order_relaxed)) {
      if (echo_sock.receive(f, monotonic_now_ns() + 20000000) == Status::kOk) {
        f.id = 0x181;
        f.len = 8;
        echo_sock.send(f);
      }
    }
  });
  CanFrame out{};
  out.id = 0x080;
  out.len = 1;
  CanFrame in{};
  std::uint64_t lost = 0;
  std::vector<double> rtt_us;
  rtt_us.reserve(static_cast<std::size_t>(state.max_iterations));
  for (auto _ : state) {
    out.data[0] = static_cast<std::uint8_t>(out.data[0] + 1);
    const std::uint64_t t0 = monotonic_now_ns();
    main_sock.send(out);
    if (main_sock.receive(in, t0 + 100000000) != Status::kOk) ++lost;
    rtt_us.push_back(static_cast<double>(monotonic_now_ns() - t0) * 1e-3);
  }
  stop = true;
  echo.join();
  state.counters["lost"] = static_cast<double>(lost);
  if (!rtt_us.empty()) {
    std::sort(rtt_us.begin(), rtt_us.end());
    const auto at = [&](double q) { return rtt_us[static_cast<std::size_t>(q * static_cast<double>(rtt_us.size() - 1))]; };
    state.counters["p50_us"] = at(0.5);
    state.counters["p99_us"] = at(0.99);
    state.counters["max_us"] = rtt_us.back();
  }
}
BENCHMARK(BM_VcanRoundTrip)->UseRealTime()->Unit(benchmark::kMicrosecond)->Iterations(2000);

BENCHMARK_MAIN();
