// What every repetita command-line tool shares, so that all of them behave alike:
//  - numeric options: finite and in range (CLI11's Range and PositiveNumber compare
//    with < and >, which NaN passes: `--duration nan` got through them);
//  - usage errors exit 2 with one line naming the option (CLI11_PARSE exits 105-114);
//  - an "Exit status" footer for --help;
//  - outputs written to temporaries and renamed only when the whole run succeeded,
//    never onto one of the run's inputs, never onto a directory.
// Header-only, CLI11 and the standard library only: repetita-ctrl includes it too.
#pragma once

#include <CLI/CLI.hpp>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <initializer_list>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

namespace repetita::cli {

// Exit status of a usage error or bad input, in every tool.
inline constexpr int kExitUsage = 2;

// Longest run any tool accepts (--duration), in seconds of plant time: the tools keep
// the whole trace in memory (about 200 bytes a tick, 1 000 000 ticks at 1 kHz = 200 MB).
// `--duration 1e13` ended in std::bad_alloc.
inline constexpr double kMaxDurationS = 1000.0;
// Longest wait or timeout option (seconds): an hour is far beyond any start-up.
inline constexpr double kMaxWaitS = 3600.0;

// A usage error found after parsing (a bad output path, an option combination): the
// tool prints what() on one line and exits kExitUsage.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {
inline std::string number_text(double x) {
  std::ostringstream os;
  os << x;
  return os.str();
}
}  // namespace detail

// A finite number in [lo, hi] (lo excluded when lo_open). NaN and +-inf are refused.
inline CLI::Validator finite_range(double lo, double hi, bool lo_open = false) {
  const std::string what = std::string("a finite number in ") + (lo_open ? "(" : "[") + detail::number_text(lo) +
                           ", " + detail::number_text(hi) + "]";
  return CLI::Validator(
      [lo, hi, lo_open, what](std::string& input) -> std::string {
        double v = 0.0;
        if (!CLI::detail::lexical_cast(input, v) || !std::isfinite(v) || v < lo || v > hi || (lo_open && v == lo)) {
          return "expected " + what + ", got '" + input + "'";
        }
        return {};
      },
      what.substr(2), "FINITE");
}
// 0 < x <= hi.
inline CLI::Validator finite_positive(double hi) { return finite_range(0.0, hi, true); }
// 0 <= x <= hi.
inline CLI::Validator finite_non_negative(double hi) { return finite_range(0.0, hi); }
// A duration: 0 < x <= kMaxDurationS.
inline CLI::Validator duration() { return finite_positive(kMaxDurationS); }

// "Exit status: 0 ..., 2 ..." for --help (app.footer).
inline std::string exit_status_footer(std::initializer_list<std::pair<int, const char*>> codes) {
  std::string s = "Exit status:";
  for (const auto& [code, what] : codes) s += "\n  " + std::to_string(code) + "  " + what;
  return s + "\n";  // CLI11 ends the help with the footer, without a newline
}

// Parses the command line. Returns the status to exit with (--help: 0 after printing
// it; a usage error: kExitUsage after one line "prog: --option: what"), or nullopt to
// go on.
//   if (const auto rc = repetita::cli::parse(app, argc, argv, "repetita-ctrl")) return *rc;
inline std::optional<int> parse(CLI::App& app, int argc, char** argv, const char* prog) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --help-all
    std::fprintf(stderr, "%s: %s (see --help)\n", prog, e.what());
    return kExitUsage;
  }
  return std::nullopt;
}

// Whether a and b name the same file (an existing one: same inode, through links and
// "..", else the same normalised path).
inline bool same_file(const std::filesystem::path& a, const std::filesystem::path& b) {
  std::error_code ec;
  if (std::filesystem::exists(a, ec) && std::filesystem::exists(b, ec)) {
    const bool eq = std::filesystem::equivalent(a, b, ec);
    if (!ec) return eq;
  }
  const auto ca = std::filesystem::weakly_canonical(a, ec);
  if (ec) return false;
  const auto cb = std::filesystem::weakly_canonical(b, ec);
  return !ec && ca == cb;
}

// The outputs of one run. Each output is written to a temporary beside it (same
// directory, so the rename is atomic); commit() renames them all once the run has
// succeeded; without commit() (an error, an exception) the destructor removes the
// temporaries and the directories add()/dir() created. So a failed run leaves nothing
// new behind and never half of its outputs.
//
//   repetita::cli::Outputs out("repetita-gaingen");
//   out.input("--config", config_path);
//   write_source(out.add("--out", out_path));   // writes the temporary
//   out.commit();
class Outputs {
 public:
  explicit Outputs(std::string prog) : prog_(std::move(prog)) {}
  Outputs(const Outputs&) = delete;
  Outputs& operator=(const Outputs&) = delete;
  ~Outputs() { discard(); }

  // A file the run reads: no output may be it.
  void input(const std::string& option, const std::string& path) {
    if (!path.empty()) inputs_.push_back({option, path});
  }

  // An output directory (created when missing; an existing file is refused).
  void dir(const std::string& option, const std::string& path) {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (fs::exists(path, ec) && !fs::is_directory(path, ec)) fail(option, path, "exists and is not a directory");
    make_dirs(option, fs::path(path));
  }

  // Registers the output file `path` (given by `option`) and returns the temporary to
  // write instead. Refused (UsageError): a directory, one of the inputs, another output.
  std::string add(const std::string& option, const std::string& path) { return add_impl(option, path, false); }

  // A log that other processes read while the run goes (repetita-sim --bus-log): the
  // same checks, but written in place (returns `path`) and kept when the run fails.
  std::string add_live(const std::string& option, const std::string& path) { return add_impl(option, path, true); }

  // Renames every temporary onto its output. An output whose temporary was never
  // written is an error (the run forgot it), so nothing half is committed.
  void commit() {
    namespace fs = std::filesystem;
    for (const Entry& o : outputs_) {
      std::error_code ec;
      if (!fs::is_regular_file(o.tmp, ec)) fail(o.option, o.final_path.string(), "was not written");
    }
    for (Entry& o : outputs_) {
      std::error_code ec;
      fs::rename(o.tmp, o.final_path, ec);
      if (ec) fail(o.option, o.final_path.string(), "cannot rename " + o.tmp.string() + ": " + ec.message());
      o.committed = true;
    }
    created_dirs_.clear();  // they hold outputs now
  }

  // Removes what the run made and did not commit (also done by the destructor).
  void discard() noexcept {
    namespace fs = std::filesystem;
    std::error_code ec;
    for (const Entry& o : outputs_) {
      if (!o.committed) fs::remove(o.tmp, ec);
    }
    outputs_.clear();
    // deepest first; fs::remove leaves a directory that is not empty
    for (auto it = created_dirs_.rbegin(); it != created_dirs_.rend(); ++it) fs::remove(*it, ec);
    created_dirs_.clear();
  }

 private:
  struct Entry {
    std::string option;
    std::filesystem::path final_path, tmp;
    bool committed = false;
  };

  std::string add_impl(const std::string& option, const std::string& path, bool live) {
    namespace fs = std::filesystem;
    if (path.empty()) fail(option, path, "expected a file name, got an empty one");
    const fs::path p(path);
    std::error_code ec;
    if (fs::is_directory(p, ec)) fail(option, path, "is a directory (expected a file name)");
    if (fs::exists(p, ec) && !fs::is_regular_file(p, ec)) fail(option, path, "exists and is not a regular file");
    for (const auto& [in_opt, in_path] : inputs_) {
      if (same_file(p, in_path)) fail(option, path, "is the same file as the input " + in_path + " (" + in_opt + ")");
    }
    for (const auto* list : {&outputs_, &live_}) {
      for (const Entry& o : *list) {
        if (same_file(p, o.final_path)) fail(option, path, "is the same file as the output of " + o.option);
      }
    }
    if (p.has_parent_path()) make_dirs(option, p.parent_path());
    if (live) {
      live_.push_back({option, p, p, true});
      return path;
    }
    const fs::path tmp = p.parent_path() / ("." + p.filename().string() + ".tmp-" + std::to_string(::getpid()));
    outputs_.push_back({option, p, tmp});
    return tmp.string();
  }

  [[noreturn]] void fail(const std::string& option, const std::string& path, const std::string& what) const {
    throw UsageError(prog_ + ": " + option + " " + path + ": " + what);
  }

  void make_dirs(const std::string& option, const std::filesystem::path& d) {
    namespace fs = std::filesystem;
    std::vector<fs::path> missing;
    std::error_code ec;
    for (fs::path p = d; !p.empty() && !fs::exists(p, ec); p = p.parent_path()) {
      missing.push_back(p);
      if (p == p.parent_path()) break;
    }
    for (auto it = missing.rbegin(); it != missing.rend(); ++it) {
      if (!fs::create_directory(*it, ec) && ec) {
        fail(option, d.string(), "cannot create directory " + it->string() + ": " + ec.message());
      }
      created_dirs_.push_back(*it);
    }
    if (!fs::is_directory(d, ec)) fail(option, d.string(), "is not a directory");
  }

  std::string prog_;
  std::vector<std::pair<std::string, std::string>> inputs_;
  std::vector<Entry> outputs_, live_;
  std::vector<std::filesystem::path> created_dirs_;
};

}  // namespace repetita::cli
