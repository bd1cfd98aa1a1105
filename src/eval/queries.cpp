// The queries of an evaluation, read from a run directory (layout in queries.hpp).
#include "radiomap/eval/queries.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>

#include "radiomap/error.hpp"
#include "radiomap/interpolate.hpp"
#include "radiomap/io/cloud.hpp"
#include "radiomap/io/esp32_log.hpp"
#include "radiomap/io/json_reader.hpp"
#include "radiomap/io/scan_dir.hpp"
#include "radiomap/io/text.hpp"
#include "radiomap/io/tum.hpp"

namespace fs = std::filesystem;

namespace radiomap::eval {
namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

/// RUN/protocol.json (queries.hpp). `frames` = the number of LiDAR frames of the run.
QueryProtocol read_protocol(const fs::path& path, std::size_t frames) {
  QueryProtocol p;
  p.file = path.string();
  const nlohmann::json j = io::parse_json_object(io::read_file(p.file), p.file);
  const io::JsonReader rd(p.file);
  rd.known_keys(j, {"protocol", "exclude_recent_frames", "revisit_radius_m", "query_frames", "description", "source"},
                "");
  if (rd.string(rd.required(j, "protocol", ""), "protocol") != "self_revisit")
    rd.fail("protocol", "expected \"self_revisit\" (the only protocol eval knows)");
  p.name = "self_revisit";
  p.exclude_recent_frames =
      static_cast<int>(rd.integer(rd.required(j, "exclude_recent_frames", ""), "exclude_recent_frames", 0, 1000000));
  p.revisit_radius_m = rd.non_negative(j, "revisit_radius_m", "", 0.0);
  const auto& qf = rd.array(rd.required(j, "query_frames", ""), "query_frames");
  for (std::size_t k = 0; k < qf.size(); ++k) {
    const std::string name = io::JsonReader::index("query_frames", k);
    const std::size_t f = static_cast<std::size_t>(rd.unsigned_integer(qf[k], name));
    if (f >= frames)
      rd.fail(name, "frame " + std::to_string(f) + " is past the run's last frame (" + std::to_string(frames) +
                        " frames in lidar/)");
    if (f < static_cast<std::size_t>(p.exclude_recent_frames))
      rd.fail(name, "frame " + std::to_string(f) + " has no map before its window of " +
                        std::to_string(p.exclude_recent_frames) + " frames");
    if (!p.query_frames.empty() && f <= p.query_frames.back()) rd.fail(name, "frames must be increasing");
    p.query_frames.push_back(f);
  }
  if (p.query_frames.empty()) rd.fail("query_frames", "no query frame");
  return p;
}

/// The ground truth at `stamp`: trajectory_gt.tum interpolated, else `fallback` (wifi_gt.tum), else an error.
/// `has_wifi`: the run has Wi-Fi scans, so wifi_gt.tum could have been the fallback.
Eigen::Isometry3d truth_at(const Trajectory& gt, double stamp, const fs::path& gt_path,
                           const std::optional<Eigen::Isometry3d>& fallback, const char* what, bool has_wifi) {
  if (const auto pose = interpolate_pose(gt, stamp)) return *pose;
  if (fallback) return *fallback;
  throw InputError(gt_path.string(), std::string("no ground truth at the ") + what + " stamp " + fmt("%.6f", stamp) +
                                         " (outside the trajectory)" + (has_wifi ? " and no wifi_gt.tum" : ""));
}

}  // namespace

const char* run_kind_name(RunKind kind) {
  switch (kind) {
    case RunKind::kLidar:
      return "lidar";
    case RunKind::kWifi:
      return "wifi";
    default:
      return "lidar+wifi";
  }
}

QuerySet load_query_set(const std::string& queries_dir, int query_stride) {
  if (query_stride < 1) throw UsageError("query_stride must be >= 1");
  const fs::path dir(queries_dir);
  if (!fs::is_directory(dir)) throw InputError(queries_dir, "not a directory (expected a run directory)");
  const fs::path wifi_path = dir / "wifi.log", gt_path = dir / "trajectory_gt.tum", wgt_path = dir / "wifi_gt.tum",
                 lidar_dir = dir / "lidar", protocol_path = dir / "protocol.json";
  const bool has_wifi = fs::exists(wifi_path), has_lidar = fs::is_directory(lidar_dir);
  if (!has_wifi && !has_lidar)
    throw InputError(queries_dir, "holds neither lidar/ nor wifi.log (expected a run directory)");
  if (!fs::exists(gt_path)) throw InputError(gt_path.string(), "missing (the queries' ground truth)");
  QuerySet set;
  set.kind = has_lidar && has_wifi ? RunKind::kLidarWifi : has_lidar ? RunKind::kLidar : RunKind::kWifi;
  const Trajectory gt = io::read_tum(gt_path.string());
  std::vector<WifiScan> scans;
  Trajectory wifi_gt;
  if (has_wifi) {
    scans = io::read_esp32_log(wifi_path.string());
    if (fs::exists(wgt_path)) {
      wifi_gt = io::read_tum(wgt_path.string());
      if (wifi_gt.size() != scans.size())
        throw InputError(wgt_path.string(), "has " + std::to_string(wifi_gt.size()) + " poses for " +
                                                std::to_string(scans.size()) + " scans in wifi.log");
    }
  }
  io::ScanDirectory lidar;
  if (has_lidar) lidar = io::list_scans(lidar_dir.string());
  if (fs::exists(protocol_path)) {
    if (set.kind != RunKind::kLidar)
      throw InputError(protocol_path.string(), "a self-query protocol needs a LiDAR-only run (this run has wifi.log)");
    set.protocol = read_protocol(protocol_path, lidar.files.size());
  }
  auto wifi_fallback = [&](std::size_t i) {
    return wifi_gt.empty() ? std::optional<Eigen::Isometry3d>() : std::optional(wifi_gt[i].T_map_robot);
  };
  auto read_frame = [&](EvalInput& in, std::size_t j) {
    in.stamp = lidar.files[j].stamp;
    in.scan_file = lidar.files[j].path;
    in.scan = io::read_scan(in.scan_file);
    in.scan.stamp = in.stamp;
  };
  const auto stride = static_cast<std::size_t>(query_stride);
  if (set.kind == RunKind::kLidarWifi) {
    for (std::size_t i = 0; i < scans.size(); i += stride) {
      const double t = scans[i].stamp;
      // LiDAR frame nearest in time.
      const auto it = std::lower_bound(lidar.files.begin(), lidar.files.end(), t,
                                       [](const io::ScanFile& f, double s) { return f.stamp < s; });
      std::size_t j = static_cast<std::size_t>(it - lidar.files.begin());
      if (j == lidar.files.size() || (j > 0 && t - lidar.files[j - 1].stamp < lidar.files[j].stamp - t)) --j;
      EvalInput in;
      in.index = i;
      in.wifi = scans[i];
      in.T_map_robot_gt = truth_at(gt, lidar.files[j].stamp, gt_path, wifi_fallback(i), "LiDAR", true);
      read_frame(in, j);
      set.inputs.push_back(std::move(in));
    }
  } else if (set.kind == RunKind::kLidar) {
    std::vector<std::size_t> frames;
    if (set.protocol.name.empty())
      for (std::size_t j = 0; j < lidar.files.size(); j += stride) frames.push_back(j);
    else
      for (std::size_t k = 0; k < set.protocol.query_frames.size(); k += stride)
        frames.push_back(set.protocol.query_frames[k]);
    for (const std::size_t j : frames) {
      EvalInput in;
      in.index = j;
      in.T_map_robot_gt = truth_at(gt, lidar.files[j].stamp, gt_path, std::nullopt, "LiDAR", false);
      if (!set.protocol.name.empty())
        in.map_before_stamp = lidar.files[j - static_cast<std::size_t>(set.protocol.exclude_recent_frames)].stamp;
      read_frame(in, j);
      set.inputs.push_back(std::move(in));
    }
  } else {
    for (std::size_t i = 0; i < scans.size(); i += stride) {
      EvalInput in;
      in.index = i;
      in.has_lidar = false;
      in.stamp = scans[i].stamp;
      in.wifi = scans[i];
      in.T_map_robot_gt = truth_at(gt, in.stamp, gt_path, wifi_fallback(i), "Wi-Fi scan", true);
      set.inputs.push_back(std::move(in));
    }
  }
  if (set.inputs.empty()) throw InputError(has_wifi ? wifi_path.string() : lidar_dir.string(), "no query");
  return set;
}

std::vector<EvalInput> load_queries(const std::string& queries_dir, int query_stride) {
  return load_query_set(queries_dir, query_stride).inputs;
}

}  // namespace radiomap::eval
