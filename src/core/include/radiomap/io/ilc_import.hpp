#pragma once
/// @file ilc_import.hpp
/// `radiomap import ilc`: an Indoor Location Competition 2.0 floor folder (FLOOR/paths/*.txt, io/ilc.hpp; the data
/// sets ../shared/data/wifi-ilc-*) -> two Wi-Fi-only runs that `radiomap build` and `radiomap eval` take, split by
/// the floor README's protocol: the walks sorted by file name, walk i is a query walk when i % query_every == 0
/// (0, 3, 6, ... by default), the others survey the radio map.
///
///     OUT/map/    the map walks     build:  radiomap build STORE --trajectory OUT/map/trajectory_gt.tum
///                                                               --wifi OUT/map/wifi.log
///     OUT/query/  the query walks   eval:   radiomap eval STORE --queries OUT/query
///
/// Each run directory (the simulator's run layout, without lidar/):
/// - `wifi.log`: the walks' Wi-Fi scans as an ESP32 log (io/esp32_log.hpp), in time order, every record at its scan's
///   stamp (unix_ms / 1000 s); channel from freq_MHz (2.4 GHz 1-14, 5 GHz 32-177). Records whose last_seen is older
///   than the scan by more than max_age_s (stale phone cache entries) are dropped, as `radiomap build` drops them
///   when it reads ILC files (BuildConfig radio.ilc_max_age_s). Records on another band (6 GHz, an unknown
///   frequency) are dropped and counted. A scan left without a record, or outside its walk's waypoints (its
///   position would be extrapolated), is dropped and counted. With ble_window_s > 0 each kept scan also holds the
///   Bluetooth LE advertisers its walk heard in the ble_window_s before it (TYPE_BLUE, TYPE_BEACON; strongest
///   reading per MAC, channel 0: io::add_ble_readings), as `radiomap build` adds them when it reads ILC files
///   (radio.ilc_ble_window_s).
/// - `trajectory_gt.tum`: the walks' TYPE_WAYPOINT positions (the ground truth the surveyors marked; z = 0,
///   identity rotation), walk after walk in time order. Walks must not overlap in time (one trajectory per run).
/// - `wifi_gt.tum`: the ground truth at each scan of wifi.log (the waypoints of its own walk interpolated at its
///   stamp), one line per scan, in log order.
/// - `run.json`: format "radiomap-run v1", the source, the protocol, the options, per walk its file, index and
///   counts, the run's counts and files. No wall-clock time: the same floor and options give the same bytes.
///
/// Bad input (a malformed line, a walk without waypoints, overlapping walks, no walk or no scan for a run): throws
/// InputError naming the file and line or the problem; nothing is written. The output folder is staged as a hidden
/// sibling and renamed into place: it appears whole or not at all; an existing one is refused unless `force`.
#include <cstddef>
#include <string>
#include <vector>

#include "radiomap/progress.hpp"

namespace radiomap::io {

struct IlcImportOptions {
  double max_age_s = 2.0;      ///< [s] records whose last_seen is older than the scan by more: dropped; < 0 keeps all
  double ble_window_s = 10.0;  ///< [s] BLE advertisers heard this long before a scan join it; 0 = Wi-Fi only
  int query_every = 3;         ///< walk i (sorted by file name) is a query walk when i % query_every == 0; >= 2
  bool force = false;          ///< replace an existing output folder
  ProgressFn progress;
};

struct IlcImportResult {
  std::string floor_dir, out_dir;
  std::size_t walks = 0;  ///< path files read
  struct Run {
    std::string name;  ///< "map" or "query"
    std::size_t walks = 0, scans = 0, records = 0, waypoints = 0;
    std::size_t ble_readings = 0;  ///< Bluetooth LE readings added to the scans (not in `records`)
  };
  Run map, query;
  std::size_t records_stale_dropped = 0;       ///< last_seen older than max_age_s
  std::size_t records_other_band_dropped = 0;  ///< 6 GHz or an unknown frequency
  std::size_t scans_outside_waypoints = 0;     ///< before the first or after the last waypoint of their walk
  std::size_t walks_without_wifi = 0;          ///< walks with waypoints and no usable scan
};

/// Imports FLOOR (its paths/*.txt) into OUT/map and OUT/query (layout above).
IlcImportResult import_ilc_floor(const std::string& floor_dir, const std::string& out_dir,
                                 const IlcImportOptions& options = {});

}  // namespace radiomap::io
