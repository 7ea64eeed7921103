// No heap in tick(), run time: this executable compiles the controller core itself with
// EIGEN_RUNTIME_NO_MALLOC and live asserts (NDEBUG undefined), and runs init/tick/
// reset/fault paths with Eigen::internal::set_is_malloc_allowed(false) (as Pinocchio's
// unittest/crba.cpp does), so any hidden Eigen allocation aborts. It also counts every
// malloc/calloc/realloc (linked with --wrap) and every operator new in that window,
// which catches allocations outside Eigen too.
#include <catch2/catch.hpp>

#include <Eigen/Core>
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
struct FakeHal {
  std::uint64_t t_ns = 0;
  repetita::hal::Status wait(repetita::hal::TickInfo& ti) {
    t_ns += 1000000u;
    ti.now_ns = t_ns;
    ti.measured_period_s = 1e-3f;
    return repetita::hal::Status::kOk;
  }
  repetita::hal::Status read(repetita::hal::EncoderSample& s) {
    for (int j = 0; j < kJoints; ++j) {
      s.q_rad[j] = 1.f;
      s.qd_radps[j] = 0.f;
    }
    s.timestamp_ns = t_ns;
    return repetita::hal::Status::kOk;
  }
  repetita::hal::Status write(const repetita::hal::MotorVoltages&) {
    return repetita::hal::Status::kOk;
  }
};
}  // namespace

TEST_CASE("fw no-malloc: init, tick, faults, reset and the loop allocate nothing",
          "[firmware][no-malloc]") {
  const auto table = testing::make_random_table(200, 20, 9u);
  Controller c;
  FakeHal hal;
  Measurement m{};
  float sum = 0.f;

  // Sanity of the instruments: an Eigen heap allocation is seen while allowed.
  const std::size_t before_probe = g_allocations;
  {
    Eigen::VectorXf probe(64);
    probe.setOnes();
    sum += probe.sum();
  }
  REQUIRE(g_allocations > before_probe);

  const std::size_t before = g_allocations;
  Eigen::internal::set_is_malloc_allowed(false);
  const TableError err = c.init(table.view());
  for (int k = 0; k < 500; ++k) {
    for (int j = 0; j < kJoints; ++j) {
      m.q_rad[j] = 1.f + 1e-3f * float(k % 7);
      m.qd_radps[j] = 1e-2f * float(k % 5);
    }
    m.timestamp_ns = std::uint64_t(k + 1) * 1000000u;
    sum += c.tick(m, 1e-3f).V_v[0];
  }
  sum += c.tick_without_measurement().V_v[1];
  c.reset();
  sum += c.tick(m, 1e-3f).V_v[2];
  for (int k = 0; k < 10; ++k) sum += run_one_tick(c, hal).command.V_v[0];
  Eigen::internal::set_is_malloc_allowed(true);
  const std::size_t after = g_allocations;

  REQUIRE(err == TableError::kOk);
  CHECK(after == before);
  CHECK(std::isfinite(sum));
}
