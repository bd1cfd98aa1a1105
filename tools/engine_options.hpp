#pragma once
/// @file engine_options.hpp
/// The command-line options that configure the relocalization engine and the evaluation, in one place: `query`,
/// `eval` and `check` add the same options with the same names, ranges, help and defaults.
#include <CLI/CLI.hpp>
#include <string>

#include "radiomap/eval/eval.hpp"
#include "radiomap/reloc/relocalizer.hpp"

namespace radiomap::cli {

/// The engine switches (the negative flags and the scorer name); the numeric options are bound to the
/// RelocConfig itself.
struct EngineSwitches {
  std::string scorer = "sorensen";
  bool no_registration = false, no_verification = false, no_map_score = false, no_noise_test = false,
       no_weak_test = false, no_profile_check = false, profile_check_selection = false,
       profile_check_scan_sigma = false, radio_answer_best_match = false, no_radio_answer_refine = false;
  std::string profile_check_model = "likelihood";  ///< --profile-check-model
  /// Writes the switches into `cfg`.
  void apply(reloc::RelocConfig& cfg) const;
};

/// Adds the engine's options to `sub`: --scorer, --agree-radius, --noise-threshold, --verify-k, --verify-radius,
/// --no-registration, --no-verification, --no-map-score, --no-noise-test, --no-weak-test,
/// --no-profile-check, --profile-check-*, --radio-answer-*. They write into `sw`
/// and `cfg`, which must outlive parsing.
void add_engine_options(CLI::App* sub, EngineSwitches& sw, reloc::RelocConfig& cfg);

/// Adds the evaluation protocol's options to `sub` (eval and check): --stride, --horizontal, --radius, --lidar-noise,
/// --noise-fraction, --seed. They write into `cfg`.
void add_protocol_options(CLI::App* sub, eval::EvalConfig& cfg);

}  // namespace radiomap::cli
