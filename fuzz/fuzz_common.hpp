#pragma once
// Shared by the libFuzzer targets (fuzz/README.md): a scratch file per process for the readers that take a path, and
// the one rule of every target: a reader may refuse its input only with radiomap::Error (InputError, ...); anything
// else escaping it (a JSON library exception, std::out_of_range, std::bad_alloc) is a finding, as are crashes,
// hangs and sanitizer reports.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>

#include "radiomap/error.hpp"

namespace radiomap::fuzz {

/// A per-process scratch directory (under /dev/shm when it exists: no disk writes per execution).
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path d = [] {
    std::error_code ec;
    const std::filesystem::path base = std::filesystem::is_directory("/dev/shm", ec)
                                           ? std::filesystem::path("/dev/shm")
                                           : std::filesystem::temp_directory_path();
    const std::filesystem::path p = base / ("radiomap-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(p);
    std::atexit([] {
      std::error_code e;
      std::filesystem::remove_all(scratch_dir(), e);
    });
    return p;
  }();
  return d;
}

/// Writes the bytes to scratch_dir()/name and returns its path.
inline std::string scratch_file(std::string_view bytes, const std::string& name) {
  const std::string path = (scratch_dir() / name).string();
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (!bytes.empty() && std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size()) std::abort();
  if (std::fclose(f) != 0) std::abort();
  return path;
}

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return std::string_view(reinterpret_cast<const char*>(data), size);
}

}  // namespace radiomap::fuzz

/// Runs `body`; a radiomap::Error is the reader refusing bad input, which is what it must do.
#define RADIOMAP_FUZZ_EXPECT_ONLY_RADIOMAP_ERRORS(body) \
  try {                                                 \
    body;                                               \
  } catch (const radiomap::Error&) {                    \
  }
