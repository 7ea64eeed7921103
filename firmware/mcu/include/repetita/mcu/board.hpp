// The few Cortex-M4 core registers the QEMU images use (ARMv7-M ARM, B3.2 and B3.3),
// the exit codes the images report, and the stack high-water mark.
#pragma once

#include <cstddef>
#include <cstdint>

namespace repetita::mcu {

// Exit statuses of the images, as seen by ctest (SYS_EXIT_EXTENDED).
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;       // a check in the image failed
inline constexpr int kExitUsage = 2;         // bad command line / input file
inline constexpr int kExitFault = 3;         // HardFault or an unexpected exception
inline constexpr int kExitAbort = 4;         // abort(), pure virtual call, heap call at run time
inline constexpr int kExitAssert = 134;      // assert() / Eigen assertion (like SIGABRT's 128+6)

namespace reg {
inline volatile std::uint32_t& at(std::uintptr_t address) {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}
// SysTick (B3.3): 24-bit down counter.
inline volatile std::uint32_t& syst_csr() { return at(0xE000E010u); }
inline volatile std::uint32_t& syst_rvr() { return at(0xE000E014u); }
inline volatile std::uint32_t& syst_cvr() { return at(0xE000E018u); }
// System control block.
inline volatile std::uint32_t& scb_vtor() { return at(0xE000ED08u); }
inline volatile std::uint32_t& scb_cfsr() { return at(0xE000ED28u); }
inline volatile std::uint32_t& scb_hfsr() { return at(0xE000ED2Cu); }
inline volatile std::uint32_t& scb_mmfar() { return at(0xE000ED34u); }
inline volatile std::uint32_t& scb_bfar() { return at(0xE000ED38u); }
inline volatile std::uint32_t& scb_cpacr() { return at(0xE000ED88u); }
}  // namespace reg

// SysTick as a free-running 24-bit down counter on the processor clock, no interrupt.
// Under QEMU with `-icount shift=S` virtual time advances 2^S ns per instruction, so
// SysTick counts follow instructions (see docs/mcu.md for the calibration).
namespace systick {
inline constexpr std::uint32_t kMask = 0x00FFFFFFu;
void start_free_running();
inline std::uint32_t now() { return reg::syst_cvr(); }
// Counts elapsed from `before` to `after` of the down counter, one wrap at most.
inline std::uint32_t elapsed(std::uint32_t before, std::uint32_t after) {
  return (before - after) & kMask;
}
}  // namespace systick

// Stack: the reset handler paints it with a pattern; the high-water mark is the lowest
// address no longer holding the pattern.
struct StackUsage {
  std::size_t used_bytes;
  std::size_t reserved_bytes;
};
StackUsage stack_usage();

}  // namespace repetita::mcu
