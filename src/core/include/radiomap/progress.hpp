#pragma once
/// @file progress.hpp
/// How long-running stages report progress without knowing who listens (the CLI prints it on stderr).
#include <functional>
#include <string>

namespace radiomap {

/// Called with a stage name, the work done and the total (total 0 = unknown). May be empty (no reporting).
using ProgressFn = std::function<void(const std::string& stage, std::size_t done, std::size_t total)>;

/// Calls `fn` if set.
inline void report_progress(const ProgressFn& fn, const std::string& stage, std::size_t done, std::size_t total) {
  if (fn) fn(stage, done, total);
}

}  // namespace radiomap
