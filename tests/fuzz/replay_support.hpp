// What the replay tests share (tests/fuzz/replay_test.cpp, tests/firmware/
// fuzz_table_replay.cpp): the harnesses' finding() throws Finding here (the fuzzer's own
// build aborts instead, finding_abort.cpp), and the checked-in inputs of one folder.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace repetita::fuzz {

struct Finding : std::logic_error {
  using std::logic_error::logic_error;
};

// The files of <fuzz dir>/<sub> (corpus/<target>, regressions/<target>), sorted; none
// when the folder does not exist.
std::vector<std::filesystem::path> inputs_of(const std::string& fuzz_dir, const std::string& sub);

}  // namespace repetita::fuzz
