// The map-authoring pipeline: build_store() (maps/build.hpp). Stages in the order of issue 4 "Must do".
#include "radiomap/maps/build.hpp"

#include <fcntl.h>  // AT_FDCWD
#include <octomap/OcTree.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "layers.hpp"
#include "radiomap/descriptor.hpp"
#include "radiomap/error.hpp"
#include "radiomap/interpolate.hpp"
#include "radiomap/io/cloud.hpp"
#include "radiomap/io/esp32_log.hpp"
#include "radiomap/io/ilc.hpp"
#include "radiomap/io/json_reader.hpp"
#include "radiomap/io/kitti_poses.hpp"
#include "radiomap/io/scan_dir.hpp"
#include "radiomap/io/text.hpp"
#include "radiomap/io/tum.hpp"
#include "radiomap/io/wigle.hpp"
#include "radiomap/maps/store.hpp"
#include "radiomap/maps/voxel.hpp"
#include "radiomap/version.hpp"
#include "sha256.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using ojson = nlohmann::ordered_json;

namespace radiomap::maps {
namespace {

constexpr double kPi = 3.14159265358979323846;

// ---------------------------------------------------------------------------------------------------------------
// Small helpers.

class StageClock {
 public:
  explicit StageClock(std::vector<std::pair<std::string, double>>& out) : out_(out) {}
  /// Adds the seconds since the last call (or construction) to `stage`.
  void lap(const std::string& stage) {
    const auto now = std::chrono::steady_clock::now();
    add(stage, std::chrono::duration<double>(now - last_).count());
    last_ = now;
  }
  void add(const std::string& stage, double seconds) {
    for (auto& [name, s] : out_)
      if (name == stage) {
        s += seconds;
        return;
      }
    out_.emplace_back(stage, seconds);
  }
  void reset() { last_ = std::chrono::steady_clock::now(); }

 private:
  std::vector<std::pair<std::string, double>>& out_;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

struct ScopedTimer {
  StageClock& clock;
  std::string stage;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  ~ScopedTimer() { clock.add(stage, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()); }
};

double wrap_pi(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}

std::string first_data_line(const std::string& path, bool& has_ilc_type) {
  const auto lines = io::read_lines(path);
  has_ilc_type = false;
  std::string first;
  for (std::size_t i = 0; i < lines.size() && i < 200; ++i) {
    if (lines[i].find("\tTYPE_") != std::string::npos) has_ilc_type = true;
    if (first.empty() && !lines[i].empty() && lines[i][0] != '#') first = lines[i];
  }
  return first;
}

enum class WifiFormat { kEsp32, kWigle, kIlc };

WifiFormat detect_wifi_format(const std::string& path) {
  bool ilc = false;
  const std::string first = first_data_line(path, ilc);
  if (ilc) return WifiFormat::kIlc;
  if (first.rfind("WigleWifi-", 0) == 0) return WifiFormat::kWigle;
  return WifiFormat::kEsp32;
}

std::string detect_trajectory_format(const std::string& path) {
  bool ilc = false;
  const std::string first = first_data_line(path, ilc);
  if (ilc) return "ilc";
  const std::size_t n = io::split_ws(first).size();
  if (n == 8) return "tum";
  if (n == 12) return "kitti";
  throw InputError(path, "cannot tell the trajectory format: the first data line has " + std::to_string(n) +
                             " fields (TUM has 8, KITTI 3x4 has 12, an ILC path file has TYPE_ records)");
}

// ---------------------------------------------------------------------------------------------------------------
// Inputs of one session, read and checked before anything is written.

struct WifiInput {
  std::string path;
  std::vector<WifiScan> scans;
};

struct Run {
  Trajectory trajectory;
  std::string trajectory_source;
  std::vector<io::ScanFile> scans;
  std::vector<WifiInput> wifi;
};

struct InputRecord {
  std::string role, path, sha256;
  std::uint64_t bytes = 0;
  std::size_t files = 0;  ///< for a scans directory
};

struct SessionInputs {
  std::vector<Run> runs;
  std::vector<InputRecord> records;
  std::string scans_times_source;
  std::size_t stale_dropped = 0;
  std::size_t non_monotonic_skipped = 0;
  bool has_lidar = false;
};

InputRecord hash_input(const std::string& role, const std::string& path) {
  InputRecord r;
  r.role = role;
  r.path = path;
  r.sha256 = detail::sha256_file(path, &r.bytes);
  return r;
}

Trajectory read_trajectory(const SurveyInput& in, std::vector<InputRecord>& records, std::size_t& stale,
                           const BuildConfig& cfg) {
  const std::string fmt =
      in.trajectory_format == "auto" ? detect_trajectory_format(in.trajectory) : in.trajectory_format;
  Trajectory t;
  if (fmt == "tum") {
    t = io::read_tum(in.trajectory);
  } else if (fmt == "kitti") {
    std::string times = in.trajectory_times;
    if (times.empty()) times = (fs::path(in.trajectory).parent_path() / "times.txt").string();
    t = io::read_kitti_poses(in.trajectory, times, cfg.skip_non_monotonic_stamps, &stale);
    records.push_back(hash_input("trajectory_times", times));
  } else if (fmt == "ilc") {
    const io::IlcPath p = io::read_ilc_path(in.trajectory, cfg.radio.ilc_max_age_s);
    t = p.waypoints;
    if (t.empty()) throw InputError(in.trajectory, "no TYPE_WAYPOINT line: the file cannot serve as a trajectory");
  } else {
    throw UsageError("unknown trajectory format '" + fmt + "' (auto, tum, kitti, ilc)");
  }
  check_trajectory(t, in.trajectory);
  records.insert(records.begin(), hash_input("trajectory", in.trajectory));
  return t;
}

SessionInputs read_inputs(const SurveyInput& in, const BuildConfig& cfg, const ProgressFn& progress) {
  SessionInputs s;
  if (in.wifi.empty() && in.scans_dir.empty()) throw UsageError("nothing to build: give --scans and/or --wifi");
  std::vector<WifiFormat> formats;
  for (const auto& w : in.wifi) formats.push_back(detect_wifi_format(w));
  const bool all_ilc = !formats.empty() &&
                       std::all_of(formats.begin(), formats.end(), [](WifiFormat f) { return f == WifiFormat::kIlc; });
  auto read_wifi = [&](const std::string& path, WifiFormat f) {
    WifiInput wi;
    wi.path = path;
    if (f == WifiFormat::kEsp32) {
      wi.scans = io::read_esp32_log(path);
    } else if (f == WifiFormat::kWigle) {
      wi.scans = io::read_wigle_csv(path);
    } else {
      io::IlcPath p = io::read_ilc_path(path, cfg.radio.ilc_max_age_s);
      s.stale_dropped += p.stale_dropped;
      wi.scans = std::move(p.scans);
      if (wi.scans.empty()) throw InputError(path, "no TYPE_WIFI scan in the file");
    }
    return wi;
  };
  if (in.trajectory.empty()) {
    if (!all_ilc)
      throw UsageError(
          "--trajectory is required unless every --wifi input is an ILC path file (whose waypoints "
          "are its trajectory)");
    if (!in.scans_dir.empty()) throw UsageError("--scans needs a --trajectory");
    for (std::size_t i = 0; i < in.wifi.size(); ++i) {
      report_progress(progress, "read inputs", i, in.wifi.size());
      const io::IlcPath p = io::read_ilc_path(in.wifi[i], cfg.radio.ilc_max_age_s);
      Run run;
      run.trajectory = p.waypoints;
      run.trajectory_source = in.wifi[i];
      if (run.trajectory.empty()) throw InputError(in.wifi[i], "no TYPE_WAYPOINT line, and no --trajectory was given");
      check_trajectory(run.trajectory, in.wifi[i]);
      s.stale_dropped += p.stale_dropped;
      WifiInput wi;
      wi.path = in.wifi[i];
      wi.scans = p.scans;
      if (wi.scans.empty()) throw InputError(in.wifi[i], "no TYPE_WIFI scan in the file");
      run.wifi.push_back(std::move(wi));
      s.records.push_back(hash_input("wifi+trajectory", in.wifi[i]));
      s.runs.push_back(std::move(run));
    }
    return s;
  }
  Run run;
  run.trajectory = read_trajectory(in, s.records, s.non_monotonic_skipped, cfg);
  run.trajectory_source = in.trajectory;
  if (!in.scans_dir.empty()) {
    const io::ScanDirectory dir = io::list_scans(in.scans_dir, in.scans_times, cfg.skip_non_monotonic_stamps);
    s.non_monotonic_skipped += dir.non_monotonic_skipped;
    run.scans = dir.files;
    s.scans_times_source = dir.times_source;
    s.has_lidar = true;
    // One record for the directory: SHA-256 over "name sha256\n" of every scan file in name order.
    InputRecord r;
    r.role = "scans";
    r.path = in.scans_dir;
    std::string listing;
    for (std::size_t i = 0; i < dir.files.size(); ++i) {
      report_progress(progress, "hash scans", i, dir.files.size());
      std::uint64_t b = 0;
      listing +=
          fs::path(dir.files[i].path).filename().string() + " " + detail::sha256_file(dir.files[i].path, &b) + "\n";
      r.bytes += b;
    }
    report_progress(progress, "hash scans", dir.files.size(), dir.files.size());
    r.sha256 = detail::sha256_bytes(listing);
    r.files = dir.files.size();
    s.records.push_back(r);
    if (dir.times_source != "file names") s.records.push_back(hash_input("scans_times", dir.times_source));
  }
  for (std::size_t i = 0; i < in.wifi.size(); ++i) {
    run.wifi.push_back(read_wifi(in.wifi[i], formats[i]));
    s.records.push_back(hash_input("wifi", in.wifi[i]));
  }
  s.runs.push_back(std::move(run));
  return s;
}

std::optional<LidarModel> model_from_run_json(const std::string& scans_dir) {
  for (const fs::path& p :
       {fs::path(scans_dir) / "run.json", fs::path(scans_dir).lexically_normal().parent_path() / "run.json",
        fs::path(scans_dir).parent_path().parent_path() / "run.json"}) {
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) continue;
    const json j = io::parse_json_object(io::read_file(p.string()), p.string());
    const json& m = io::JsonReader(p.string()).required(j, "lidar_model", "");
    if (m.is_string()) {
      try {
        return LidarModel::by_name(m.get<std::string>());
      } catch (const UsageError& e) {
        throw InputError(p.string(), 0, "lidar_model", e.what());
      }
    }
    if (m.is_object()) return lidar_model_from_json(m.dump(), p.string());
    throw InputError(p.string(), 0, "lidar_model", "expected a name or an object");
  }
  return std::nullopt;
}

// ---------------------------------------------------------------------------------------------------------------
// Stage 2: keyframe selection by travelled distance and yaw change.

struct KeyframeSelector {
  BuildConfig::Keyframes config;
  bool have_last = false;
  Eigen::Vector3d last_position = Eigen::Vector3d::Zero();  // previous in-span frame
  double travelled_m = 0.0;                                 // since the last keyframe
  double keyframe_yaw = 0.0;

  void reset() {
    have_last = false;
    travelled_m = 0.0;
  }
  /// Feeds the next in-span frame; true when it should become a keyframe.
  bool offer(const Eigen::Isometry3d& T_map_robot, bool& first) {
    first = !have_last;
    if (have_last) travelled_m += (T_map_robot.translation() - last_position).norm();
    last_position = T_map_robot.translation();
    have_last = true;
    if (first) return true;
    const double dyaw = std::abs(wrap_pi(yaw_of(T_map_robot) - keyframe_yaw)) * 180.0 / kPi;
    return travelled_m >= config.min_distance_m || dyaw >= config.min_yaw_deg;
  }
  void accept(const Eigen::Isometry3d& T_map_robot) {
    travelled_m = 0.0;
    keyframe_yaw = yaw_of(T_map_robot);
  }
};

// ---------------------------------------------------------------------------------------------------------------
// Stage 5: AP inventory from the fingerprints (RSSI-power-weighted centroid of the strongest fingerprints).

std::vector<ApInfo> ap_inventory(const std::vector<Fingerprint>& fps, const BuildConfig::Radio& cfg) {
  struct Obs {
    int rssi;
    std::size_t fp;
    const ApReading* reading;
  };
  std::map<Mac, std::vector<Obs>> by_mac;
  for (std::size_t i = 0; i < fps.size(); ++i)
    for (const auto& r : fps[i].readings) by_mac[r.mac].push_back({r.rssi_dbm, i, &r});
  std::vector<ApInfo> out;
  for (auto& [mac, obs] : by_mac) {
    // Strongest first; ties by fingerprint order (deterministic).
    std::stable_sort(obs.begin(), obs.end(), [](const Obs& a, const Obs& b) { return a.rssi > b.rssi; });
    ApInfo a;
    a.mac = mac;
    a.ssid = obs.front().reading->ssid;
    a.channel = obs.front().reading->channel;
    a.times_heard = static_cast<std::uint32_t>(obs.size());
    a.strongest_rssi_dbm = obs.front().rssi;
    if (static_cast<int>(obs.size()) >= cfg.ap_min_fingerprints) {
      const std::size_t n = std::min<std::size_t>(obs.size(), static_cast<std::size_t>(cfg.ap_strongest_n));
      double wsum = 0;
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      std::vector<double> w(n);
      for (std::size_t i = 0; i < n; ++i) {
        w[i] = std::pow(10.0, (obs[i].rssi - a.strongest_rssi_dbm) / 10.0);  // received power relative to max
        c += w[i] * fps[obs[i].fp].position_map;
        wsum += w[i];
      }
      c /= wsum;
      double var = 0;
      for (std::size_t i = 0; i < n; ++i) var += w[i] * (fps[obs[i].fp].position_map - c).head<2>().squaredNorm();
      a.position_valid = true;
      a.position_map = c;
      a.position_sigma_m = std::sqrt(var / wsum);
    }
    out.push_back(std::move(a));
  }
  return out;
}

// ---------------------------------------------------------------------------------------------------------------
// Publishing: temporary sibling directory, atomic rename / exchange.

bool pid_alive(long pid) { return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM; }

/// Removes ".NAME.tmp-PID" / ".NAME.old-PID" siblings left by killed builds (their PID no longer runs).
void remove_stale_temporaries(const fs::path& parent, const std::string& name) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    const std::string n = e.path().filename().string();
    for (const std::string& prefix : {"." + name + ".tmp-", "." + name + ".old-"}) {
      if (n.rfind(prefix, 0) != 0) continue;
      const std::string pid = n.substr(prefix.size());
      if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
      if (!pid_alive(std::stol(pid))) fs::remove_all(e.path(), ec);
    }
  }
}

struct TempDir {
  fs::path path;
  bool keep = false;
  ~TempDir() {
    if (!keep && !path.empty()) {
      std::error_code ec;
      fs::remove_all(path, ec);
    }
  }
};

void publish(const fs::path& tmp, const fs::path& out) {
  std::error_code ec;
  if (!fs::exists(out, ec)) {
    if (std::rename(tmp.c_str(), out.c_str()) != 0)
      throw IoError(out.string() + ": cannot publish (rename from " + tmp.string() + "): " + std::strerror(errno));
    return;
  }
  // Atomic swap of the two directories: readers see the old store or the new one, never neither.
  if (::renameat2(AT_FDCWD, tmp.c_str(), AT_FDCWD, out.c_str(), RENAME_EXCHANGE) == 0) {
    fs::remove_all(tmp, ec);  // now holds the previous version
    return;
  }
  if (errno != EINVAL && errno != ENOSYS)
    throw IoError(out.string() + ": cannot publish (exchange with " + tmp.string() + "): " + std::strerror(errno));
  // File system without RENAME_EXCHANGE: move the old store aside first (a short window without a store).
  fs::path old = out.parent_path() / ("." + out.filename().string() + ".old-" + std::to_string(::getpid()));
  if (std::rename(out.c_str(), old.c_str()) != 0 || std::rename(tmp.c_str(), out.c_str()) != 0)
    throw IoError(out.string() + ": cannot publish: " + std::strerror(errno));
  fs::remove_all(old, ec);
}

void link_or_copy(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::create_directories(to.parent_path());
  fs::create_hard_link(from, to, ec);
  if (ec) fs::copy_file(from, to, fs::copy_options::overwrite_existing);
}

ojson input_json(const InputRecord& r) {
  ojson j;
  j["role"] = r.role;
  j["path"] = r.path;
  j["sha256"] = r.sha256;
  j["bytes"] = r.bytes;
  if (r.role == "scans") j["files"] = r.files;
  return j;
}

std::string numbered(const char* pattern, unsigned long a, unsigned long b = 0) {
  char buf[64];
  std::snprintf(buf, sizeof buf, pattern, a, b);
  return buf;
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------------

BuildResult build_store(const BuildRequest& req) {
  BuildResult result;
  StageClock clock(result.stage_seconds);
  const bool append = !req.append_to.empty();
  const fs::path out = fs::path(req.out_dir.empty() ? req.append_to : req.out_dir).lexically_normal();
  if (out.empty() || out.filename().empty()) throw UsageError("build: no output store directory (--out)");
  std::error_code ec;

  // The previous version (append) and the parameters.
  std::optional<Store> previous;
  json prev_manifest;
  BuildConfig cfg = req.config;
  if (append) {
    previous = Store::open(req.append_to);
    prev_manifest = json::parse(previous->manifest_json());
    cfg = BuildConfig::from_json(prev_manifest.at("parameters").dump(), req.append_to + "/manifest.json");
  }
  const bool in_place = append && fs::exists(out, ec) && fs::equivalent(out, req.append_to, ec);
  if (fs::exists(out, ec) && !in_place) {
    if (!req.force) throw UsageError(out.string() + ": already exists (use --force to replace it)");
    const bool is_store = fs::is_regular_file(out / "manifest.json", ec);
    const bool is_empty_dir = fs::is_directory(out, ec) && fs::is_empty(out, ec);
    if (!is_store && !is_empty_dir)
      throw UsageError(out.string() + ": exists and is not a radiomap store; refusing to replace it");
  }

  // Stage 0: read and check every input before writing anything.
  clock.reset();
  report_progress(req.progress, "read inputs", 0, 0);
  SessionInputs inputs = read_inputs(req.input, cfg, req.progress);
  clock.lap("read_inputs");

  std::optional<LidarModel> model = req.input.lidar_model;
  if (inputs.has_lidar && !model) model = model_from_run_json(req.input.scans_dir);
  if (inputs.has_lidar && !model && previous && !previous->lidar_model().name.empty()) model = previous->lidar_model();
  if (inputs.has_lidar && !model)
    throw UsageError(
        "no LiDAR model: give --lidar-model NAME or put a run.json with \"lidar_model\" next to the scans");
  if (previous && model && !previous->lidar_model().name.empty() &&
      lidar_model_to_json(*model) != lidar_model_to_json(previous->lidar_model()))
    throw UsageError("--append: the survey's LiDAR model '" + model->name + "' differs from the store's '" +
                     previous->lidar_model().name + "'");
  if (!model && previous && !previous->lidar_model().name.empty()) model = previous->lidar_model();

  const std::uint32_t session = previous ? static_cast<std::uint32_t>(prev_manifest.at("sessions").size()) : 0;
  result.session = session;
  result.store_version = previous ? previous->store_version() + 1 : 1;
  result.runs = inputs.runs.size();

  // The temporary directory (removed on any throw).
  const fs::path parent = out.parent_path().empty() ? fs::path(".") : out.parent_path();
  fs::create_directories(parent, ec);
  remove_stale_temporaries(parent, out.filename().string());
  TempDir tmp;
  tmp.path = parent / ("." + out.filename().string() + ".tmp-" + std::to_string(::getpid()));
  fs::remove_all(tmp.path, ec);
  if (!fs::create_directory(tmp.path, ec)) throw IoError(tmp.path.string() + ": cannot create: " + ec.message());

  // Carry the previous version's immutable layers over (hard links).
  std::vector<LayerInfo> layers;
  std::vector<Keyframe> keyframes;
  std::vector<Descriptor> descriptors;
  std::vector<Fingerprint> fingerprints;
  if (previous) {
    for (const auto& l : previous->layers())
      if (l.name.rfind("trajectory/", 0) == 0 || l.name.rfind("keyframe_cloud/", 0) == 0) {
        link_or_copy(fs::path(previous->dir()) / l.file, tmp.path / l.file);
        layers.push_back(l);
      }
    keyframes = previous->keyframes();
    descriptors = previous->descriptors();
    fingerprints = previous->fingerprints();
  }
  clock.lap("carry_previous");

  // Descriptor extractor (same name and parameters as the store's when appending).
  std::string extractor_name, extractor_params;
  std::unique_ptr<DescriptorExtractor> extractor;
  if (model && inputs.has_lidar) {
    std::string name = cfg.descriptors.extractor, params = cfg.descriptors.params_json;
    if (previous && !previous->extractor_name().empty()) {
      name = previous->extractor_name();
      params = previous->extractor_params_json();
    }
    extractor = make_extractor(name, *model, params);
    extractor_name = extractor->name();
    extractor_params = extractor->params_json();
  }
  if (previous && !previous->extractor_name().empty() && extractor_name.empty()) {
    extractor_name = previous->extractor_name();
    extractor_params = previous->extractor_params_json();
  }
  if (previous && !previous->extractor_name().empty() && inputs.has_lidar && extractor_name.empty())
    throw UsageError("--append: the store has descriptors but this radiomap was built without an extractor");

  // Stages 1-4 over the LiDAR frames, streamed: pose, keyframe, map accumulation, keyframe cloud, descriptor,
  // OctoMap insertion. Only frames that are keyframes or on the map stride are read.
  const bool any_lidar = inputs.has_lidar || (previous && !previous->keyframes().empty());
  std::unique_ptr<VoxelGrid> grid;
  std::unique_ptr<octomap::OcTree> tree;
  if (any_lidar) {
    grid = std::make_unique<VoxelGrid>(cfg.map.voxel_m);
    tree = std::make_unique<octomap::OcTree>(cfg.octomap.resolution_m);
    if (previous && !previous->map_cloud_path().empty()) {
      ScopedTimer t{clock, "carry_previous"};
      for (const auto& p : previous->load_map_cloud()) grid->add(p);
      if (!tree->readBinary(previous->octomap_path()))
        throw InputError(previous->octomap_path(), "OctoMap could not read the previous version's .bt");
    }
  }
  fs::create_directories(tmp.path / "keyframes");
  io::CloudReadOptions read_opt;
  read_opt.allow_empty = cfg.skip_empty_scans;
  for (const Run& run : inputs.runs) {
    KeyframeSelector selector{cfg.keyframes};
    std::size_t in_span_index = 0;
    for (std::size_t i = 0; i < run.scans.size(); ++i) {
      report_progress(req.progress, "frames", i, run.scans.size());
      const io::ScanFile& f = run.scans[i];
      ++result.frames_total;
      const auto pose = interpolate_pose(run.trajectory, f.stamp);
      if (!pose) {
        ++result.frames_outside_span;
        continue;
      }
      ++result.frames_in_span;
      bool first = false;
      const bool want_keyframe = selector.offer(*pose, first);
      const bool on_stride = (in_span_index++ % static_cast<std::size_t>(cfg.map.frame_stride)) == 0;
      if (!want_keyframe && !on_stride) continue;
      LidarScan scan;
      {
        ScopedTimer t{clock, "read_scans"};
        scan = io::read_scan(f.path, read_opt);
        scan.stamp = f.stamp;
      }
      if (scan.points.empty()) {
        ++result.frames_empty_skipped;
        continue;
      }
      const Eigen::Isometry3f T = pose->cast<float>();
      std::vector<Eigen::Vector3f> in_map(scan.points.size());
      {
        ScopedTimer t{clock, "map_accumulate"};
        for (std::size_t k = 0; k < scan.points.size(); ++k) {
          in_map[k] = T * scan.points[k];
          grid->add(in_map[k]);
        }
      }
      if (!want_keyframe) continue;
      selector.accept(*pose);
      Keyframe kf;
      kf.id = static_cast<std::uint32_t>(keyframes.size());
      kf.stamp = f.stamp;
      kf.T_map_robot = *pose;
      kf.session = session;
      kf.cloud_file = numbered("keyframes/%06lu.pcd", kf.id);
      {
        ScopedTimer t{clock, "keyframe_clouds"};
        io::write_pcd_binary((tmp.path / kf.cloud_file).string(), scan);
      }
      if (extractor) {
        ScopedTimer t{clock, "descriptors"};
        descriptors.push_back(extractor->extract(scan));
      }
      {
        ScopedTimer t{clock, "octomap_insert"};
        octomap::Pointcloud pc;
        pc.reserve(in_map.size());
        for (const auto& p : in_map) pc.push_back(p.x(), p.y(), p.z());
        const Eigen::Vector3d o = pose->translation();
        tree->insertPointCloud(
            pc, octomap::point3d(static_cast<float>(o.x()), static_cast<float>(o.y()), static_cast<float>(o.z())),
            cfg.octomap.max_range_m, false, true);
      }
      keyframes.push_back(std::move(kf));
      ++result.keyframes_added;
    }
    report_progress(req.progress, "frames", run.scans.size(), run.scans.size());
  }
  if (inputs.has_lidar && result.frames_in_span == 0)
    throw InputError(req.input.scans_dir, "no LiDAR frame inside the trajectory's time span [" +
                                              std::to_string(inputs.runs[0].trajectory.front().stamp) + ", " +
                                              std::to_string(inputs.runs[0].trajectory.back().stamp) + "] s");
  if (inputs.has_lidar && result.keyframes_added == 0)
    throw InputError(req.input.scans_dir, "every LiDAR frame inside the trajectory's span is empty");
  clock.reset();

  // Stage 5: the radio layer.
  for (const Run& run : inputs.runs)
    for (const WifiInput& w : run.wifi) {
      std::size_t inside = 0;
      for (const WifiScan& scan : w.scans) {
        ++result.wifi_scans_total;
        const auto pose = interpolate_pose(run.trajectory, scan.stamp);
        if (!pose) {
          ++result.wifi_scans_outside_span;
          continue;
        }
        Fingerprint fp;
        fp.stamp = scan.stamp;
        fp.position_map = pose->translation();
        fp.session = session;
        fp.readings = scan.readings;
        fingerprints.push_back(std::move(fp));
        ++inside;
      }
      result.wifi_scans_in_span += inside;
      if (inside == 0)
        throw InputError(
            w.path, "no Wi-Fi scan inside the trajectory's time span [" + std::to_string(run.trajectory.front().stamp) +
                        ", " + std::to_string(run.trajectory.back().stamp) + "] s (its " +
                        std::to_string(w.scans.size()) + " scans span [" + std::to_string(w.scans.front().stamp) +
                        ", " + std::to_string(w.scans.back().stamp) + "] s)");
    }
  result.wifi_stale_readings_dropped = inputs.stale_dropped;
  result.non_monotonic_skipped = inputs.non_monotonic_skipped;
  const std::vector<ApInfo> aps = ap_inventory(fingerprints, cfg.radio);
  clock.lap("radio");

  // Write the layers.
  std::vector<std::pair<std::string, std::string>> new_layers;  // (name, file)
  fs::create_directories(tmp.path / "trajectory");
  std::size_t poses = previous ? previous->trajectory().size() : 0;
  ojson runs_json = ojson::array();
  for (std::size_t r = 0; r < inputs.runs.size(); ++r) {
    const std::string file = numbered("trajectory/s%02lu_r%02lu.tum", session, r);
    io::write_tum((tmp.path / file).string(), inputs.runs[r].trajectory,
                  "radiomap trajectory, session " + std::to_string(session) + " run " + std::to_string(r) +
                      " (T_map_robot), from " + inputs.runs[r].trajectory_source);
    new_layers.emplace_back(fs::path(file).replace_extension().string(), file);
    poses += inputs.runs[r].trajectory.size();
    ojson rj;
    rj["run"] = r;
    rj["trajectory"] = file;
    rj["trajectory_source"] = inputs.runs[r].trajectory_source;
    rj["poses"] = inputs.runs[r].trajectory.size();
    runs_json.push_back(rj);
  }
  for (std::size_t k = keyframes.size() - result.keyframes_added; k < keyframes.size(); ++k)
    new_layers.emplace_back("keyframe_cloud/" + fs::path(keyframes[k].cloud_file).stem().string(),
                            keyframes[k].cloud_file);
  if (!keyframes.empty() || any_lidar) {
    detail::write_keyframes_csv((tmp.path / "keyframes.csv").string(), keyframes);
    new_layers.emplace_back("keyframes", "keyframes.csv");
  }
  if (!extractor_name.empty() && !keyframes.empty()) {
    if (descriptors.size() != keyframes.size())
      throw UsageError("internal: " + std::to_string(descriptors.size()) + " descriptors for " +
                       std::to_string(keyframes.size()) + " keyframes");
    detail::write_descriptors_npy((tmp.path / "descriptors.npy").string(), descriptors);
    new_layers.emplace_back("descriptors", "descriptors.npy");
    result.descriptors_written = true;
    result.extractor_name = extractor_name;
  } else if (any_lidar) {
    result.notes.push_back("no descriptor layer: this radiomap was built without radiomap_descriptors");
  }
  if (grid) {
    const auto centroids = grid->centroids();
    result.map_points = centroids.size();
    io::write_pcd_binary((tmp.path / "map_cloud.pcd").string(), centroids);
    new_layers.emplace_back("map_cloud", "map_cloud.pcd");
    clock.lap("map_cloud_write");
    tree->prune();
    result.octomap_leaves = tree->getNumLeafNodes();
    if (!tree->writeBinary((tmp.path / "octomap.bt").string()))
      throw IoError((tmp.path / "octomap.bt").string() + ": OctoMap could not write it");
    new_layers.emplace_back("octomap", "octomap.bt");
    clock.lap("octomap_write");
  }
  detail::write_fingerprints_csv((tmp.path / "fingerprints.csv").string(), fingerprints);
  new_layers.emplace_back("fingerprints", "fingerprints.csv");
  detail::write_aps_csv((tmp.path / "aps.csv").string(), aps);
  new_layers.emplace_back("aps", "aps.csv");
  clock.lap("layers_write");

  // Checksums of the new layers (carried ones keep theirs: the files are the same bytes).
  for (std::size_t i = 0; i < new_layers.size(); ++i) {
    report_progress(req.progress, "checksums", i, new_layers.size());
    LayerInfo l;
    l.name = new_layers[i].first;
    l.file = new_layers[i].second;
    l.sha256 = detail::sha256_file((tmp.path / l.file).string(), &l.bytes);
    layers.push_back(std::move(l));
  }
  // Manifest order: trajectories, keyframe clouds (by file), then the other layers.
  auto rank = [](const LayerInfo& l) {
    if (l.name.rfind("trajectory/", 0) == 0) return 0;
    if (l.name.rfind("keyframe_cloud/", 0) == 0) return 1;
    return 2;
  };
  std::stable_sort(layers.begin(), layers.end(), [&](const LayerInfo& a, const LayerInfo& b) {
    if (rank(a) != rank(b)) return rank(a) < rank(b);
    if (rank(a) < 2) return a.file < b.file;
    return false;
  });
  clock.lap("checksums");

  result.keyframes_total = keyframes.size();
  result.fingerprints_total = fingerprints.size();
  result.aps_total = aps.size();
  for (const auto& a : aps) result.aps_with_position += a.position_valid ? 1 : 0;
  if (result.frames_outside_span)
    result.notes.push_back(std::to_string(result.frames_outside_span) +
                           " LiDAR frames outside the trajectory's time span were skipped (not extrapolated)");
  if (result.frames_empty_skipped)
    result.notes.push_back(std::to_string(result.frames_empty_skipped) + " empty LiDAR scans were skipped");
  if (result.non_monotonic_skipped)
    result.notes.push_back(std::to_string(result.non_monotonic_skipped) +
                           " poses / scan files with a non-increasing stamp were skipped");
  if (result.wifi_scans_outside_span)
    result.notes.push_back(std::to_string(result.wifi_scans_outside_span) +
                           " Wi-Fi scans outside the trajectory's time span were skipped (not extrapolated)");

  // The manifest: everything but "timing" is a function of the inputs.
  ojson m;
  m["format"] = "radiomap-store";
  m["schema_version"] = kSchemaVersion;
  m["tool_version"] = kVersion;
  m["store_version"] = result.store_version;
  m["parameters"] = ojson::parse(cfg.to_json());
  m["lidar_model"] = model ? ojson::parse(lidar_model_to_json(*model)) : ojson();
  if (!extractor_name.empty() && !keyframes.empty()) {
    m["extractor"]["name"] = extractor_name;
    m["extractor"]["params"] = extractor_params.empty() ? ojson::object() : ojson::parse(extractor_params);
  } else {
    m["extractor"] = ojson();
  }
  m["sessions"] = ojson::array();
  if (previous)
    for (const auto& s : prev_manifest.at("sessions")) m["sessions"].push_back(ojson::parse(s.dump()));
  ojson sj;
  sj["session"] = session;
  sj["inputs"] = ojson::array();
  for (const auto& r : inputs.records) sj["inputs"].push_back(input_json(r));
  if (!inputs.scans_times_source.empty()) sj["scan_times_from"] = inputs.scans_times_source;
  sj["runs"] = runs_json;
  ojson& c = sj["counts"];
  c["frames"] = result.frames_total;
  c["frames_in_span"] = result.frames_in_span;
  c["frames_outside_span"] = result.frames_outside_span;
  c["frames_empty_skipped"] = result.frames_empty_skipped;
  c["non_monotonic_skipped"] = result.non_monotonic_skipped;
  c["keyframes"] = result.keyframes_added;
  c["wifi_scans"] = result.wifi_scans_total;
  c["wifi_scans_in_span"] = result.wifi_scans_in_span;
  c["wifi_scans_outside_span"] = result.wifi_scans_outside_span;
  c["wifi_stale_readings_dropped"] = result.wifi_stale_readings_dropped;
  m["sessions"].push_back(sj);
  m["counts"]["poses"] = poses;
  m["counts"]["keyframes"] = keyframes.size();
  m["counts"]["fingerprints"] = fingerprints.size();
  m["counts"]["aps"] = aps.size();
  m["counts"]["aps_with_position"] = result.aps_with_position;
  m["counts"]["map_points"] = result.map_points;
  m["counts"]["octomap_leaves"] = result.octomap_leaves;
  m["layers"] = ojson::array();
  for (const auto& l : layers) {
    ojson lj;
    lj["name"] = l.name;
    lj["file"] = l.file;
    lj["sha256"] = l.sha256;
    lj["bytes"] = l.bytes;
    m["layers"].push_back(lj);
  }
  clock.lap("manifest");
  ojson timing = ojson::object();
  if (previous && prev_manifest.contains("timing"))
    for (auto it = prev_manifest["timing"].begin(); it != prev_manifest["timing"].end(); ++it)
      timing[it.key()] = ojson::parse(it.value().dump());
  ojson& st = timing["session_" + std::to_string(session)];
  for (const auto& [name, s] : result.stage_seconds) st[name] = s;
  m["timing"] = timing;
  detail::write_text_file((tmp.path / "manifest.json").string(), m.dump(2) + "\n");

  publish(tmp.path, out);
  tmp.keep = true;
  result.store_dir = out.string();
  return result;
}

}  // namespace radiomap::maps
