// libFuzzer entry point; REPETITA_FUZZ_FN names the harness (tests/fuzz/CMakeLists.txt).
#include "harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return repetita::fuzz::REPETITA_FUZZ_FN(data, size);
}
