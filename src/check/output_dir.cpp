#include "radiomap/check/output_dir.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <system_error>

#include "radiomap/error.hpp"
#include "radiomap/io/atomic_file.hpp"

namespace fs = std::filesystem;

namespace radiomap::check {

void write_file_atomic(const std::string& path, const std::string& bytes) {
  const fs::path p(path);
  if (p.has_parent_path()) {
    std::error_code ec;
    fs::create_directories(p.parent_path(), ec);
    if (ec) throw IoError(p.parent_path().string() + ": cannot create folder: " + ec.message());
  }
  io::write_file_atomic(path, bytes);
}

}  // namespace radiomap::check
