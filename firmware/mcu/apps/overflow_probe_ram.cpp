// MUST NOT LINK: 120 KiB of .bss plus the 8 KiB thread stack and the 2 KiB handler stack
// exceed the 128 KiB of RAM (test mcu.overflow.ram).
#include <cstdint>

namespace {
volatile std::uint8_t g_too_big[120u * 1024u];
}

int main() {
  volatile std::uint32_t i = 12345u;
  g_too_big[i] = 1u;
  return g_too_big[i + 1u];
}
