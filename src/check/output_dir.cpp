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

StagedDir::StagedDir(const std::string& final_dir) : final_(final_dir) {
  fs::path f(final_dir);
  if (f.filename().empty()) f = f.parent_path();  // "out/" -> "out"
  final_ = f.string();
  staging_ = final_ + ".partial-" + std::to_string(::getpid());
  std::error_code ec;
  fs::remove_all(staging_, ec);
  fs::create_directories(staging_, ec);
  if (ec) throw IoError(staging_ + ": cannot create staging folder: " + ec.message());
}

StagedDir::~StagedDir() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

void StagedDir::commit() {
  std::error_code ec;
  const std::string old = final_ + ".old-" + std::to_string(::getpid());
  const bool had_old = fs::exists(final_, ec);
  if (had_old) {
    fs::rename(final_, old, ec);
    if (ec) throw IoError(final_ + ": cannot move the previous output aside: " + ec.message());
  }
  fs::rename(staging_, final_, ec);
  if (ec) {
    if (had_old) {
      std::error_code ec2;
      fs::rename(old, final_, ec2);
    }
    throw IoError(final_ + ": cannot publish (rename failed: " + ec.message() + ")");
  }
  committed_ = true;
  if (had_old) fs::remove_all(old, ec);
}

}  // namespace radiomap::check
