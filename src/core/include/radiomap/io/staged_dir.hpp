#pragma once
/// @file staged_dir.hpp
/// Publishing a folder whole or not at all (the error policy's "nothing partial is written", README): the folder is
/// filled under a hidden sibling `.NAME.tmp-PID` and renamed onto NAME by publish(). An existing NAME (allowed only
/// when the caller passed `replace`) is moved aside to `.NAME.old-PID` first and removed after the rename, and put
/// back if the rename fails. A StagedDirectory destroyed without publish() removes its sibling: NAME is untouched.
#include <string>

namespace radiomap::io {

class StagedDirectory {
 public:
  /// Creates the staging sibling of `final_dir` (and its parent folders). Throws IoError when `final_dir` exists
  /// and !replace (naming it and --force), or when the sibling cannot be created.
  StagedDirectory(const std::string& final_dir, bool replace);
  ~StagedDirectory();
  StagedDirectory(const StagedDirectory&) = delete;
  StagedDirectory& operator=(const StagedDirectory&) = delete;

  /// The folder to fill.
  const std::string& path() const { return tmp_; }
  const std::string& final_path() const { return final_; }
  /// Renames the staging folder onto the final path (see above). Throws IoError naming the final path.
  void publish();

 private:
  std::string final_, tmp_;
  bool replace_ = false, published_ = false;
};

}  // namespace radiomap::io
