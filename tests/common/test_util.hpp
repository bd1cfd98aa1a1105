#pragma once
// Helpers every test suite needs (scratch folders cleaned up after a passing run, whole-file reads and writes, the
// message of an expected InputError, shell commands and their output), in one place: include "common/test_util.hpp".
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <system_error>

#include "radiomap/error.hpp"

namespace test_util {

namespace detail {
/// The suites' scratch folders of this test process, removed when it exits with every test passed (a failed test
/// keeps them for a look: its messages name the paths in them). Static destruction runs after RUN_ALL_TESTS
/// returned; gtest's UnitTest is never destroyed.
struct ScratchFolders {
  std::map<std::string, std::filesystem::path> by_suite;
  ~ScratchFolders() {
    if (::testing::UnitTest::GetInstance()->Failed()) return;
    std::error_code ec;
    for (const auto& kv : by_suite) std::filesystem::remove_all(kv.second, ec);
  }
};
inline ScratchFolders& scratch_folders() {
  static ScratchFolders f;
  return f;
}
}  // namespace detail

/// The suite's scratch folder, <tmp>/radiomap_test_<suite>_<pid> (one per test process: ctest runs each test in its
/// own), emptied at its first use in the process and removed at exit when every test passed.
inline const std::filesystem::path& suite_dir(const std::string& suite) {
  auto& dirs = detail::scratch_folders().by_suite;
  auto it = dirs.find(suite);
  if (it == dirs.end()) {
    const std::filesystem::path d =
        std::filesystem::temp_directory_path() / ("radiomap_test_" + suite + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(d);
    std::filesystem::create_directories(d);
    it = dirs.emplace(suite, d).first;
  }
  return it->second;
}

/// A fresh, empty scratch folder: suite_dir(suite)[/<name>] (emptied first if it exists).
inline std::filesystem::path fresh_dir(const std::string& suite, const std::string& name = "") {
  std::filesystem::path d = suite_dir(suite);
  if (!name.empty()) d /= name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

/// The whole file as bytes ("" when it cannot be opened).
inline std::string read_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Writes `text` as the whole file (binary, no newline added).
inline void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

/// The message of the radiomap::InputError that `f` throws, "" when it throws none (other exceptions pass).
inline std::string input_error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const radiomap::InputError& e) {
    return e.what();
  }
  return "";
}

/// What a command printed and how it ended.
struct CmdResult {
  int code;         ///< exit status; 128 + the signal when it was killed; -1 when it could not run
  std::string out;  ///< stdout and stderr together
};

/// Runs a shell command with stdout and stderr into `log` (overwritten) and returns both with the exit status.
inline CmdResult run_logged(const std::string& cmd, const std::filesystem::path& log) {
  const int st = std::system((cmd + " > '" + log.string() + "' 2>&1").c_str());
  return {WIFEXITED(st) ? WEXITSTATUS(st) : (WIFSIGNALED(st) ? 128 + WTERMSIG(st) : -1), read_bytes(log)};
}

/// Runs a shell command; its exit status (128 when it did not exit normally).
inline int shell(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128;
}

}  // namespace test_util
