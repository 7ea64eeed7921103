// The loop glue run_one_tick() against a fake board: pass-through, timeouts, errors;
// for 1, 3 (the paper's arm), 6 and 7 joints.
#include <catch2/catch.hpp>

#include "repetita/firmware/loop.hpp"
#include "repetita/firmware/testing/synthetic_table.hpp"

using namespace repetita::fw;
using repetita::hal::Status;

#define FW_JOINT_COUNTS JointCount<1>, JointCount<3>, JointCount<6>, JointCount<7>

namespace {
template <int N>
struct FakeHal {
  std::uint64_t t_ns = 0;
  float period_s = 1e-3f;
  Status wait_status = Status::kOk, read_status = Status::kOk, write_status = Status::kOk;
  float written[N];
  int writes = 0;
  FakeHal() {
    for (float& v : written) v = 99.f;
  }
  Status wait(repetita::hal::TickInfo& ti) {
    t_ns += 1000000u;
    ti.now_ns = t_ns;
    ti.measured_period_s = period_s;
    return wait_status;
  }
  Status read(repetita::hal::EncoderSample<N>& s) {
    for (int j = 0; j < N; ++j) {
      s.q_rad[j] = 0.9f;
      s.qd_radps[j] = 0.1f;
    }
    s.timestamp_ns = t_ns;
    return read_status;
  }
  Status write(const repetita::hal::MotorVoltages<N>& v) {
    for (int j = 0; j < N; ++j) written[j] = v.V_v[j];
    ++writes;
    return write_status;
  }
};

// The HAL traits see the board only at its own joint count.
static_assert(repetita::hal::is_encoder_input<FakeHal<3>, 3>::value);
static_assert(repetita::hal::is_motor_output<FakeHal<3>, 3>::value);
static_assert(!repetita::hal::is_encoder_input<FakeHal<3>, 4>::value);
static_assert(!repetita::hal::is_motor_output<FakeHal<3>, 6>::value);
static_assert(repetita::hal::is_encoder_input<FakeHal<7>, 7>::value);
static_assert(repetita::hal::is_motor_output<FakeHal<1>, 1>::value);

template <int N>
repetita::fw::testing::OwnedTable<N> small_table() {
  auto t = repetita::fw::testing::make_zero_table<N>(4, 1, 1e-3f, 40.f);
  for (auto& s : t.steps)
    for (int j = 0; j < N; ++j) {
      s.q_d_rad[j] = 1.f;
      s.V_d_v[j] = 7.f;
      s.K[j * Controller<N>::kStates + j] = 10.f;
    }
  t.seal();
  return t;
}
}  // namespace

TEMPLATE_TEST_CASE("fw loop: writes the commanded voltage every tick", "[firmware]", FW_JOINT_COUNTS) {
  constexpr int N = TestType::value;
  const auto t = small_table<N>();
  Controller<N> c;
  REQUIRE(c.init(t.view()) == TableError::kOk);
  FakeHal<N> hal;
  for (int k = 0; k < 6; ++k) {
    const LoopResult<N> r = run_one_tick(c, hal);
    CHECK(r.status == Status::kOk);
    CHECK(r.command.faults == 0u);
    CHECK(r.command.phase == std::uint32_t(k % 4));
    // e = 0.1: u1 = -1; TDC: q constant and A = B = 0 here -> u2 = -P xv = 0 (P = 0).
    for (int j = 0; j < N; ++j) CHECK(hal.written[j] == r.command.V_v[j]);
    for (int j = 0; j < N; ++j) CHECK(hal.written[j] == Approx(8.0));
  }
  CHECK(hal.writes == 6);
}

TEMPLATE_TEST_CASE("fw loop: feedback timeout latches feedback_missing and writes 0 V", "[firmware]",
                   FW_JOINT_COUNTS) {
  constexpr int N = TestType::value;
  const auto t = small_table<N>();
  Controller<N> c;
  REQUIRE(c.init(t.view()) == TableError::kOk);
  FakeHal<N> hal;
  run_one_tick(c, hal);
  hal.read_status = Status::kTimeout;
  LoopResult<N> r = run_one_tick(c, hal);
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
  for (int j = 0; j < N; ++j) CHECK(hal.written[j] == Approx(8.0));
}

TEMPLATE_TEST_CASE("fw loop: HAL errors and a late tick latch faults", "[firmware]", FW_JOINT_COUNTS) {
  constexpr int N = TestType::value;
  const auto t = small_table<N>();
  for (int which = 0; which < 4; ++which) {
    Controller<N> c;
    REQUIRE(c.init(t.view()) == TableError::kOk);
    FakeHal<N> hal;
    run_one_tick(c, hal);
    std::uint32_t want = kFaultHalError;
    if (which == 0) hal.wait_status = Status::kError;
    if (which == 1) hal.read_status = Status::kError;
    if (which == 2) hal.write_status = Status::kError;
    if (which == 3) {
      hal.period_s = 2e-3f;
      want = kFaultDeadlineMissed;
    }
    INFO("N " << N << " case " << which);
    const LoopResult<N> r = run_one_tick(c, hal);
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
