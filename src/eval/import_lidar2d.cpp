// radiomap import lidar2d: a Carmen-converted 2-D LiDAR log -> a LiDAR-only run with its self-revisit protocol
// (import_lidar2d.hpp).
#include "radiomap/eval/import_lidar2d.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <system_error>

#include "radiomap/error.hpp"
#include "radiomap/io/file_writer.hpp"
#include "radiomap/io/kitti_bin.hpp"
#include "radiomap/io/kitti_poses.hpp"
#include "radiomap/io/staged_dir.hpp"
#include "radiomap/io/text.hpp"
#include "radiomap/io/tum.hpp"

namespace fs = std::filesystem;

namespace radiomap::eval {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// poses_tum.txt in file order ("t x y z qx qy qz qw"; '#' comments). Its stamps are not used (they repeat where
/// the log's clock does): pose k belongs to scan k.
std::vector<Eigen::Isometry3d> read_poses(const std::string& path) {
  std::vector<Eigen::Isometry3d> out;
  const std::vector<std::string> lines = io::read_lines(path);
  static const char* names[] = {"timestamp", "x", "y", "z", "qx", "qy", "qz", "qw"};
  for (std::size_t n = 0; n < lines.size(); ++n) {
    const std::string& l = lines[n];
    if (l.empty() || l[0] == '#') continue;
    const std::vector<std::string> f = io::split_ws(l);
    if (f.empty()) continue;
    if (f.size() != 8)
      throw InputError(path, n + 1, "",
                       "expected 8 fields (timestamp x y z qx qy qz qw), found " + std::to_string(f.size()));
    double v[8];
    for (int i = 0; i < 8; ++i) v[i] = io::parse_double(f[static_cast<std::size_t>(i)], path, n + 1, names[i]);
    const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    if (std::abs(q.norm() - 1.0) > 1e-3)
      throw InputError(path, n + 1, "qw", "the quaternion is not unit (norm " + std::to_string(q.norm()) + ")");
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = q.normalized().toRotationMatrix();
    T.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
    out.push_back(T);
  }
  if (out.empty()) throw InputError(path, "no pose");
  return out;
}

/// The planar model from the beam angles: the resolution is the smallest per-scan median gap between consecutive
/// beam angles (no-return beams are dropped, so gaps are multiples of it), the field of view the span of all
/// angles plus one resolution.
LidarModel model_from_beams(const std::vector<LidarScan>& scans, const std::string& velodyne_dir) {
  double res = 1e9, lo = 1e9, hi = -1e9;
  for (const auto& s : scans) {
    std::vector<double> a;
    for (const auto& p : s.points) a.push_back(std::atan2(p.y(), p.x()) * 180.0 / kPi);
    if (a.size() < 3) continue;
    std::sort(a.begin(), a.end());
    lo = std::min(lo, a.front());
    hi = std::max(hi, a.back());
    std::vector<double> gaps;
    for (std::size_t i = 1; i < a.size(); ++i)
      if (a[i] - a[i - 1] > 1e-3) gaps.push_back(a[i] - a[i - 1]);
    if (gaps.empty()) continue;
    std::nth_element(gaps.begin(), gaps.begin() + static_cast<std::ptrdiff_t>(gaps.size() / 2), gaps.end());
    res = std::min(res, gaps[gaps.size() / 2]);
  }
  if (!(res < 1e8) || !(res > 0.01))
    throw InputError(velodyne_dir, "cannot recognise the beam spacing (too few points per scan); give --lidar-model");
  res = std::round(res * 100.0) / 100.0;
  const int beams = static_cast<int>(std::lround((hi - lo) / res)) + 1;
  const double fov = std::min(360.0, beams * res);
  LidarModel m = LidarModel::planar(beams, fov, 80.0);
  char name[64];
  std::snprintf(name, sizeof name, "planar-%d-%g-80", beams, fov);
  m.name = name;
  return m;
}

void write_text(const fs::path& p, const std::string& text) { io::write_file(p.string(), text); }

}  // namespace

Lidar2dImportResult import_lidar2d(const std::string& log_dir, const std::string& out_dir,
                                   const Lidar2dImportOptions& opt) {
  if (opt.exclude_recent_frames < 0 || opt.exclude_recent_frames > 1000000)
    throw UsageError("import lidar2d: --exclude-recent must be in [0, 1000000]");
  if (!(opt.revisit_radius_m > 0)) throw UsageError("import lidar2d: --revisit-radius must be > 0");
  if (out_dir.empty()) throw UsageError("import lidar2d: --out RUN_DIR is required");
  Lidar2dImportResult r;
  r.log_dir = log_dir;
  r.out_dir = out_dir;
  const fs::path dir(log_dir), vel = dir / "velodyne", times_path = dir / "times.txt",
                               poses_path = dir / "poses_tum.txt";
  if (!fs::is_directory(dir)) throw InputError(log_dir, "not a directory (expected a lidar2d-* log)");
  if (!fs::is_directory(vel)) throw InputError(vel.string(), "missing (the scans, NNNNNN.bin)");
  if (!fs::exists(times_path)) throw InputError(times_path.string(), "missing (the scans' times)");
  if (!fs::exists(poses_path)) throw InputError(poses_path.string(), "missing (the corrected poses)");
  std::vector<fs::path> bins;
  for (const auto& e : fs::directory_iterator(vel))
    if (e.path().extension() == ".bin") bins.push_back(e.path());
  std::sort(bins.begin(), bins.end());
  if (bins.empty()) throw InputError(vel.string(), "no .bin scan");
  const std::vector<double> times = io::read_times_unordered(times_path.string());
  const std::vector<Eigen::Isometry3d> poses = read_poses(poses_path.string());
  if (times.size() != bins.size())
    throw InputError(times_path.string(), std::to_string(times.size()) + " times for " + std::to_string(bins.size()) +
                                              " scans in velodyne/");
  if (poses.size() != bins.size())
    throw InputError(poses_path.string(), std::to_string(poses.size()) + " poses for " + std::to_string(bins.size()) +
                                              " scans in velodyne/");
  const std::size_t n = bins.size();
  std::vector<LidarScan> scans;
  scans.reserve(n);
  for (const auto& b : bins) {
    scans.push_back(io::read_kitti_bin(b.string()));
    r.points += scans.back().points.size();
  }
  r.frames = n;
  if (opt.lidar_model.empty()) {
    r.lidar_model = model_from_beams(scans, vel.string());
    r.lidar_model_source = "beam angles";
  } else {
    r.lidar_model = LidarModel::by_name(opt.lidar_model);
    r.lidar_model_source = "--lidar-model";
  }

  // Stamps.
  std::vector<double> stamps = times;
  std::size_t bad = 0;
  for (std::size_t i = 1; i < n && bad == 0; ++i)
    if (!(times[i] > times[i - 1])) bad = i;
  r.stamps_source = "times.txt";
  if (bad > 0) {
    std::vector<double> steps;
    for (std::size_t i = 1; i < n; ++i)
      if (times[i] > times[i - 1] && times[i] - times[i - 1] < 10.0) steps.push_back(times[i] - times[i - 1]);
    double dt = 1.0;
    if (!steps.empty()) {
      std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2), steps.end());
      dt = steps[steps.size() / 2];
    }
    for (std::size_t i = 0; i < n; ++i) stamps[i] = static_cast<double>(i) * dt;
    char buf[200];
    std::snprintf(buf, sizeof buf, "frame i at i * %.6f s (times.txt line %zu is not after the line before)", dt,
                  bad + 1);
    r.stamps_source = buf;
    r.notes.push_back(std::string("times.txt is not increasing (line ") + std::to_string(bad + 1) +
                      "): the frames are re-timed by index; the protocol only orders them");
  }

  // The protocol: frames with a true revisit before their window.
  const auto ex = static_cast<std::size_t>(opt.exclude_recent_frames);
  std::vector<std::size_t> queries;
  const double r2 = opt.revisit_radius_m * opt.revisit_radius_m;
  for (std::size_t i = ex; i < n; ++i) {
    const Eigen::Vector2d pi = poses[i].translation().head<2>();
    for (std::size_t j = 0; j + ex < i; ++j)
      if ((poses[j].translation().head<2>() - pi).squaredNorm() <= r2) {
        queries.push_back(i);
        break;
      }
  }
  r.queries = queries.size();
  if (queries.empty())
    throw InputError(poses_path.string(), "no frame has a revisit (a frame more than " +
                                              std::to_string(opt.exclude_recent_frames) + " frames before it within " +
                                              std::to_string(opt.revisit_radius_m) + " m): nothing to evaluate");

  // Write into a staging folder beside out_dir, then rename.
  const fs::path out(out_dir);
  std::error_code ec;
  if (fs::exists(out, ec) && !opt.force)
    throw UsageError("import lidar2d: " + out_dir + " exists (use --force to replace it)");
  io::StagedDirectory stage(out_dir, opt.force);  // removed unless published
  const fs::path tmp(stage.path());
  fs::create_directories(tmp / "lidar");
  for (std::size_t i = 0; i < n; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "%06zu.bin", i);
    fs::copy_file(bins[i], tmp / "lidar" / name, fs::copy_options::overwrite_existing);
  }
  io::write_times((tmp / "lidar" / "times.txt").string(), stamps);
  Trajectory traj;
  for (std::size_t i = 0; i < n; ++i) traj.push_back({stamps[i], poses[i]});
  const std::string header = "corrected poses of " + poses_path.string() + " (pose k = scan k)";
  io::write_tum((tmp / "trajectory_gt.tum").string(), traj, header);
  io::write_tum((tmp / "trajectory_estimate.tum").string(), traj, header);
  nlohmann::ordered_json run;
  run["format"] = "radiomap-run v1";
  run["source"] = fs::absolute(dir).lexically_normal().string();
  run["importer"] = "radiomap import lidar2d";
  run["lidar_model"] = nlohmann::json::parse(lidar_model_to_json(r.lidar_model));
  run["lidar_model_source"] = r.lidar_model_source;
  run["stamps"] = r.stamps_source;
  run["frames"] = n;
  run["points"] = r.points;
  write_text(tmp / "run.json", run.dump(2) + "\n");
  // The protocol's database is every earlier frame: every frame a keyframe.
  write_text(tmp / "build.json", R"({"keyframes": {"min_distance_m": 0.0, "min_yaw_deg": 0.0}})"
                                 "\n");
  nlohmann::ordered_json p;
  p["protocol"] = "self_revisit";
  p["description"] =
      "every frame i with a true revisit (a frame j < i - exclude_recent_frames within "
      "revisit_radius_m) queries the frames j < i - exclude_recent_frames";
  p["source"] = (dir / "README.md").string();
  p["exclude_recent_frames"] = opt.exclude_recent_frames;
  p["revisit_radius_m"] = opt.revisit_radius_m;
  p["query_frames"] = queries;
  write_text(tmp / "protocol.json", p.dump() + "\n");
  stage.publish();  // an old run replaced only with --force
  return r;
}

}  // namespace radiomap::eval
