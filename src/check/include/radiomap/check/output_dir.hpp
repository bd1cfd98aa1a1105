#pragma once
/// @file output_dir.hpp
/// All-or-nothing output folders: a command writes everything into a staging folder beside the destination and
/// publishes it with rename(2), so a failed command leaves no partial output behind.
///
/// Not thread-safe for the same destination.
#include <string>

namespace radiomap::check {

/// Creates the parent folders of `path`, then io::write_file_atomic(path, bytes) (atomic_file.hpp). Throws IoError.
void write_file_atomic(const std::string& path, const std::string& bytes);

class StagedDir {
 public:
  /// Creates an empty staging folder "<final>.partial-<pid>" beside `final_dir` (its parents are created).
  /// Throws IoError when it cannot.
  explicit StagedDir(const std::string& final_dir);
  /// Removes the staging folder unless commit() published it.
  ~StagedDir();
  StagedDir(const StagedDir&) = delete;
  StagedDir& operator=(const StagedDir&) = delete;

  const std::string& path() const { return staging_; }  ///< where to write
  const std::string& final_path() const { return final_; }
  /// Publishes: an existing `final_dir` is moved aside and removed, then the staging folder is renamed onto it.
  /// Throws IoError.
  void commit();

 private:
  std::string final_;
  std::string staging_;
  bool committed_ = false;
};

}  // namespace radiomap::check
