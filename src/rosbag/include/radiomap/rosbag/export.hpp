#pragma once
/// @file export.hpp
/// ROS 1 bags out: a run directory (the simulator's layout, docs/simulator.md) written as the bag a robot running
/// DLO with an ESP32 on rosserial would have recorded, so that a simulated survey can enter radiomap the way a real
/// one does (`radiomap simulate --bag`, round trips in the tests). Written through rosbag_storage; no ROS type here.
///
/// Topics (defaults; docs/import.md):
/// - `/velodyne_points` sensor_msgs/PointCloud2, one message per LiDAR file, frame `velodyne`, header stamp = the
///   file's stamp, header.seq = the file's frame number. Layout of velodyne_pointcloud's XYZIRT cloud: x y z
///   intensity (FLOAT32) ring (UINT16) time (FLOAT32, s after the stamp: 0 for the simulator's instantaneous
///   sweep), point_step 22, little-endian, unorganised, points in file order;
/// - `/dlo/odom` nav_msgs/Odometry from trajectory_estimate.tum (frame `odom`, child `base_link`), every pose;
/// - `/ground_truth` geometry_msgs/PoseStamped from trajectory_gt.tum (frame `odom`), when the run has one;
/// - `/esp32/wifi` std_msgs/String, one message per Wi-Fi scan: its wifi.log lines joined by '\n', recorded at the
///   scan's last record time.
/// Messages are recorded at their stamps, so the bag's time order is the survey's.
#include <cstdint>
#include <string>

#include "radiomap/progress.hpp"

namespace radiomap::rosbag {

enum class BagCompression { kNone, kBz2, kLz4 };

struct BagExportOptions {
  BagCompression compression = BagCompression::kNone;
  std::string cloud_topic = "/velodyne_points";
  std::string odom_topic = "/dlo/odom";
  std::string gt_topic = "/ground_truth";
  std::string wifi_topic = "/esp32/wifi";
  std::uint32_t chunk_threshold_bytes = 768 * 1024;  ///< rosbag's default chunk size
  ProgressFn progress;
};

struct BagExportResult {
  std::size_t clouds = 0, poses = 0, gt_poses = 0, wifi_scans = 0;
  std::uint64_t bytes = 0;  ///< size of the bag written
};

/// Writes `run_dir` as `bag_path` (published whole: a temporary sibling renamed at the end). Throws InputError for
/// a run directory that cannot be read (naming the file), IoError when the bag cannot be written.
BagExportResult export_run_bag(const std::string& run_dir, const std::string& bag_path,
                               const BagExportOptions& options = {});

/// "none", "bz2", "lz4" -> BagCompression; throws UsageError otherwise.
BagCompression bag_compression_from_name(const std::string& name);

}  // namespace radiomap::rosbag
