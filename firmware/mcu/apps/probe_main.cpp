// Probe image for the run-time's failure paths, driven by the semihosting command line
// (QEMU: `-append "<what> [n]"`). Each case must reach ctest as a distinct exit status:
//   exit N      return N from main()                     -> N (SYS_EXIT_EXTENDED)
//   assert      a failing assert()                        -> 134, message with file:line
//   fault       load from unmapped memory (BusFault)      -> 3, FAULT report
//   stack       unbounded recursion through the stack     -> 3: the stack sits at the
//               bottom of RAM, so it overflows into unmapped memory and faults
//   calib       prints the SysTick calibration (run it under -icount)      -> 0
#undef NDEBUG  // this file tests the assertion path, in every build type
#include <cassert>
#include <cstdint>
#include <cstring>

#include "repetita/mcu/board.hpp"
#include "repetita/mcu/cost.hpp"
#include "repetita/mcu/semihosting.hpp"
#include "repetita/mcu/writer.hpp"

namespace {

// The word after the image name on the command line; empty if none.
const char* next_word(const char* s) {
  while (*s != '\0' && *s != ' ') ++s;
  while (*s == ' ') ++s;
  return s;
}

bool starts_with(const char* s, const char* word) {
  const std::size_t n = std::strlen(word);
  return std::strncmp(s, word, n) == 0 && (s[n] == '\0' || s[n] == ' ');
}

int parse_int(const char* s) {
  int v = 0;
  while (*s >= '0' && *s <= '9') v = v * 10 + (*s++ - '0');
  return v;
}

// Not tail-recursive: each level keeps a live frame (the volatile array). The limit is
// far beyond what 128 KiB hold; volatile so the compiler cannot prove anything about it.
volatile std::uint32_t g_depth_limit = 0xFFFFFFFFu;
__attribute__((noinline)) std::uint32_t recurse(std::uint32_t depth) {
  if (depth >= g_depth_limit) return 0u;
  volatile std::uint32_t frame[16];
  for (auto& w : frame) w = depth;
  return frame[depth % 16] + recurse(depth + 1);
}

}  // namespace

int main() {
  using repetita::mcu::Writer;
  char cmdline[128];
  if (!repetita::mcu::sh::get_cmdline(cmdline, sizeof cmdline)) {
    repetita::mcu::sh::write0("probe: no command line\n");
    return repetita::mcu::kExitUsage;
  }
  const char* what = next_word(cmdline);
  Writer out;
  out.str("probe: ").str(what).nl();
  out.flush();

  if (starts_with(what, "exit")) return parse_int(next_word(what));
  if (starts_with(what, "assert")) {
    volatile int answer = 41;
    assert(answer == 42);
    return repetita::mcu::kExitOk;  // not reached
  }
  if (starts_with(what, "fault")) {
    // Nothing is mapped at 0x30000000 on the STM32F405.
    const std::uint32_t value = repetita::mcu::reg::at(0x30000000u);
    out.str("probe: read ").hex32(value).str(" from unmapped memory without a fault").nl();
    return repetita::mcu::kExitFailure;
  }
  if (starts_with(what, "stack")) {
    out.str("probe: recursion returned ").u32(recurse(0)).nl();
    return repetita::mcu::kExitFailure;
  }
  if (starts_with(what, "calib")) {
    const auto c = repetita::mcu::cost::calibrate();
    out.str("probe: calib empty_counts=").u32(c.empty_counts).str(" loop_insns=").u32(c.loop_insns);
    out.str(" loop_counts=").u32(c.loop_counts).nl();
    return c.loop_counts > 0u ? repetita::mcu::kExitOk : repetita::mcu::kExitFailure;
  }
  out.str("probe: unknown case; expected exit N | assert | fault | stack | calib").nl();
  return repetita::mcu::kExitUsage;
}
