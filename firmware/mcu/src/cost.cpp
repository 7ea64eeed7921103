#include "repetita/mcu/cost.hpp"

#include "repetita/mcu/board.hpp"

namespace repetita::mcu::cost {

namespace {
// Exactly 2 instructions per iteration ("subs" and a taken/not-taken "bne"), plus the
// call overhead, which the empty interval does not cover; with 20000 iterations that
// overhead (< 10 instructions) is below 0.03 %.
__attribute__((noinline)) void spin(std::uint32_t n) {
  __asm__ volatile(
      "1: subs %0, %0, #1\n\t"
      "bne 1b"
      : "+r"(n)
      :
      : "cc");
}
}  // namespace

Calibration calibrate(std::uint32_t iterations) {
  systick::start_free_running();
  Calibration c{};
  // The smallest of a few empty intervals: the cost of reading the counter itself.
  c.empty_counts = 0xFFFFFFFFu;
  for (int i = 0; i < 8; ++i) {
    const std::uint32_t a = systick::now();
    const std::uint32_t b = systick::now();
    const std::uint32_t d = systick::elapsed(a, b);
    if (d < c.empty_counts) c.empty_counts = d;
  }
  const std::uint32_t a = systick::now();
  spin(iterations);
  const std::uint32_t b = systick::now();
  const std::uint32_t d = systick::elapsed(a, b);
  c.loop_insns = 2u * iterations;
  c.loop_counts = d > c.empty_counts ? d - c.empty_counts : 0u;
  return c;
}

}  // namespace repetita::mcu::cost
