// The regular build's share of the fuzzing (issue 7): every checked-in seed
// (corpus/<target>/) and every input that once found a bug (regressions/<target>/,
// named after the finding) is fed to the same harness the fuzzer runs. A violated
// property or an unexpected exception fails the test with the file's name.
#include "harness.hpp"
#include "replay_support.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>


namespace {

namespace fs = std::filesystem;
using Harness = int (*)(const std::uint8_t*, std::size_t);

std::vector<fs::path> inputs_of(const std::string& sub) {
  return repetita::fuzz::inputs_of(REPETITA_FUZZ_DIR, sub);
}

std::size_t replay(const std::string& target, Harness h) {
  std::size_t n = 0;
  for (const std::string& sub : {"corpus/" + target, "regressions/" + target}) {
    for (const fs::path& p : inputs_of(sub)) {
      std::ifstream f(p, std::ios::binary);
      const std::vector<char> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
      INFO("input " << p.string());
      CHECK_NOTHROW(h(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
      ++n;
    }
  }
  return n;
}

}  // namespace

TEST_CASE("fuzz replay: CAN codec seeds and regressions", "[fuzz]") {
  CHECK(replay("can", repetita::fuzz::fuzz_can) >= 6);  // one seed per frame type at least
}
TEST_CASE("fuzz replay: gain-table validator seeds and regressions", "[fuzz]") {
  CHECK(replay("gain_table", repetita::fuzz::fuzz_gain_table) >= 1);
}
TEST_CASE("fuzz replay: robot TOML seeds and regressions", "[fuzz]") {
  CHECK(replay("robot", repetita::fuzz::fuzz_robot) >= 1);
}
TEST_CASE("fuzz replay: controller TOML seeds and regressions", "[fuzz]") {
  CHECK(replay("controller", repetita::fuzz::fuzz_controller) >= 1);
}
TEST_CASE("fuzz replay: scenario TOML seeds and regressions", "[fuzz]") {
  CHECK(replay("scenario", repetita::fuzz::fuzz_scenario) >= 1);
}
