#pragma once
/// @file import.hpp
/// ROS 1 bags in: a survey recorded with ROS (DLO's odometry, a spinning LiDAR's PointCloud2, the ESP32's
/// Wi-Fi lines through rosserial) -> a run directory in the simulator's layout (docs/simulator.md), which
/// `radiomap build`, `eval` and `query` take. Reading goes through Debian's rosbag_storage and roscpp
/// serialization (src/rosbag/import.cpp); no ROS type appears in this header. docs/import.md is the user's page.
///
/// Topics, when not named, are found by message type: the one `sensor_msgs/PointCloud2` topic, the one
/// `nav_msgs/Odometry` topic (else the one `geometry_msgs/PoseStamped` topic), the one `std_msgs/String` topic.
/// Several candidates are an error listing them. The ground-truth topic is never guessed.
///
/// Output (RUN = out_dir): RUN/trajectory_estimate.tum (the odometry, T_<map frame>_<child frame>),
/// RUN/lidar/NNNNNN.pcd (NNNNNN = index of the message on the cloud topic) + RUN/lidar/times.txt (header stamps),
/// RUN/wifi.log (the ESP32 lines, radiomap-esp32-log v1), with a ground-truth topic RUN/trajectory_gt.tum and
/// RUN/wifi_gt.tum, and RUN/run.json (what was read and how). Written into a hidden sibling and renamed into
/// place at the end: on any error nothing is left.
///
/// Errors: InputError whose message names the bag, the topic and the message index ("survey.bag: topic
/// '/points' message 17: ..."): a truncated or unindexed bag, a named topic missing or of the wrong type, a
/// cloud without x/y/z, header stamps not increasing on a topic, a malformed ESP32 line, a ring beyond the model.
/// UsageError: bad options (unknown LiDAR model, several candidate topics, the output exists without force).
#include <cstdint>
#include <string>
#include <vector>

#include "radiomap/lidar_model.hpp"
#include "radiomap/progress.hpp"

namespace radiomap::rosbag {

struct BagImportOptions {
  std::string cloud_topic;  ///< "" = the only sensor_msgs/PointCloud2 topic (none: a Wi-Fi-only run)
  std::string odom_topic;   ///< "" = the only nav_msgs/Odometry topic, else the only geometry_msgs/PoseStamped
  std::string wifi_topic;   ///< "" = the only std_msgs/String topic (none: a LiDAR-only run)
  std::string gt_topic;     ///< "" = no ground truth; else an Odometry or PoseStamped topic
  /// "" = recognised from the clouds' ring count and elevations (refused when nothing matches); a preset name
  /// (LidarModel::preset_names(), planar-N), or a file: radiomap LidarModel JSON, an Ouster sensor metadata JSON
  /// (beam_altitude_angles), or a velodyne_pointcloud calibration YAML (vert_correction per laser).
  std::string lidar_model;
  /// How the driver numbers its rings: "auto" (from the elevations of the first clouds), "up" (0 = lowest, as
  /// velodyne_pointcloud does) or "down" (0 = highest beam, as Ouster does; renumbered so that 0 = lowest).
  std::string ring_order = "auto";
  int lidar_stride = 1;  ///< keep every K-th cloud message (>= 1)
  bool force = false;    ///< replace an existing out_dir
  ProgressFn progress;
};

/// One topic that was read.
struct TopicUse {
  std::string topic, type;
  std::size_t messages = 0;  ///< messages on the topic in the bag
};

struct BagImportResult {
  std::string bag, out_dir;
  TopicUse cloud, odometry, wifi, ground_truth;  ///< topic "" when not used
  std::string map_frame, robot_frame, lidar_frame;
  LidarModel lidar_model;          ///< meaningful when frames > 0
  std::string lidar_model_source;  ///< "option" or "recognised (...)"
  std::string ring_order;          ///< "up", "down (renumbered)", or "" without a ring field
  std::string point_time_field;    ///< "time", "t", "timestamp" or ""
  std::size_t poses = 0, gt_poses = 0;
  std::size_t frames = 0, points = 0, points_dropped_invalid = 0;
  std::size_t frames_outside_trajectory = 0;  ///< clouds before the first / after the last pose (build skips them)
  std::size_t wifi_scans = 0, wifi_records = 0, wifi_scans_outside_trajectory = 0;
  std::uint64_t bag_bytes = 0;
  std::vector<std::string> notes;
};

/// Imports `bag_path` into the run directory `out_dir` (see the file comment). Progress: "import" per message.
BagImportResult import_bag(const std::string& bag_path, const std::string& out_dir, const BagImportOptions& options);

/// The topics of a bag and their types (what `radiomap import bag --list` prints), sorted by topic.
std::vector<TopicUse> list_bag_topics(const std::string& bag_path);

/// The LiDAR model named by BagImportOptions::lidar_model (a name or a file, see there). Throws UsageError for an
/// unknown name, InputError for a bad file.
LidarModel lidar_model_from_option(const std::string& name_or_file);

/// Recognition of a spinning LiDAR from what its clouds show: `ring_elevation_deg[r]` = the mean elevation of the
/// points of ring r (NaN when the ring returned nothing), rings numbered from the lowest up, `rings_seen` the ring
/// count (max ring + 1, or an organised cloud's height). A preset matches when its ring count equals rings_seen and
/// every seen ring lies within half the spacing to its neighbours of the preset's elevation (at most 0.5 deg).
/// Returns the presets that match (the caller refuses anything but exactly one).
std::vector<std::string> recognise_lidar(const std::vector<double>& ring_elevation_deg, int rings_seen);

}  // namespace radiomap::rosbag
