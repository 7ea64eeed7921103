// The gain-table fuzz harness (tests/fuzz/harness_table.cpp) needs only the core, so it
// is replayed here as well, linked against the firmware alone: its checked-in seeds and
// regressions (tests/fuzz/corpus/gain_table, regressions/gain_table; format-2 inputs are
// read as 3-joint format-3 tables by the harness), plus inputs built here for every
// joint count 1..7 (valid tables of each variant, a table of one count read by the
// others, the usual corruptions). tests/fuzz/replay_test.cpp replays the same files
// with every other harness; this target keeps the table harness running (and under
// ASan) without the host libraries the other harnesses need.
#include "harness.hpp"
#include "replay_support.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "repetita/firmware/testing/synthetic_table.hpp"


namespace {

namespace fs = std::filesystem;
using namespace repetita::fw;

std::vector<fs::path> inputs_of(const std::string& sub) {
  return repetita::fuzz::inputs_of(REPETITA_FUZZ_DIR, sub);
}

void run(const std::vector<std::uint8_t>& bytes) {
  repetita::fuzz::fuzz_gain_table(bytes.data(), bytes.size());
}

template <class T>
void append(std::vector<std::uint8_t>& v, const T& x) {
  const auto* p = reinterpret_cast<const std::uint8_t*>(&x);
  v.insert(v.end(), p, p + sizeof x);
}

// Harness input (format 3): flags, count byte, header, steps, ticks.
template <int N>
std::vector<std::uint8_t> input_of(const testing::OwnedTable<N>& t, std::uint8_t flags, int count_byte,
                                   int ticks) {
  std::vector<std::uint8_t> v{flags, static_cast<std::uint8_t>(count_byte)};
  append(v, t.header);
  for (const TableStep<N>& s : t.steps) append(v, s);
  for (int k = 0; k < ticks; ++k) {
    v.push_back(static_cast<std::uint8_t>(k % 8 == 5 ? 0x08u : 0x08u | static_cast<unsigned>(k % 5)));
    for (int j = 0; j < N; ++j) append(v, 1.f + 0.01f * float(j));           // q
    for (int j = 0; j < N; ++j) append(v, 0.1f * float(j % 3) - 0.1f);      // qd
    append(v, 1e-3f);                                                         // period
    for (int j = 0; j < N; ++j) append(v, 0.5f);                              // i_a
  }
  return v;
}

template <int N>
void replay_count() {
  INFO("N " << N);
  const int count_byte = N - 1;  // N = 1 + byte % 7
  for (std::uint32_t d = 0; d < 3; ++d)
    for (std::uint32_t lag = 0; lag < 3; ++lag)
      for (std::uint32_t delay = 0; delay < 2; ++delay) {
        testing::OwnedTable<N> t = testing::make_random_table<N>(8, 2, 3u + d);
        t.header.law = testing::valid_law_variant<N>(static_cast<DisturbanceEstimator>(d),
                                                     static_cast<CurrentLag>(lag), delay);
        INFO("variant " << d << " " << lag << " " << delay);
        CHECK_NOTHROW(run(input_of(t, 0x06u, count_byte, 12)));  // CRC as written
        CHECK_NOTHROW(run(input_of(t, 0x07u, count_byte + 7, 12)));  // the byte is mod 7
      }
  testing::OwnedTable<N> t = testing::make_random_table<N>(8, 2, 1u);
  // The table of N read by each other count's core (the count byte and the header disagree).
  for (int other = 0; other < 7; ++other) CHECK_NOTHROW(run(input_of(t, 0x06u, other, 4)));
  // Header says another count.
  t.header.joint_count = N == 7 ? 6u : N + 1u;
  CHECK_NOTHROW(run(input_of(t, 0x06u, count_byte, 4)));
  t.header.joint_count = N;
  // Truncated inputs: the steps and ticks are zero-padded.
  const std::vector<std::uint8_t> full = input_of(t, 0x07u, count_byte, 4);
  for (std::size_t cut : {std::size_t{0}, std::size_t{1}, std::size_t{2}, sizeof(TableHeader<N>) + 1u,
                          sizeof(TableHeader<N>) + 2u, full.size() / 2u, full.size() - 1u}) {
    const std::vector<std::uint8_t> part(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(cut));
    CHECK_NOTHROW(run(part));
  }
}

}  // namespace

TEST_CASE("fw fuzz replay: gain-table seeds and regressions through the table harness", "[firmware][fuzz]") {
  std::size_t n = 0;
  for (const std::string sub : {"corpus/gain_table", "regressions/gain_table"}) {
    for (const fs::path& p : inputs_of(sub)) {
      std::ifstream f(p, std::ios::binary);
      const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
      INFO("input " << p.string());
      CHECK_NOTHROW(run(bytes));
      ++n;
    }
  }
  CHECK(n >= 1);
}

TEST_CASE("fw fuzz replay: the table harness on built inputs of every joint count", "[firmware][fuzz]") {
  replay_count<1>();
  replay_count<2>();
  replay_count<3>();
  replay_count<4>();
  replay_count<5>();
  replay_count<6>();
  replay_count<7>();
}
