// The rosbag tests' scratch folder: one per test process under the system's temporary directory (ctest runs each
// test in its own process), removed when the process exits with every test passed. A failed test keeps it for a
// look: the failure messages name the paths in it.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace radiomap::test {

/// <tmp>/<prefix><pid>, made empty on first use.
inline const std::filesystem::path& scratch_dir(const std::string& prefix) {
  struct Dir {
    std::filesystem::path path;
    ~Dir() {
      // Static destruction runs after RUN_ALL_TESTS returned; gtest's UnitTest outlives this object.
      std::error_code ec;
      if (!::testing::UnitTest::GetInstance()->Failed()) std::filesystem::remove_all(path, ec);
    }
  };
  static const Dir d{[&] {
    const auto p = std::filesystem::temp_directory_path() / (prefix + std::to_string(::getpid()));
    std::filesystem::remove_all(p);
    std::filesystem::create_directories(p);
    return p;
  }()};
  return d.path;
}

}  // namespace radiomap::test
