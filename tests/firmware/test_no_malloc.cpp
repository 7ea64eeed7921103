// No heap in tick(), run time: this executable compiles the controller core itself with
// EIGEN_RUNTIME_NO_MALLOC and live asserts (NDEBUG undefined), and runs init/tick/
// reset/fault paths with Eigen::internal::set_is_malloc_allowed(false) (as Pinocchio's
// unittest/crba.cpp does), so any hidden Eigen allocation aborts. It also counts every
// malloc/calloc/realloc (linked with --wrap) and every operator new in that window,
// which catches allocations outside Eigen too.
//
// For every joint count 1..7 (each is its own instantiation and object file) and every
// variant of the law (disturbance paper / filtered / observer x current lag none /
// model / measured x late drive 0 / 1: each is its own instantiation of law()).
#include <catch2/catch.hpp>

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <new>
#include <random>

#include "repetita/firmware/controller.hpp"
#include "repetita/firmware/loop.hpp"
#include "repetita/firmware/testing/synthetic_table.hpp"

#ifndef EIGEN_RUNTIME_NO_MALLOC
#error "this test must be built with EIGEN_RUNTIME_NO_MALLOC"
#endif
#ifdef NDEBUG
#error "this test must be built without NDEBUG so Eigen's malloc assert is live"
#endif

namespace {
volatile std::size_t g_allocations = 0;
}

extern "C" {
void* __real_malloc(std::size_t);
void* __real_calloc(std::size_t, std::size_t);
void* __real_realloc(void*, std::size_t);
void* __wrap_malloc(std::size_t n) {
  g_allocations = g_allocations + 1;
  return __real_malloc(n);
}
void* __wrap_calloc(std::size_t a, std::size_t b) {
  g_allocations = g_allocations + 1;
  return __real_calloc(a, b);
}
void* __wrap_realloc(void* p, std::size_t n) {
  g_allocations = g_allocations + 1;
  return __real_realloc(p, n);
}
}

void* operator new(std::size_t n) {
  g_allocations = g_allocations + 1;
  if (void* p = __real_malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

using namespace repetita::fw;

namespace {
template <int N>
struct FakeHal {
  std::uint64_t t_ns = 0;
  repetita::hal::Status wait(repetita::hal::TickInfo& ti) {
    t_ns += 1000000u;
    ti.now_ns = t_ns;
    ti.measured_period_s = 1e-3f;
    return repetita::hal::Status::kOk;
  }
  repetita::hal::Status read(repetita::hal::EncoderSample<N>& s) {
    for (int j = 0; j < N; ++j) {
      s.q_rad[j] = 1.f;
      s.qd_radps[j] = 0.f;
      s.i_a[j] = 0.5f;
    }
    s.has_current = true;
    s.timestamp_ns = t_ns;
    return repetita::hal::Status::kOk;
  }
  repetita::hal::Status write(const repetita::hal::MotorVoltages<N>&) { return repetita::hal::Status::kOk; }
};

// A law variant with constants valid for it (controller_impl.hpp valid_variant()).
template <int N>
LawVariant<N> variant(DisturbanceEstimator d, CurrentLag lag, std::uint32_t delay) {
  return repetita::fw::testing::valid_law_variant<N>(d, lag, delay);
}

struct Window {
  std::size_t allocations;  // counted between set_is_malloc_allowed(false) and (true)
  int ok_ticks;             // ticks that ran the law (faults == 0)
  bool finite;
};

// init / tick / state round trip / faults / reset / the loop, all with Eigen's heap
// forbidden and every allocation counted. No Catch2 macro in the window (they allocate).
template <int N>
Window run_without_heap(const testing::OwnedTable<N>& table, TableError& err) {
  Controller<N> c;
  FakeHal<N> hal;
  hal.t_ns = 1'000'000'000u;  // after the 500 ticks below: the loop's samples are fresh
  Measurement<N> m{};
  float sum = 0.f;
  int ok_ticks = 0;
  const std::size_t before = g_allocations;
  Eigen::internal::set_is_malloc_allowed(false);
  err = c.init(table.view());
  for (int k = 0; k < 500; ++k) {
    for (int j = 0; j < N; ++j) {
      m.q_rad[j] = 1.f + 1e-3f * float(k % 7);
      m.qd_radps[j] = 1e-2f * float(k % 5);
      m.i_a[j] = 0.1f * float(k % 3);
    }
    m.has_current = true;
    m.timestamp_ns = std::uint64_t(k + 1) * 1000000u;
    const Command<N> cmd = c.tick(m, 1e-3f);
    ok_ticks += cmd.faults == 0u ? 1 : 0;
    sum += cmd.V_v[0] + cmd.V_v[N - 1];
  }
  typename Controller<N>::State s = c.state();
  s.visit_loop_state([&sum](float* v, int n) {
    for (int i = 0; i < n; ++i) sum += 0.f * v[i];
  });
  c.set_state(s);
  sum += c.tick_without_measurement().V_v[N - 1];
  c.reset();
  {
    const Command<N> cmd = c.tick(m, 1e-3f);
    ok_ticks += cmd.faults == 0u ? 1 : 0;
    sum += cmd.V_v[N > 2 ? 2 : 0];
  }
  for (int k = 0; k < 10; ++k) {
    const LoopResult<N> r = run_one_tick(c, hal);
    ok_ticks += r.command.faults == 0u ? 1 : 0;
    sum += r.command.V_v[0];
  }
  c.latch_fault(kFaultHalError);
  sum += c.tick(m, 1e-3f).V_v[0];
  Eigen::internal::set_is_malloc_allowed(true);
  const std::size_t after = g_allocations;
  return Window{after - before, ok_ticks, std::isfinite(sum)};
}

}  // namespace

TEMPLATE_TEST_CASE("fw no-malloc: init, tick, faults, reset and the loop allocate nothing",
                   "[firmware][no-malloc]", JointCount<1>, JointCount<2>, JointCount<3>, JointCount<4>,
                   JointCount<5>, JointCount<6>, JointCount<7>) {
  constexpr int N = TestType::value;
  auto table = testing::make_random_table<N>(200, 20, 9u);
  float sum = 0.f;

  // Sanity of the instruments: an Eigen heap allocation is seen while allowed.
  const std::size_t before_probe = g_allocations;
  {
    Eigen::VectorXf probe(64);
    probe.setOnes();
    sum += probe.sum();
  }
  REQUIRE(g_allocations > before_probe);
  REQUIRE(std::isfinite(sum));

  int variants = 0;
  for (DisturbanceEstimator d :
       {DisturbanceEstimator::kPaper, DisturbanceEstimator::kFiltered, DisturbanceEstimator::kObserver}) {
    for (CurrentLag lag : {CurrentLag::kNone, CurrentLag::kModel, CurrentLag::kMeasured}) {
      for (std::uint32_t delay : {0u, 1u}) {
        table.header.law = variant<N>(d, lag, delay);  // not in the data CRC
        TableError err = TableError::kOk;
        const Window w = run_without_heap<N>(table, err);
        INFO("N " << N << " disturbance " << static_cast<int>(d) << " current lag " << static_cast<int>(lag)
                  << " late drive " << delay);
        REQUIRE(err == TableError::kOk);
        CHECK(w.allocations == 0u);
        CHECK(w.ok_ticks == 500 + 1 + 10);  // the law itself ran, not only the safe path
        CHECK(w.finite);
        ++variants;
      }
    }
  }
  CHECK(variants == 18);
}
