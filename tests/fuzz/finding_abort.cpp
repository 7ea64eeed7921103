// finding() for the libFuzzer executables: print and abort, so libFuzzer reports a
// crash and writes the input to crash-<sha1>.
#include "harness.hpp"

#include <cstdio>
#include <cstdlib>

namespace repetita::fuzz {
void finding(const char* what) {
  std::fprintf(stderr, "FUZZ FINDING: %s\n", what);
  std::abort();
}
}  // namespace repetita::fuzz
