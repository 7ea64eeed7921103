// The loop glue run_one_tick() against a fake board: pass-through, timeouts, errors.
#include <catch2/catch.hpp>

#include "repetita/firmware/loop.hpp"
#include "repetita/firmware/testing/synthetic_table.hpp"

using namespace repetita::fw;
using repetita::hal::Status;

namespace {
struct FakeHal {
  std::uint64_t t_ns = 0;
  float period_s = 1e-3f;
  Status wait_status = Status::kOk, read_status = Status::kOk, write_status = Status::kOk;
  float written[kJoints] = {99.f, 99.f, 99.f};
  int writes = 0;
  Status wait(repetita::hal::TickInfo& ti) {
    t_ns += 1000000u;
    ti.now_ns = t_ns;
    ti.measured_period_s = period_s;
    return wait_status;
  }
  Status read(repetita::hal::EncoderSample& s) {
    for (int j = 0; j < kJoints; ++j) {
      s.q_rad[j] = 0.9f;
      s.qd_radps[j] = 0.1f;
    }
    s.timestamp_ns = t_ns;
    return read_status;
  }
  Status write(const repetita::hal::MotorVoltages& v) {
    for (int j = 0; j < kJoints; ++j) written[j] = v.V_v[j];
    ++writes;
    return write_status;
  }
};

repetita::fw::testing::OwnedTable small_table() {
  auto t = repetita::fw::testing::make_zero_table(4, 1, 1e-3f, 40.f);
  for (auto& s : t.steps)
    for (int j = 0; j < kJoints; ++j) {
      s.q_d_rad[j] = 1.f;
      s.V_d_v[j] = 7.f;
      s.K[j * kStates + j] = 10.f;
    }
  t.seal();
  return t;
}
}  // namespace

TEST_CASE("fw loop: writes the commanded voltage every tick", "[firmware]") {
  const auto t = small_table();
  Controller c;
  REQUIRE(c.init(t.view()) == TableError::kOk);
  FakeHal hal;
  for (int k = 0; k < 6; ++k) {
    const LoopResult r = run_one_tick(c, hal);
    CHECK(r.status == Status::kOk);
    CHECK(r.command.faults == 0u);
    CHECK(r.command.phase == std::uint32_t(k % 4));
    // e = 0.1: u1 = -1; TDC: q constant and A = B = 0 here -> u2 = -P xv = 0 (P = 0).
    for (int j = 0; j < kJoints; ++j) CHECK(hal.written[j] == r.command.V_v[j]);
    CHECK(hal.written[0] == Approx(8.0));
  }
  CHECK(hal.writes == 6);
}

TEST_CASE("fw loop: feedback timeout latches feedback_missing and writes 0 V", "[firmware]") {
  const auto t = small_table();
  Controller c;
  REQUIRE(c.init(t.view()) == TableError::kOk);
  FakeHal hal;
  run_one_tick(c, hal);
  hal.read_status = Status::kTimeout;
  LoopResult r = run_one_tick(c, hal);
  CHECK(r.status == Status::kTimeout);
  CHECK(r.command.faults == kFaultFeedbackMissing);
  for (float v : hal.written) CHECK(v == 0.f);
  hal.read_status = Status::kOk;
  r = run_one_tick(c, hal);  // latched
  CHECK(r.command.faults == kFaultFeedbackMissing);
  for (float v : hal.written) CHECK(v == 0.f);
  c.reset();
  r = run_one_tick(c, hal);
  CHECK(r.command.faults == 0u);
  CHECK(hal.written[0] == Approx(8.0));
}

TEST_CASE("fw loop: HAL errors and a late tick latch faults", "[firmware]") {
  const auto t = small_table();
  for (int which = 0; which < 4; ++which) {
    Controller c;
    REQUIRE(c.init(t.view()) == TableError::kOk);
    FakeHal hal;
    run_one_tick(c, hal);
    std::uint32_t want = kFaultHalError;
    if (which == 0) hal.wait_status = Status::kError;
    if (which == 1) hal.read_status = Status::kError;
    if (which == 2) hal.write_status = Status::kError;
    if (which == 3) {
      hal.period_s = 2e-3f;
      want = kFaultDeadlineMissed;
    }
    INFO("case " << which);
    const LoopResult r = run_one_tick(c, hal);
    CHECK((c.faults() & want) != 0u);
    CHECK(r.command.faults == c.faults());
    if (which != 2) {
      for (float v : hal.written) CHECK(v == 0.f);
    }
    hal.write_status = Status::kOk;
    run_one_tick(c, hal);
    for (float v : hal.written) CHECK(v == 0.f);  // latched from here on
  }
}
