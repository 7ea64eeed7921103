// Instruction counting on QEMU with SysTick (see docs/mcu.md, "Cost per tick").
//
// Under `qemu-system-arm -icount shift=S,align=off,sleep=off` virtual time advances
// exactly 2^S ns per executed instruction, and SysTick (on the processor clock) counts
// virtual time. So a SysTick difference is an instruction count times a fixed ratio,
// which calibrate() measures on a loop of known length instead of assuming QEMU's clock
// tree. QEMU counts instructions, not cycles: no pipeline, wait states or FPU latency.
#pragma once

#include <cstdint>

namespace repetita::mcu::cost {

struct Calibration {
  std::uint32_t empty_counts;     // SysTick counts of an empty measured interval
  std::uint32_t loop_insns;       // instructions in the calibration loop
  std::uint32_t loop_counts;      // SysTick counts it took (minus empty_counts)
  // counts per instruction = loop_counts / loop_insns
};

// Starts SysTick free-running and measures. `iterations` of a 2-instruction loop
// (subs + bne), so loop_insns = 2 * iterations.
Calibration calibrate(std::uint32_t iterations = 20000u);

}  // namespace repetita::mcu::cost
