// MUST NOT LINK: newlib's stdio allocates (and needs _sbrk); the guard must catch an
// image that reaches it indirectly, not only a direct malloc (test mcu.no_heap.stdio).
#include <cstdio>

int main() {
  char buf[32];
  volatile double v = 1.5;
  return std::snprintf(buf, sizeof buf, "%f", v) > 0 ? 0 : 1;
}
