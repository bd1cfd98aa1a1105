// The queries of an evaluation, read from a run directory (layout in queries.hpp).
#include "radiomap/eval/queries.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "radiomap/error.hpp"
#include "radiomap/interpolate.hpp"
#include "radiomap/io/cloud.hpp"
#include "radiomap/io/esp32_log.hpp"
#include "radiomap/io/scan_dir.hpp"
#include "radiomap/io/tum.hpp"

namespace fs = std::filesystem;

namespace radiomap::eval {
namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

}  // namespace

std::vector<EvalInput> load_queries(const std::string& queries_dir, int query_stride) {
  if (query_stride < 1) throw UsageError("query_stride must be >= 1");
  const fs::path dir(queries_dir);
  if (!fs::is_directory(dir)) throw InputError(queries_dir, "not a directory (expected a run directory)");
  const fs::path wifi_path = dir / "wifi.log", gt_path = dir / "trajectory_gt.tum", wgt_path = dir / "wifi_gt.tum";
  if (!fs::exists(wifi_path)) throw InputError(wifi_path.string(), "missing (the query Wi-Fi scans)");
  if (!fs::exists(gt_path)) throw InputError(gt_path.string(), "missing (the queries' ground truth)");
  const std::vector<WifiScan> scans = io::read_esp32_log(wifi_path.string());
  const Trajectory gt = io::read_tum(gt_path.string());
  Trajectory wifi_gt;
  if (fs::exists(wgt_path)) {
    wifi_gt = io::read_tum(wgt_path.string());
    if (wifi_gt.size() != scans.size())
      throw InputError(wgt_path.string(), "has " + std::to_string(wifi_gt.size()) + " poses for " +
                                              std::to_string(scans.size()) + " scans in wifi.log");
  }
  const io::ScanDirectory lidar = io::list_scans((dir / "lidar").string());
  std::vector<EvalInput> out;
  for (std::size_t i = 0; i < scans.size(); i += static_cast<std::size_t>(query_stride)) {
    const double t = scans[i].stamp;
    // LiDAR frame nearest in time.
    const auto it = std::lower_bound(lidar.files.begin(), lidar.files.end(), t,
                                     [](const io::ScanFile& f, double s) { return f.stamp < s; });
    std::size_t j = static_cast<std::size_t>(it - lidar.files.begin());
    if (j == lidar.files.size() || (j > 0 && t - lidar.files[j - 1].stamp < lidar.files[j].stamp - t)) --j;
    EvalInput in;
    in.index = i;
    in.stamp = lidar.files[j].stamp;
    in.scan_file = lidar.files[j].path;
    in.wifi = scans[i];
    const auto pose = interpolate_pose(gt, in.stamp);
    if (pose) {
      in.T_map_robot_gt = *pose;
    } else if (!wifi_gt.empty()) {
      in.T_map_robot_gt = wifi_gt[i].T_map_robot;
    } else {
      throw InputError(gt_path.string(), "no ground truth at the LiDAR stamp " + fmt("%.6f", in.stamp) +
                                             " (outside the trajectory) and no wifi_gt.tum");
    }
    in.scan = io::read_scan(in.scan_file);
    in.scan.stamp = in.stamp;
    out.push_back(std::move(in));
  }
  if (out.empty()) throw InputError(wifi_path.string(), "no query");
  return out;
}

}  // namespace radiomap::eval
