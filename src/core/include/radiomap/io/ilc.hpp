#pragma once
/// @file ilc.hpp
/// Indoor Location Competition 2.0 path files (tab-separated; see shared/data/wifi-ilc-site2-f8/README.md):
/// TYPE_WAYPOINT lines are the ground-truth trajectory (x, y in metres, z = 0, identity rotation);
/// TYPE_WIFI rows with the same unix_ms form one scan. Times are converted to seconds (unix_ms / 1000).
#include <string>
#include <vector>

#include "radiomap/types.hpp"

namespace radiomap::io {

struct IlcPath {
  Trajectory waypoints;                    ///< TYPE_WAYPOINT, sorted by time (duplicated stamps merged)
  std::vector<WifiScan> scans;             ///< TYPE_WIFI grouped by unix_ms; channel derived from freq_MHz
  std::vector<std::vector<int>> freq_mhz;  ///< aligned with scans[i].readings: each reading's freq_MHz
  std::size_t stale_dropped = 0;           ///< records whose last_seen is older than the scan by more than max_age_s
};

/// Reads one path file. `max_age_s`: drop records whose last_seen_unix_ms is older than the scan stamp by more
/// than this (stale phone cache); negative keeps them all. Throws InputError (file, line, field).
IlcPath read_ilc_path(const std::string& path, double max_age_s = 2.0);

/// Channel number of a Wi-Fi centre frequency (2412 -> 1, ..., 2484 -> 14, 5180 -> 36, ...); 0 if unknown.
int channel_of_frequency(int freq_mhz);

/// Band of a Wi-Fi centre frequency: 2 (2.4 GHz: 2412-2484), 5 (5 GHz: 5000-5900), 6 (6 GHz: 5955-7115), 0 else.
/// 6 GHz channel numbers (1-233) overlap the 2.4 GHz ones: a channel alone does not tell 6 GHz from 2.4 GHz.
int band_of_frequency(int freq_mhz);

}  // namespace radiomap::io
