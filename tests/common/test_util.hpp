#pragma once
// Helpers every test suite needs (scratch folders cleaned up after a passing run, whole-file reads and writes, the
// message of an expected InputError, shell commands and their output), in one place: include "common/test_util.hpp".
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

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

/// PDF figures as poppler reads them (the report tests). One image of `pdfimages -list`: its page and its resolution on
/// that page.
struct PdfImage {
  int page = 0, width = 0, height = 0;
  double ppi = 0;  ///< [px per inch] x-ppi as poppler prints it (rounded to an integer)
};
inline std::vector<PdfImage> pdf_images(const std::filesystem::path& pdf, const std::filesystem::path& scratch) {
  const std::filesystem::path list = scratch / "images.txt";
  EXPECT_EQ(shell("pdfimages -list " + pdf.string() + " > " + list.string()), 0);
  std::vector<PdfImage> out;
  std::istringstream in(read_bytes(list));
  std::string line;
  std::getline(in, line);  // header
  std::getline(in, line);  // ----
  while (std::getline(in, line)) {
    std::istringstream f(line);
    std::vector<std::string> c;
    for (std::string w; f >> w;) c.push_back(w);
    if (c.size() < 14 || c[2] != "image") continue;  // smasks etc. are not figures
    out.push_back({std::stoi(c[0]), std::stoi(c[3]), std::stoi(c[4]), std::stod(c[12])});
  }
  return out;
}
/// Page k (1-based) is landscape, by pdfinfo's page sizes.
inline std::vector<bool> pdf_landscape_pages(const std::filesystem::path& pdf, const std::filesystem::path& scratch) {
  const std::filesystem::path info = scratch / "pages.txt";
  EXPECT_EQ(shell("pdfinfo -f 1 -l 100000 " + pdf.string() + " > " + info.string()), 0);
  std::vector<bool> land(1, false);
  std::istringstream in(read_bytes(info));
  for (std::string line; std::getline(in, line);) {
    double w = 0, h = 0;
    int k = 0;
    if (std::sscanf(line.c_str(), "Page %d size: %lf x %lf", &k, &w, &h) == 3) land.push_back(w > h);
  }
  return land;
}
/// The font size [pt] whose DejaVu Sans capitals (0.729 em) are as tall as `cap_px` capitals at `ppi`.
inline double text_pt(int cap_px, double ppi) { return cap_px * 72.0 / ppi / 0.729; }
/// pdfimages rounds the ppi: text within that rounding of 7 pt counts as 7 pt.
inline double seven_pt_within_rounding(double ppi) { return 7.0 * (1.0 - 0.5 / ppi) - 1e-9; }

}  // namespace test_util
