#pragma once
/// @file output_dir.hpp
/// All-or-nothing output folders: a command writes everything into a staging folder beside the destination and
/// publishes it with rename(2), so a failed command leaves no partial output behind.
///
/// Not thread-safe for the same destination.
#include <string>

#include "radiomap/io/staged_dir.hpp"

namespace radiomap::check {

/// Creates the parent folders of `path`, then io::write_file_atomic(path, bytes) (atomic_file.hpp). Throws IoError.
void write_file_atomic(const std::string& path, const std::string& bytes);

/// An output folder that replaces what was there: core's io::StagedDirectory with replace allowed (a command's
/// output folder, e.g. `check --out`, is rewritten on every run).
class StagedDir {
 public:
  /// Creates an empty staging folder (the hidden sibling `.NAME.tmp-PID`) beside `final_dir`, parents included.
  /// Throws IoError when it cannot.
  explicit StagedDir(const std::string& final_dir) : dir_(final_dir, /*replace=*/true) {}

  const std::string& path() const { return dir_.path(); }  ///< where to write
  const std::string& final_path() const { return dir_.final_path(); }
  /// Publishes: an existing `final_dir` is moved aside and removed, then the staging folder is renamed onto it.
  /// Throws IoError. Without commit() the staging folder is removed when the StagedDir goes.
  void commit() { dir_.publish(); }

 private:
  io::StagedDirectory dir_;
};

}  // namespace radiomap::check
