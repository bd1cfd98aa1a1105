#pragma once
/// @file exit_codes.hpp
/// Exit codes of the `radiomap` command (README "Exit codes"). tools/main.cpp maps the error policy of
/// radiomap/error.hpp onto them: UsageError -> kUsage, InputError and IoError -> kBadInput, anything else ->
/// kInternal.

namespace radiomap::cli {

enum ExitCode : int {
  kOk = 0,           ///< success
  kCheckFailed = 1,  ///< the command ran, and a check it was asked to make failed (verify, check)
  kUsage = 2,        ///< bad command line
  kBadInput = 3,     ///< bad input file or I/O error; nothing partial was written
  kInternal = 4,     ///< a bug: an unexpected exception
};

}  // namespace radiomap::cli
