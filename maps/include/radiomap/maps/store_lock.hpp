#pragma once
/// @file store_lock.hpp
/// One writer per store at a time (issue 15): an advisory lock (flock(2)) on a hidden sibling file `.NAME.lock`,
/// held by `radiomap build` and `build --append` from before they read the previous version until after they
/// publish. A second writer waits for it (saying so on stderr through `on_wait`) or, by option, is refused.
///
/// - The lock is the kernel's: it is released when its holder exits, however it exits (kill -9 included), so a
///   crashed build never leaves a store locked. The lock file itself stays (removing it would race with a writer
///   that has it open); it holds the PID of the last holder, for the messages.
/// - Advisory: readers (query, render, verify) never take it; they see the old version or the new one, because
///   publishing is an atomic rename. A writer that does not take it (an older radiomap) is caught by the publish-time
///   check instead: build_store() refuses to publish when the store it would replace is not the version it started
///   from.
#include <functional>
#include <string>

namespace radiomap::maps {

struct LockOptions {
  /// [s] how long to wait for another writer: < 0 waits as long as it takes, 0 refuses at once (--no-wait).
  double timeout_s = -1.0;
  /// Called once when the lock is busy and this writer starts waiting (a message naming the holder).
  std::function<void(const std::string& message)> on_wait;
};

class StoreLock {
 public:
  /// The lock file of a store directory: `PARENT/.NAME.lock`.
  static std::string lock_path(const std::string& store_dir);
  /// Takes the lock of `store_dir` (its parent must exist). Throws IoError naming the store and the holder's PID when
  /// it is refused (timeout_s == 0) or still held after timeout_s, or when the lock file cannot be opened.
  static StoreLock acquire(const std::string& store_dir, const LockOptions& options = {});

  StoreLock(StoreLock&& other) noexcept;
  StoreLock& operator=(StoreLock&& other) noexcept;
  StoreLock(const StoreLock&) = delete;
  StoreLock& operator=(const StoreLock&) = delete;
  ~StoreLock();  ///< releases the lock

 private:
  explicit StoreLock(int fd) : fd_(fd) {}
  int fd_ = -1;
};

}  // namespace radiomap::maps
