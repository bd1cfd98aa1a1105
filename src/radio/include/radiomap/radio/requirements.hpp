#pragma once
/// @file requirements.hpp
/// A Wi-Fi requirements profile (what a site must offer: the strongest AP's level, a second AP to roam to, a number
/// of APs at a level) checked over the mapped free space: which measured places pass, and the connected areas that
/// fail, each with its size, where it is and which criteria it misses. Plain data in (free space, fingerprints),
/// plain data out; the report prints it (`radiomap report --requirements F.json`).
///
/// Profile file (JSON object; every criterion optional, at least one):
///   {"name": "voice", "description": "...",
///    "min_rssi_dbm": -67,          strongest AP at or above [dBm]
///    "min_second_rssi_dbm": -75,   second-strongest AP at or above [dBm] (roaming)
///    "min_aps": 2, "aps_rssi_dbm": -75,   at least min_aps APs heard at or above aps_rssi_dbm
///    "min_area_share": 0.95}       the share of the measured free space that must pass for the profile to pass
#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

#include "radiomap/radio/radio_map.hpp"

namespace radiomap::radio {

struct RequirementsProfile {
  std::string name = "requirements";
  std::string description;
  double min_rssi_dbm = NAN;         ///< [dBm] NaN: not required
  double min_second_rssi_dbm = NAN;  ///< [dBm] NaN: not required
  int min_aps = 0;                   ///< 0: not required
  double aps_rssi_dbm = -75.0;       ///< [dBm] the level at which min_aps counts
  double min_area_share = 0.95;      ///< in [0, 1]
};

/// Parses a profile (the format above). InputError naming `source` and the field: unknown key, wrong type, out of
/// range (levels -120..0 dBm, min_aps 0..64, share 0..1), or no criterion at all.
RequirementsProfile parse_requirements(const std::string& json_text, const std::string& source);
RequirementsProfile load_requirements(const std::string& path);

/// One connected (4-neighbour) area of measured free space that fails the profile.
struct RequirementArea {
  double area_m2 = 0.0;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();                                      ///< [m] map frame
  Eigen::Vector2d bbox_min = Eigen::Vector2d::Zero(), bbox_max = Eigen::Vector2d::Zero();  ///< [m]
  /// [m^2] of the area failing each criterion (a cell may fail several).
  double weak_m2 = 0.0, no_second_m2 = 0.0, few_aps_m2 = 0.0;
};

struct RequirementsResult {
  RequirementsProfile profile;
  double measured_m2 = 0.0;      ///< free space within reach of a fingerprint (the rest is not measured)
  double not_measured_m2 = 0.0;  ///< free space no fingerprint reaches: neither passes nor fails (survey it)
  double passing_m2 = 0.0;       ///< measured and meeting every criterion
  /// [m^2] of the measured space meeting each criterion (NaN where the criterion is not required).
  double rssi_ok_m2 = NAN, second_ok_m2 = NAN, aps_ok_m2 = NAN;
  std::vector<RequirementArea> failing;  ///< largest first
  bool passed = false;                   ///< passing_m2 >= min_area_share * measured_m2 (and something measured)
  double passing_share() const { return measured_m2 > 0 ? passing_m2 / measured_m2 : 0.0; }
};

/// Checks `profile` on every free cell of `grid` with the RSSI interpolated as `interpolation` says (the heatmaps'
/// interpolation: never through walls). Throws UsageError when the grid has no free cell.
RequirementsResult check_requirements(const FreeSpaceGrid& grid, const RadioSamples& samples,
                                      const RequirementsProfile& profile,
                                      const InterpolationConfig& interpolation = {});

}  // namespace radiomap::radio
