#include "radiomap/check/output_dir.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "radiomap/error.hpp"

namespace fs = std::filesystem;

namespace radiomap::check {

void write_file_atomic(const std::string& path, const std::string& bytes) {
  const fs::path p(path);
  if (p.has_parent_path()) {
    std::error_code ec;
    fs::create_directories(p.parent_path(), ec);
    if (ec) throw IoError(p.parent_path().string() + ": cannot create folder: " + ec.message());
  }
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw IoError(tmp + ": cannot open for writing");
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      throw IoError(tmp + ": write failed");
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw IoError(path + ": cannot publish (rename failed: " + ec.message() + ")");
  }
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
