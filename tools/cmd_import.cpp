// radiomap import <kind>: recorded surveys in other tools' formats -> a run directory (argument parsing only).
// Kinds: `bag` (ROS 1 bags, src/rosbag/import.hpp); `lidar2d` (tools/cmd_import_lidar2d.cpp). Each kind is one
// sub-subcommand registered here.
#include <cstdio>
#include <memory>

#include "cli.hpp"
#include "radiomap/error.hpp"
#include "radiomap/rosbag/import.hpp"

namespace radiomap::cli {
namespace {

void register_import_bag(CLI::App& import, Registry& reg) {
  auto* sub = import.add_subcommand(
      "bag",
      "A ROS 1 bag (DLO odometry, a spinning LiDAR's PointCloud2, the ESP32's Wi-Fi lines as std_msgs/String) -> a "
      "run directory in the simulator's layout, which build, eval and query take. Topics are found by message type "
      "when not named; the LiDAR model is recognised from the clouds' rings and elevations when not given. "
      "Page: docs/import.md.");
  struct Opts {
    std::string bag, out;
    rosbag::BagImportOptions o;
    bool list = false;
  };
  auto a = std::make_shared<Opts>();
  sub->add_option("BAG", a->bag, "The bag file (.bag, ROS 1 format 2.0; chunks uncompressed, bz2 or lz4)")->required();
  sub->add_option("--out", a->out, "The run directory to write (must not exist unless --force)");
  sub->add_option("--cloud-topic", a->o.cloud_topic, "sensor_msgs/PointCloud2 topic (default: the only one)");
  sub->add_option("--odom-topic", a->o.odom_topic,
                  "nav_msgs/Odometry or geometry_msgs/PoseStamped topic of the SLAM trajectory (default: the only "
                  "Odometry topic, else the only PoseStamped one)");
  sub->add_option("--wifi-topic", a->o.wifi_topic,
                  "std_msgs/String topic carrying ESP32 log lines (default: the only String topic; none: no wifi.log)");
  sub->add_option("--gt-topic", a->o.gt_topic,
                  "Odometry or PoseStamped topic of a ground truth (writes trajectory_gt.tum and wifi_gt.tum, which "
                  "eval needs); never guessed");
  sub->add_option("--lidar-model", a->o.lidar_model,
                  "A preset (vlp16, vlp16-hires, vlp32c, hdl32e, hdl64e, os1-32, os1-64, os1-128, planar-N) or a "
                  "file: radiomap LidarModel JSON, Ouster metadata JSON, velodyne_pointcloud calibration YAML "
                  "(default: recognised from the clouds, else refused)");
  sub->add_option("--ring-order", a->o.ring_order,
                  "How the driver numbers rings: auto, up (0 = lowest, Velodyne) or down (0 = top beam, Ouster)")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "up", "down"}));
  sub->add_option("--lidar-stride", a->o.lidar_stride, "Keep every K-th cloud")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_flag("--force", a->o.force, "Replace the run directory if it exists");
  sub->add_flag("--list", a->list, "Only list the bag's topics, their types and message counts");
  reg.add(sub, [a, &reg]() {
    if (a->list) {
      for (const auto& t : rosbag::list_bag_topics(a->bag))
        std::printf("%-40s %-28s %8zu messages\n", t.topic.c_str(), t.type.c_str(), t.messages);
      return kOk;
    }
    if (a->out.empty()) throw UsageError("import bag: --out RUN_DIR is required (or --list)");
    rosbag::BagImportOptions o = a->o;
    o.progress = stderr_progress(reg);
    const rosbag::BagImportResult r = rosbag::import_bag(a->bag, a->out, o);
    std::printf("imported %s into %s\n", r.bag.c_str(), r.out_dir.c_str());
    std::printf("  trajectory %-28s %6zu poses (T_%s_%s)\n", r.odometry.topic.c_str(), r.poses,
                r.map_frame.empty() ? "map" : r.map_frame.c_str(),
                r.robot_frame.empty() ? "robot" : r.robot_frame.c_str());
    if (!r.cloud.topic.empty())
      std::printf("  LiDAR      %-28s %6zu clouds, %zu points (%zu invalid dropped), model %s [%s]\n",
                  r.cloud.topic.c_str(), r.frames, r.points, r.points_dropped_invalid, r.lidar_model.name.c_str(),
                  r.lidar_model_source.c_str());
    if (!r.wifi.topic.empty())
      std::printf("  Wi-Fi      %-28s %6zu scans, %zu records\n", r.wifi.topic.c_str(), r.wifi_scans, r.wifi_records);
    if (!r.ground_truth.topic.empty())
      std::printf("  truth      %-28s %6zu poses\n", r.ground_truth.topic.c_str(), r.gt_poses);
    if (!reg.quiet)
      for (const auto& n : r.notes) say("note: " + n);
    return kOk;
  });
}

}  // namespace

void register_import(CLI::App& app, Registry& reg) {
  auto* sub = app.add_subcommand("import",
                                 "Bring a recorded survey into radiomap's run-directory layout (docs/import.md). "
                                 "Kinds: bag (ROS 1 bags), ilc (phone Wi-Fi walks of the Indoor Location "
                                 "Competition), lidar2d (Carmen-converted 2-D LiDAR logs with corrected poses, "
                                 "docs/evaluation.md).");
  sub->require_subcommand(1);
  register_import_bag(*sub, reg);
  register_import_ilc(*sub, reg);
  register_import_lidar2d(*sub, reg);
}

}  // namespace radiomap::cli
