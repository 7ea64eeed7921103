// Must NOT link: a translation unit that uses the heap, linked into the firmware link
// guard exactly like link_guard_main.cpp. The test fw_link_guard_rejects_heap builds
// it and expects an undefined reference to a __wrap_ symbol; if this ever links, the
// guard has stopped guarding. The pointer goes through a volatile global so the
// compiler cannot elide the new/delete pair (C++14 allows that).
#include "repetita/firmware/controller.hpp"

namespace {
repetita::fw::Controller<3>* volatile g_escape = nullptr;
}

int main(int argc, char**) {
  g_escape = new repetita::fw::Controller<3>();  // heap: operator new
  const int r = static_cast<int>(g_escape->faults()) + argc;
  delete g_escape;
  return r == 0 ? 0 : 1;
}
