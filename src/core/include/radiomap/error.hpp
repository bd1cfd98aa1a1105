#pragma once
/// @file error.hpp
/// radiomap's one error policy.
///
/// - Misuse of an API (a precondition the caller could have checked: an index out of range, a query before an
///   index was built, a non-positive resolution) throws `radiomap::UsageError`.
/// - Bad input (a file that is missing, malformed, truncated, non-monotonic, NaN, ...) throws
///   `radiomap::InputError`, whose message names the file, the line or field when there is one, and what is
///   wrong: "trajectory.tum:17: field 'qw': not a number ('abc')".
/// - Failures of the machine or the file system while writing (disk full, rename failed) throw `radiomap::IoError`.
/// - A valid question with no answer (no candidate within radius, an empty intersection) is not an error: it
///   returns an empty container or `std::optional` and the result struct says why.
/// - Nothing falls back silently: when a stage substitutes a fallback (e.g. the fused intersection is empty and
///   the ranked union is used), its result struct records that it did.
///
/// The `radiomap` command turns these into exit codes (see tools/exit_codes.hpp and the README):
/// 0 success, 1 a check failed, 2 usage error, 3 bad input or I/O error, 4 internal error.
#include <cstddef>
#include <stdexcept>
#include <string>

namespace radiomap {

/// Base of every error radiomap throws on purpose.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The caller broke a documented precondition.
class UsageError : public Error {
 public:
  using Error::Error;
};

/// An input (file, field, record) is missing or invalid. what() is "<file>[:<line>][: <field>]: <problem>".
class InputError : public Error {
 public:
  InputError(const std::string& file, std::size_t line, const std::string& field, const std::string& problem);
  InputError(const std::string& file, const std::string& problem);
  const std::string& file() const { return file_; }
  std::size_t line() const { return line_; }  ///< 1-based; 0 when the problem is not tied to a line.

 private:
  std::string file_;
  std::size_t line_ = 0;
};

/// The file system or the machine failed (write, rename, fsync).
class IoError : public Error {
 public:
  using Error::Error;
};

}  // namespace radiomap
