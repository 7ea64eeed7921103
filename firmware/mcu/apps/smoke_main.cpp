// Smoke image: proves the startup code and the toolchain set-up before the controller
// runs on them. Checks that .data was copied, .bss zeroed and static constructors run;
// that hard-float code runs (FPU enabled); and that fixed-size Eigen float math gives
// the known answer. Prints what it found and exits 0 only if everything holds.
#include <Eigen/Dense>
#include <cmath>
#include <cstdint>

#include "repetita/mcu/board.hpp"
#include "repetita/mcu/writer.hpp"

namespace {

// .data, .bss and a static constructor, each with a value the reset handler must produce.
volatile std::uint32_t g_data_word = 0xC0FFEE42u;
volatile std::uint32_t g_bss_words[16];
struct ConstructedAtStartup {
  ConstructedAtStartup() : marker(0x600DF00Du) {}
  volatile std::uint32_t marker;
};
ConstructedAtStartup g_constructed;

int g_failures = 0;

void check(repetita::mcu::Writer& out, bool ok, const char* what) {
  out.str(ok ? "  ok    " : "  FAIL  ").str(what).nl();
  if (!ok) ++g_failures;
}

}  // namespace

int main() {
  using repetita::mcu::Writer;
  Writer out;
  out.str("smoke: Cortex-M4F image on netduinoplus2").nl();

  check(out, g_data_word == 0xC0FFEE42u, ".data copied from flash");
  bool bss_zero = true;
  for (const auto& w : g_bss_words) bss_zero = bss_zero && w == 0u;
  check(out, bss_zero, ".bss zeroed");
  check(out, g_constructed.marker == 0x600DF00Du, "static constructor ran");

  // FPU: a value only a working single-precision unit produces (VSQRT is exact-rounded).
  volatile float two = 2.0f;
  const float root = std::sqrt(two);
  check(out, repetita::mcu::bits(root) == 0x3FB504F3u, "sqrtf(2) == 0x3fb504f3 (hard float)");

  // Fixed-size Eigen: A x = b with A SPD; exact solution x = [2/9, 1/9, 13/9].
  Eigen::Matrix3f A;
  A << 4.0f, 1.0f, 0.0f, 1.0f, 3.0f, 1.0f, 0.0f, 1.0f, 2.0f;
  const Eigen::Vector3f b(1.0f, 2.0f, 3.0f);
  const Eigen::Vector3f x = A.ldlt().solve(b);
  const Eigen::Vector3f x_exact(2.0f / 9.0f, 1.0f / 9.0f, 13.0f / 9.0f);
  const float err = (x - x_exact).cwiseAbs().maxCoeff();
  out.str("  x = [").flt(x(0)).str(", ").flt(x(1)).str(", ").flt(x(2)).str("], max error ").flt(err, 9).nl();
  check(out, err < 1e-6f, "Eigen LDLT solve of a 3x3 SPD system within 1e-6");

  // A tick-shaped product: 3x6 gain times a 6-state error.
  Eigen::Matrix<float, 3, 6> K;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 6; ++j) K(i, j) = static_cast<float>(i + 1) * 0.5f + static_cast<float>(j);
  Eigen::Matrix<float, 6, 1> e;
  e << 1.0f, -1.0f, 0.5f, -0.5f, 0.25f, -0.25f;
  const Eigen::Vector3f u = -K * e;
  // By hand: (K e)_i = (i+1)/2 * sum(e) + sum(j e_j) = 0 + (-1 + 1 - 1.5 + 1 - 1.25), so u = 1.75.
  const Eigen::Vector3f u_exact = Eigen::Vector3f::Constant(1.75f);
  check(out, (u - u_exact).cwiseAbs().maxCoeff() < 1e-6f, "3x6 gain times state");

  const auto stack = repetita::mcu::stack_usage();
  out.str("  stack high-water mark ").u32(static_cast<std::uint32_t>(stack.used_bytes));
  out.str(" B of ").u32(static_cast<std::uint32_t>(stack.reserved_bytes)).str(" B reserved").nl();
  check(out, stack.used_bytes > 0 && stack.used_bytes < stack.reserved_bytes, "stack within its reservation");

  out.str(g_failures == 0 ? "smoke: PASS" : "smoke: FAIL").nl();
  return g_failures == 0 ? repetita::mcu::kExitOk : repetita::mcu::kExitFailure;
}
