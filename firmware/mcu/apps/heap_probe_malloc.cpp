// MUST NOT LINK: proves the no-heap guard of firmware/mcu (test mcu.no_heap.malloc).
#include <cstdlib>

int main() {
  void* volatile p = std::malloc(16);
  std::free(p);
  return 0;
}
