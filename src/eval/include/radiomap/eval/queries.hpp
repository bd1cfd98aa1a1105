#pragma once
/// @file queries.hpp
/// The queries of an evaluation: a traversal with ground truth, read from a run directory.
///
/// Run layout (the simulator's and the importers' run directory): RUN/trajectory_gt.tum (the ground truth),
/// RUN/lidar/ (scans + times.txt, io/scan_dir.hpp), RUN/wifi.log (ESP32), RUN/wifi_gt.tum (optional), and
/// RUN/protocol.json (optional, below). What the run holds decides its kind and where the queries are:
/// - lidar/ and wifi.log ("lidar+wifi"): one query per Wi-Fi scan (every query_stride-th), paired with the LiDAR
///   frame nearest in time; ground truth = trajectory_gt.tum interpolated at that frame's stamp (when outside it,
///   the wifi_gt.tum pose of the scan).
/// - lidar/ only ("lidar"): one query per LiDAR frame (every query_stride-th), ground truth at its stamp.
/// - wifi.log only ("wifi"): one query per Wi-Fi scan (every query_stride-th), ground truth at its stamp (else its
///   wifi_gt.tum pose).
///
/// RUN/protocol.json: a self-query protocol, where the run is also the map (the store was built from this very
/// run) and each query may only use the part of the map recorded before it. Written by `radiomap import lidar2d`
/// (docs/import.md); for LiDAR-only runs:
///
///     {"protocol": "self_revisit", "exclude_recent_frames": 50, "revisit_radius_m": 3.0,
///      "query_frames": [51, 52, ...]}
///
/// The queries are the listed frames (indices into lidar/ in name order, increasing; every query_stride-th of
/// the list); query frame i is relocalized against the map as it was before the stamp of frame
/// i - exclude_recent_frames (reloc::QueryOptions::map_before_stamp): only keyframes, fingerprints and map points
/// recorded before it count. "revisit_radius_m" documents how the list was chosen (frames with a frame before the
/// window within that distance); eval does not re-derive it.
#include <Eigen/Geometry>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "radiomap/types.hpp"

namespace radiomap::eval {

/// One query with its ground truth, as plain data.
struct EvalInput {
  std::size_t index = 0;  ///< the Wi-Fi scan's index in wifi.log ("lidar+wifi", "wifi" runs), else the frame's
  double stamp = 0.0;     ///< [s] stamp of the LiDAR frame used (of the Wi-Fi scan in a "wifi" run)
  std::string scan_file;  ///< "" in a "wifi" run
  bool has_lidar = true;  ///< false: a Wi-Fi-only query
  LidarScan scan;
  WifiScan wifi;  ///< empty (no reading) in a "lidar" run
  Eigen::Isometry3d T_map_robot_gt = Eigen::Isometry3d::Identity();
  /// [s] the query may only use the map recorded before this stamp (a self-query protocol; +inf: all of it)
  double map_before_stamp = std::numeric_limits<double>::infinity();
};

/// What a run directory holds (layout above).
enum class RunKind { kLidarWifi, kLidar, kWifi };
/// "lidar+wifi", "lidar", "wifi".
const char* run_kind_name(RunKind kind);

/// A self-query protocol read from RUN/protocol.json (name empty when the run has none).
struct QueryProtocol {
  std::string name;  ///< "self_revisit", or "" (no protocol: the whole map for every query)
  std::string file;  ///< the protocol.json read
  int exclude_recent_frames = 0;
  double revisit_radius_m = 0.0;  ///< [m] as documented by the file
  std::vector<std::size_t> query_frames;
};

struct QuerySet {
  RunKind kind = RunKind::kLidarWifi;
  QueryProtocol protocol;
  std::vector<EvalInput> inputs;
};

/// Reads a run directory into evaluation inputs (layout above). Throws InputError naming the file (and line or
/// field), UsageError for query_stride < 1.
QuerySet load_query_set(const std::string& queries_dir, int query_stride);
/// load_query_set(...).inputs.
std::vector<EvalInput> load_queries(const std::string& queries_dir, int query_stride);

}  // namespace radiomap::eval
