#pragma once
/// @file ilc.hpp
/// Indoor Location Competition 2.0 path files (tab-separated; see shared/data/wifi-ilc-site2-f8/README.md):
/// TYPE_WAYPOINT lines are the ground-truth trajectory (x, y in metres, z = 0, identity rotation);
/// TYPE_WIFI rows with the same unix_ms form one scan. Times are converted to seconds (unix_ms / 1000).
/// The phone's Bluetooth LE records are read on request: TYPE_BLUE (every advertisement it heard:
/// `unix_ms TYPE_BLUE name mac rssi`) and TYPE_BEACON (iBeacons: `unix_ms TYPE_BEACON uuid major minor tx_power
/// rssi distance mac ...`). They come one advertisement at a time, not in scans; add_ble_readings() attaches those
/// heard shortly before a Wi-Fi scan to it, as more transmitters of the radio layer.
#include <string>
#include <vector>

#include "radiomap/types.hpp"

namespace radiomap::io {

/// One Bluetooth LE advertisement.
struct BleRecord {
  double stamp = 0.0;  ///< [s] unix_ms / 1000
  Mac mac = 0;
  int rssi_dbm = 0;  ///< [dBm] in [-127, 0]
  std::string name;  ///< TYPE_BLUE's device name ("" when it has none, and for TYPE_BEACON)
};

struct IlcPath {
  Trajectory waypoints;                    ///< TYPE_WAYPOINT, sorted by time (duplicated stamps merged)
  std::vector<WifiScan> scans;             ///< TYPE_WIFI grouped by unix_ms; channel derived from freq_MHz
  std::vector<std::vector<int>> freq_mhz;  ///< aligned with scans[i].readings: each reading's freq_MHz
  std::size_t stale_dropped = 0;           ///< records whose last_seen is older than the scan by more than max_age_s
  std::vector<BleRecord> ble;              ///< TYPE_BLUE and TYPE_BEACON, sorted by time (stable); only when read_ble
};

/// Reads one path file. `max_age_s`: drop records whose last_seen_unix_ms is older than the scan stamp by more
/// than this (stale phone cache); negative keeps them all. `read_ble`: also read the Bluetooth LE records (else
/// their lines are skipped unread). Throws InputError (file, line, field).
IlcPath read_ilc_path(const std::string& path, double max_age_s = 2.0, bool read_ble = false);

/// Adds to each scan the Bluetooth LE advertisers of `ble` (sorted by stamp) heard in (stamp - window_s, stamp]:
/// one reading per MAC, at its strongest RSSI in that window, channel 0 (not a Wi-Fi channel), its name as the
/// SSID. A MAC the scan already holds keeps its Wi-Fi reading. The added readings follow the scan's own, sorted by
/// MAC. Nothing is added when window_s <= 0. Returns the number of readings added. Throws UsageError when
/// window_s is not finite or `ble` is not sorted by stamp.
std::size_t add_ble_readings(std::vector<WifiScan>& scans, const std::vector<BleRecord>& ble, double window_s);

/// Channel number of a Wi-Fi centre frequency (2412 -> 1, ..., 2484 -> 14, 5180 -> 36, ...); 0 if unknown.
int channel_of_frequency(int freq_mhz);

/// Band of a Wi-Fi centre frequency: 2 (2.4 GHz: 2412-2484), 5 (5 GHz: 5000-5900), 6 (6 GHz: 5955-7115), 0 else.
/// 6 GHz channel numbers (1-233) overlap the 2.4 GHz ones: a channel alone does not tell 6 GHz from 2.4 GHz.
int band_of_frequency(int freq_mhz);

}  // namespace radiomap::io
