// MUST NOT LINK: 1.1 MiB of constants cannot fit the 1 MiB flash (test mcu.overflow.flash).
#include <cstdint>

namespace {
const std::uint8_t g_too_big[1100u * 1024u] = {1u};
}

int main() {
  volatile std::uint32_t i = 12345u;
  return g_too_big[i];
}
