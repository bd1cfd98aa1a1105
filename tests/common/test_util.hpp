#pragma once
// Helpers every test suite needs (scratch folders, whole-file reads and writes, the message of an expected
// InputError, shell commands), in one place: include "common/test_util.hpp".
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include "radiomap/error.hpp"

namespace test_util {

/// A fresh, empty scratch folder: <tmp>/radiomap_test_<suite>_<pid>[/<name>] (removed first if it exists).
inline std::filesystem::path fresh_dir(const std::string& suite, const std::string& name = "") {
  std::filesystem::path d =
      std::filesystem::temp_directory_path() / ("radiomap_test_" + suite + "_" + std::to_string(::getpid()));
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

/// Runs a shell command; its exit status (128 when it did not exit normally).
inline int shell(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128;
}

}  // namespace test_util
