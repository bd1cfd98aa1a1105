// Stage 0 of the build: the survey's inputs (inputs.hpp).
#include "inputs.hpp"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <thread>

#include "radiomap/error.hpp"
#include "radiomap/interpolate.hpp"
#include "radiomap/io/esp32_log.hpp"
#include "radiomap/io/ilc.hpp"
#include "radiomap/io/json_reader.hpp"
#include "radiomap/io/kitti_poses.hpp"
#include "radiomap/io/text.hpp"
#include "radiomap/io/tum.hpp"
#include "radiomap/io/wigle.hpp"
#include "sha256.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace radiomap::maps::detail {
namespace {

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

InputRecord hash_input(const std::string& role, const std::string& path) {
  InputRecord r;
  r.role = role;
  r.path = path;
  r.sha256 = sha256_file(path, &r.bytes);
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

struct FileHash {
  std::string sha256;
  std::uint64_t bytes = 0;
};

/// SHA-256 of every file, `threads` files at a time (the calling thread reports the progress); a failure is the
/// first failing file's, as hashing them one after another would meet it.
std::vector<FileHash> hash_files(const std::vector<io::ScanFile>& files, int threads, const ProgressFn& progress) {
  std::vector<FileHash> out(files.size());
  std::vector<std::exception_ptr> errors(files.size());
  std::atomic<std::size_t> next{0}, done{0};
  std::atomic<bool> failed{false};
  auto work = [&](bool reports) {
    while (!failed) {
      const std::size_t i = next++;
      if (i >= files.size()) break;
      try {
        out[i].sha256 = sha256_file(files[i].path, &out[i].bytes);
      } catch (...) {
        errors[i] = std::current_exception();
        failed = true;
      }
      const std::size_t d = ++done;
      if (reports) report_progress(progress, "hash scans", d, files.size());
    }
  };
  std::vector<std::thread> helpers;
  for (int t = 1; t < threads; ++t) helpers.emplace_back(work, false);
  work(true);
  for (auto& h : helpers) h.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  report_progress(progress, "hash scans", files.size(), files.size());
  return out;
}

}  // namespace

SessionInputs read_inputs(const SurveyInput& in, const BuildConfig& cfg, const ProgressFn& progress, int threads) {
  SessionInputs s;
  if (in.wifi.empty() && in.scans_dir.empty()) throw UsageError("nothing to build: give --scans and/or --wifi");
  std::vector<WifiFormat> formats;
  for (const auto& w : in.wifi) formats.push_back(detect_wifi_format(w));
  const bool all_ilc = !formats.empty() &&
                       std::all_of(formats.begin(), formats.end(), [](WifiFormat f) { return f == WifiFormat::kIlc; });
  // An ILC path file's Wi-Fi scans, its stale records dropped and its Bluetooth LE advertisers added
  // (radio.ilc_ble_window_s), counted and noted.
  auto read_ilc_radio = [&](const std::string& path) {
    const double window = cfg.radio.ilc_ble_window_s;
    io::IlcPath p = io::read_ilc_path(path, cfg.radio.ilc_max_age_s, window > 0);
    s.stale_dropped += p.stale_dropped;
    const std::size_t added = io::add_ble_readings(p.scans, p.ble, window);
    if (added > 0) {
      char within[64];
      std::snprintf(within, sizeof within, "%g", window);
      s.notes.push_back(path + ": " + std::to_string(added) +
                        " Bluetooth LE readings added to its Wi-Fi scans (advertisers heard within " + within +
                        " s before a scan)");
    }
    return p;
  };
  auto read_wifi = [&](const std::string& path, WifiFormat f) {
    WifiInput wi;
    wi.path = path;
    if (f == WifiFormat::kEsp32) {
      wi.scans = io::read_esp32_log(path);
    } else if (f == WifiFormat::kWigle) {
      io::WigleStats ws;
      wi.scans = io::read_wigle_csv(path, &ws);
      if (ws.skipped_rows)
        s.notes.push_back(path + ": " + std::to_string(ws.skipped_rows) + " of " + std::to_string(ws.rows) +
                          " rows skipped (another radio type than WIFI, or no MAC)");
    } else {
      io::IlcPath p = read_ilc_radio(path);
      wi.scans = std::move(p.scans);
      if (wi.scans.empty()) throw InputError(path, "no TYPE_WIFI scan in the file");
    }
    return wi;
  };
  if (in.trajectory.empty()) {
    // A --wifi input that is no Wi-Fi file at all (empty, garbage) is bad input naming it (exit 3), not a usage error.
    for (std::size_t i = 0; i < in.wifi.size() && !all_ilc; ++i)
      if (formats[i] != WifiFormat::kIlc) read_wifi(in.wifi[i], formats[i]);
    if (!all_ilc)
      throw UsageError(
          "--trajectory is required unless every --wifi input is an ILC path file (whose waypoints "
          "are its trajectory)");
    if (!in.scans_dir.empty()) throw UsageError("--scans needs a --trajectory");
    for (std::size_t i = 0; i < in.wifi.size(); ++i) {
      report_progress(progress, "read inputs", i, in.wifi.size());
      const io::IlcPath p = read_ilc_radio(in.wifi[i]);
      Run run;
      run.trajectory = p.waypoints;
      run.trajectory_source = in.wifi[i];
      if (run.trajectory.empty()) throw InputError(in.wifi[i], "no TYPE_WAYPOINT line, and no --trajectory was given");
      check_trajectory(run.trajectory, in.wifi[i]);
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
    const std::vector<FileHash> hashes = hash_files(dir.files, threads, progress);
    std::string listing;
    for (std::size_t i = 0; i < dir.files.size(); ++i) {
      listing += fs::path(dir.files[i].path).filename().string() + " " + hashes[i].sha256 + "\n";
      r.bytes += hashes[i].bytes;
    }
    r.sha256 = sha256_bytes(listing);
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

}  // namespace radiomap::maps::detail
