// The C/C++ run-time pieces a bare-metal image needs, written so that none of them pulls
// in stdio or the heap: exit, fault and assertion reporting over semihosting, the ABI
// hooks the compiler references (pure virtual call, static-destructor registration),
// SysTick and the stack high-water mark.
#include <cstdint>

#include "repetita/mcu/board.hpp"
#include "repetita/mcu/semihosting.hpp"
#include "repetita/mcu/writer.hpp"

extern "C" {
extern std::uint32_t __stack_bottom;
extern std::uint32_t __stack_top;
extern const std::uint32_t repetita_mcu_stack_paint;

[[noreturn]] void repetita_mcu_exit(int status);
[[noreturn]] void repetita_mcu_fault(const std::uint32_t* frame, std::uint32_t exc_return);
[[noreturn]] void __assert_func(const char* file, int line, const char* func, const char* expr);
[[noreturn]] void abort();
[[noreturn]] void __cxa_pure_virtual();
int __cxa_atexit(void (*destructor)(void*), void* arg, void* dso);
void* __dso_handle = nullptr;
}

using repetita::mcu::Writer;
namespace sh = repetita::mcu::sh;

void repetita_mcu_exit(int status) { sh::exit(status); }

// Exception frame (ARMv7-M B1.5.6): r0-r3, r12, lr, pc, xpsr. When the fault came from
// stacking onto an overflowed thread stack, the frame pointer is outside RAM and the
// frame is not read (that would fault again and lock the core up).
void repetita_mcu_fault(const std::uint32_t* frame, std::uint32_t exc_return) {
  namespace reg = repetita::mcu::reg;
  std::uint32_t ipsr;
  __asm__ volatile("mrs %0, ipsr" : "=r"(ipsr));
  const auto sp = static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(frame));
  const auto ram_lo = static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&__stack_bottom));
  const auto thread_top = static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&__stack_top));
  {
    Writer out;
    out.str("FAULT: exception ").u32(ipsr & 0x1FFu).str(" sp=0x").hex32(sp);
    if (sp >= ram_lo && sp + 32u <= ram_lo + 128u * 1024u) {
      out.str(" pc=0x").hex32(frame[6]).str(" lr=0x").hex32(frame[5]);
    } else {
      out.str(" (frame unreadable)");
    }
    out.str(" exc_return=0x").hex32(exc_return);
    out.str(" cfsr=0x").hex32(reg::scb_cfsr()).str(" hfsr=0x").hex32(reg::scb_hfsr());
    out.str(" bfar=0x").hex32(reg::scb_bfar()).str(" mmfar=0x").hex32(reg::scb_mmfar()).nl();
    if ((exc_return & 4u) != 0u && sp < ram_lo + 64u) {
      out.str("FAULT: thread stack overflow (").u32(thread_top - ram_lo).str(" B reserved)").nl();
    }
  }
  sh::exit(repetita::mcu::kExitFault);
}

// newlib's assert() and Eigen's eigen_assert() (when NDEBUG is not defined) land here.
// newlib's own __assert_func would fiprintf to stderr: stdio and malloc.
void __assert_func(const char* file, int line, const char* func, const char* expr) {
  {
    Writer out;
    out.str("ASSERTION FAILED: ").str(expr != nullptr ? expr : "?").str(" at ");
    out.str(file != nullptr ? file : "?").chr(':').i32(line);
    if (func != nullptr) out.str(" in ").str(func);
    out.nl();
  }
  sh::exit(repetita::mcu::kExitAssert);
}

// newlib's abort() raises SIGABRT through _kill/_getpid; we have neither.
void abort() {
  sh::write0("ABORT\n");
  sh::exit(repetita::mcu::kExitAbort);
}

void __cxa_pure_virtual() {
  sh::write0("ABORT: pure virtual function called\n");
  sh::exit(repetita::mcu::kExitAbort);
}

// Static objects with destructors register them here. The firmware never returns from
// main(), so they never run; registering nothing avoids newlib's atexit machinery.
int __cxa_atexit(void (*)(void*), void*, void*) { return 0; }

namespace repetita::mcu {

void systick::start_free_running() {
  reg::syst_csr() = 0u;
  reg::syst_rvr() = kMask;  // full 24-bit range
  reg::syst_cvr() = 0u;     // any write clears the counter; it reloads on the next count
  reg::syst_csr() = (1u << 2) | 1u;  // CLKSOURCE = processor clock, ENABLE; no TICKINT
}

StackUsage stack_usage() {
  const std::uint32_t* p = &__stack_bottom;
  const std::uint32_t* const top = &__stack_top;
  while (p < top && *p == repetita_mcu_stack_paint) ++p;
  const auto reserved = static_cast<std::size_t>(reinterpret_cast<std::uintptr_t>(top) -
                                                 reinterpret_cast<std::uintptr_t>(&__stack_bottom));
  const auto used = static_cast<std::size_t>(reinterpret_cast<std::uintptr_t>(top) -
                                             reinterpret_cast<std::uintptr_t>(p));
  return {used, reserved};
}

}  // namespace repetita::mcu
