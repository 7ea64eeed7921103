#include "replay_support.hpp"

#include <algorithm>

#include "harness.hpp"

namespace repetita::fuzz {

void finding(const char* what) { throw Finding(what); }

std::vector<std::filesystem::path> inputs_of(const std::string& fuzz_dir, const std::string& sub) {
  namespace fs = std::filesystem;
  std::vector<fs::path> out;
  const fs::path dir = fs::path(fuzz_dir) / sub;
  if (!fs::is_directory(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().filename() != "README.md") out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace repetita::fuzz
