#pragma once
/// @file thresholds.hpp
/// The thresholds file of `radiomap check` (docs/check.md): what an evaluation must reach to pass.
///
/// Format (JSON object; every key optional, unknown keys are an InputError naming the key):
///   {"description": "free text",
///    "min_recall_at_1": {"lidar": 0.5, "wifi": 0.5, "fused": 0.9},   // fraction in [0, 1]
///    "max_mean_error_m": {"fused": 5.0},                             // [m] mean top-1 error of the mode
///    "max_registration_error_m": 0.5,                                // [m] mean registration translation error*
///    "max_registration_yaw_deg": 2.0,                                // [deg] mean registration yaw error*
///    "min_converged_fraction": 0.9,                                  // fraction of registrations that converged
///    "max_query_time_ms": 200,                                       // [ms] slowest query
///    "max_median_query_time_ms": 100}                                // [ms] median query time
/// (*) over the queries whose fused top-1 is correct. Modes are "lidar", "wifi" and "fused". Thread safety: plain data.
#include <map>
#include <optional>
#include <string>

namespace radiomap::check {

/// The three relocalization modes of the evaluation, in report order.
inline constexpr const char* kModes[] = {"lidar", "wifi", "fused"};

struct Thresholds {
  std::string description;                         ///< free text from the file (not checked)
  std::map<std::string, double> min_recall_at_1;   ///< mode -> minimum top-1 recall [0, 1]
  std::map<std::string, double> max_mean_error_m;  ///< mode -> maximum mean top-1 error [m]
  std::optional<double> max_registration_error_m;  ///< [m] mean translation error of the registrations
  std::optional<double> max_registration_yaw_deg;  ///< [deg] mean yaw error of the registrations
  std::optional<double> min_converged_fraction;    ///< [0, 1]
  std::optional<double> max_query_time_ms;         ///< [ms] maximum over the queries
  std::optional<double> max_median_query_time_ms;  ///< [ms] median over the queries

  /// Number of thresholds set (each becomes one JUnit test case).
  std::size_t count() const;
};

/// Parses a thresholds document. `source` names it in errors (a path). Throws InputError naming the key and the
/// problem: unknown key, unknown mode, not a number, out of range, not an object.
Thresholds parse_thresholds(const std::string& json_text, const std::string& source);
/// Reads and parses a thresholds file. Throws InputError (missing file, bad JSON, bad key).
Thresholds load_thresholds(const std::string& path);

}  // namespace radiomap::check
