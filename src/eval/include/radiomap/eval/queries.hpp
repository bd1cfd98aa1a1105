#pragma once
/// @file queries.hpp
/// The queries of an evaluation: a traversal with ground truth, read from a run directory.
///
/// Query layout (the simulator's run directory): RUN/trajectory_gt.tum, RUN/lidar/NNNNNN.pcd + RUN/lidar/times.txt,
/// RUN/wifi.log (ESP32), RUN/wifi_gt.tum (optional). One query per Wi-Fi scan (every query_stride-th), paired with
/// the LiDAR frame nearest in time; ground truth = trajectory_gt.tum interpolated at the LiDAR frame's stamp (or,
/// when outside it, the wifi_gt.tum pose of the scan).
#include <Eigen/Geometry>
#include <cstddef>
#include <string>
#include <vector>

#include "radiomap/types.hpp"

namespace radiomap::eval {

/// One query with its ground truth, as plain data.
struct EvalInput {
  std::size_t index = 0;  ///< index of the Wi-Fi scan in wifi.log
  double stamp = 0.0;     ///< [s] stamp of the LiDAR frame paired with it
  std::string scan_file;
  LidarScan scan;
  WifiScan wifi;
  Eigen::Isometry3d T_map_robot_gt = Eigen::Isometry3d::Identity();
};

/// Reads a run directory into evaluation inputs (layout above). Throws InputError naming the file, UsageError for
/// query_stride < 1.
std::vector<EvalInput> load_queries(const std::string& queries_dir, int query_stride);

}  // namespace radiomap::eval
