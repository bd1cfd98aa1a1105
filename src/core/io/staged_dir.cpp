// A folder published whole or not at all (staged_dir.hpp).
#include "radiomap/io/staged_dir.hpp"

#include <unistd.h>

#include <filesystem>

#include "radiomap/error.hpp"

namespace radiomap::io {
namespace fs = std::filesystem;

namespace {
fs::path sibling(const fs::path& final_dir, const std::string& what) {
  const fs::path parent = final_dir.parent_path().empty() ? fs::path(".") : final_dir.parent_path();
  return parent / ("." + final_dir.filename().string() + "." + what + "-" + std::to_string(::getpid()));
}
}  // namespace

StagedDirectory::StagedDirectory(const std::string& final_dir, bool replace) : replace_(replace) {
  fs::path f = fs::path(final_dir);
  if (f.filename().empty()) f = f.parent_path();  // "out/" names "out"
  final_ = f.string();
  std::error_code ec;
  if (fs::exists(f, ec) && !replace) throw IoError(final_ + ": already exists (use --force to replace it)");
  if (fs::exists(f, ec) && !fs::is_directory(f, ec)) throw IoError(final_ + ": exists and is not a directory");
  const fs::path tmp = sibling(f, "tmp");
  tmp_ = tmp.string();
  if (!tmp.parent_path().empty()) fs::create_directories(tmp.parent_path(), ec);
  fs::remove_all(tmp, ec);
  if (!fs::create_directory(tmp, ec)) throw IoError(tmp_ + ": cannot create (" + ec.message() + ")");
}

StagedDirectory::~StagedDirectory() {
  std::error_code ec;
  if (!published_) fs::remove_all(tmp_, ec);
}

void StagedDirectory::publish() {
  std::error_code ec;
  const fs::path f(final_), old = sibling(f, "old");
  const bool had = fs::exists(f, ec);
  if (had && !replace_) throw IoError(final_ + ": appeared while it was being written (use --force to replace it)");
  if (had) {
    fs::remove_all(old, ec);
    fs::rename(f, old, ec);
    if (ec) throw IoError(final_ + ": cannot move the previous folder aside (" + ec.message() + ")");
  }
  fs::rename(tmp_, f, ec);
  if (ec) {
    std::error_code ec2;
    if (had) fs::rename(old, f, ec2);
    throw IoError(final_ + ": cannot publish (" + ec.message() + ")");
  }
  published_ = true;
  if (had) fs::remove_all(old, ec);
}

}  // namespace radiomap::io
