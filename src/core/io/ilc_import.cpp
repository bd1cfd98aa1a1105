// `radiomap import ilc`: an ILC floor folder -> a map run and a query run (ilc_import.hpp).
#include "radiomap/io/ilc_import.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "radiomap/error.hpp"
#include "radiomap/interpolate.hpp"
#include "radiomap/io/atomic_file.hpp"
#include "radiomap/io/esp32_log.hpp"
#include "radiomap/io/ilc.hpp"
#include "radiomap/io/staged_dir.hpp"
#include "radiomap/io/tum.hpp"

namespace radiomap::io {
namespace fs = std::filesystem;

namespace {

/// One walk as it goes into a run.
struct Walk {
  std::size_t index = 0;  ///< in file-name order
  std::string file;       ///< path
  Trajectory waypoints;
  std::vector<WifiScan> scans;  ///< kept scans, in time order
  Trajectory scan_poses;        ///< ground truth at each kept scan
  std::size_t records = 0, stale = 0, other_band = 0, outside = 0, empty = 0;
  std::size_t ble_records = 0, ble_readings = 0;  ///< Bluetooth LE advertisements read, readings added to scans
};

/// The kept channel of a record, or 0 when its band is not one the ESP32 log holds.
int kept_channel(int freq_mhz) {
  const int band = band_of_frequency(freq_mhz), ch = channel_of_frequency(freq_mhz);
  if (band == 2) return ch;
  if (band == 5 && ch >= 32 && ch <= 177) return ch;
  return 0;
}

Walk read_walk(const fs::path& file, std::size_t index, double max_age_s, double ble_window_s) {
  Walk w;
  w.index = index;
  w.file = file.string();
  IlcPath p = read_ilc_path(w.file, max_age_s, ble_window_s > 0);
  w.ble_records = p.ble.size();
  if (p.waypoints.empty()) throw InputError(w.file, "no TYPE_WAYPOINT line: the walk's scans cannot be placed");
  check_trajectory(p.waypoints, w.file);
  w.waypoints = std::move(p.waypoints);
  w.stale = p.stale_dropped;
  for (std::size_t s = 0; s < p.scans.size(); ++s) {
    WifiScan scan;
    scan.stamp = p.scans[s].stamp;
    for (std::size_t r = 0; r < p.scans[s].readings.size(); ++r) {
      ApReading a = p.scans[s].readings[r];
      a.channel = kept_channel(p.freq_mhz[s][r]);
      if (a.channel == 0) {
        ++w.other_band;
        continue;
      }
      scan.readings.push_back(std::move(a));
    }
    if (scan.readings.empty()) {
      ++w.empty;
      continue;
    }
    const auto pose = interpolate_pose(w.waypoints, scan.stamp);
    if (!pose) {
      ++w.outside;
      continue;
    }
    w.records += scan.readings.size();
    w.scans.push_back(std::move(scan));
    w.scan_poses.push_back({w.scans.back().stamp, *pose});
  }
  w.ble_readings = add_ble_readings(w.scans, p.ble, ble_window_s);
  for (WifiScan& scan : w.scans)
    std::sort(scan.readings.begin(), scan.readings.end(),
              [](const ApReading& a, const ApReading& b) { return a.mac < b.mac; });
  return w;
}

double round6(double v) { return std::round(v * 1e6) / 1e6; }

/// Writes one run into `dir` (walks in time order, checked not to overlap).
IlcImportResult::Run write_run(const fs::path& dir, const std::string& name, std::vector<const Walk*> walks,
                               const std::string& floor_dir, const IlcImportOptions& opt) {
  IlcImportResult::Run run;
  run.name = name;
  run.walks = walks.size();
  std::sort(walks.begin(), walks.end(), [](const Walk* a, const Walk* b) {
    return a->waypoints.front().stamp < b->waypoints.front().stamp ||
           (a->waypoints.front().stamp == b->waypoints.front().stamp && a->index < b->index);
  });
  for (std::size_t i = 1; i < walks.size(); ++i)
    if (!(walks[i]->waypoints.front().stamp > walks[i - 1]->waypoints.back().stamp))
      throw InputError(walks[i]->file, "the walk overlaps " + fs::path(walks[i - 1]->file).filename().string() +
                                           " in time (its first waypoint is not after that walk's last one): a run "
                                           "holds one trajectory, its walks one after the other");
  Trajectory trajectory, scan_poses;
  std::vector<WifiScan> scans;
  for (const Walk* w : walks) {
    trajectory.insert(trajectory.end(), w->waypoints.begin(), w->waypoints.end());
    scan_poses.insert(scan_poses.end(), w->scan_poses.begin(), w->scan_poses.end());
    scans.insert(scans.end(), w->scans.begin(), w->scans.end());
    run.records += w->records;
    run.ble_readings += w->ble_readings;
  }
  run.scans = scans.size();
  run.waypoints = trajectory.size();
  if (scans.empty())
    throw InputError(floor_dir, "no usable Wi-Fi scan in the " + name + " walks (" + std::to_string(walks.size()) +
                                    " walks): the " + name + " run would be empty");
  fs::create_directories(dir);
  write_esp32_log((dir / "wifi.log").string(), scans);
  write_tum((dir / "trajectory_gt.tum").string(), trajectory,
            "radiomap import ilc: the walks' TYPE_WAYPOINT ground truth, walk after walk");
  write_tum((dir / "wifi_gt.tum").string(), scan_poses,
            "radiomap import ilc: ground truth at each Wi-Fi scan stamp (its walk's waypoints interpolated)");

  nlohmann::ordered_json j;
  j["format"] = "radiomap-run v1";
  j["run"] = name;
  j["source"] = "ilc";
  j["floor"] = fs::path(floor_dir).filename().string();
  j["protocol"] = "walks sorted by file name; walk i is a query walk when i % " + std::to_string(opt.query_every) +
                  " == 0, the others build the radio map";
  j["role"] = name == "map" ? "map" : "query";
  j["max_age_s"] = opt.max_age_s;
  j["ble_window_s"] = opt.ble_window_s;
  auto& jw = j["walks"] = nlohmann::ordered_json::array();
  std::vector<const Walk*> by_index = walks;
  std::sort(by_index.begin(), by_index.end(), [](const Walk* a, const Walk* b) { return a->index < b->index; });
  std::size_t stale = 0, other = 0, outside = 0, empty = 0;
  for (const Walk* w : by_index) {
    jw.push_back({{"file", fs::path(w->file).filename().string()},
                  {"index", w->index},
                  {"waypoints", w->waypoints.size()},
                  {"wifi_scans", w->scans.size()},
                  {"wifi_records", w->records},
                  {"ble_records", w->ble_records},
                  {"ble_readings", w->ble_readings},
                  {"records_stale_dropped", w->stale},
                  {"records_other_band_dropped", w->other_band},
                  {"scans_outside_waypoints", w->outside},
                  {"scans_without_records", w->empty}});
    stale += w->stale;
    other += w->other_band;
    outside += w->outside;
    empty += w->empty;
  }
  j["start_time_s"] = round6(trajectory.front().stamp);
  j["end_time_s"] = round6(trajectory.back().stamp);
  j["poses"] = trajectory.size();
  j["frames"] = 0;
  j["wifi_scans"] = scans.size();
  j["wifi_records"] = run.records;
  j["ble_readings"] = run.ble_readings;
  j["records_stale_dropped"] = stale;
  j["records_other_band_dropped"] = other;
  j["scans_outside_waypoints"] = outside;
  j["scans_without_records"] = empty;
  j["files"] = {{"trajectory_gt", "trajectory_gt.tum"}, {"wifi_log", "wifi.log"}, {"wifi_gt", "wifi_gt.tum"}};
  write_file_atomic((dir / "run.json").string(), j.dump(2) + "\n");
  return run;
}

}  // namespace

IlcImportResult import_ilc_floor(const std::string& floor_dir, const std::string& out_dir,
                                 const IlcImportOptions& options) {
  if (options.query_every < 2) throw UsageError("import ilc: query_every must be >= 2");
  if (!std::isfinite(options.max_age_s)) throw UsageError("import ilc: max_age_s must be finite");
  if (!(std::isfinite(options.ble_window_s) && options.ble_window_s >= 0))
    throw UsageError("import ilc: ble_window_s must be finite and >= 0");
  IlcImportResult res;
  res.floor_dir = floor_dir;
  const fs::path paths = fs::path(floor_dir) / "paths";
  std::error_code ec;
  if (!fs::is_directory(paths, ec))
    throw InputError(paths.string(), "no such folder: an ILC floor folder holds its walks in paths/*.txt");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(paths))
    if (e.is_regular_file() && e.path().extension() == ".txt") files.push_back(e.path());
  std::sort(files.begin(), files.end(),
            [](const fs::path& a, const fs::path& b) { return a.filename().string() < b.filename().string(); });
  if (files.size() < static_cast<std::size_t>(2))
    throw InputError(paths.string(), std::to_string(files.size()) +
                                         " walk file(s) (*.txt): a map run and a query run need two walks at least");
  // Refuse an existing output before reading anything.
  io::StagedDirectory stage(out_dir, options.force);
  res.out_dir = stage.final_path();

  std::vector<Walk> walks;
  walks.reserve(files.size());
  for (std::size_t i = 0; i < files.size(); ++i) {
    report_progress(options.progress, "read walks", i, files.size());
    walks.push_back(read_walk(files[i], i, options.max_age_s, options.ble_window_s));
  }
  report_progress(options.progress, "read walks", files.size(), files.size());
  std::vector<const Walk*> map_walks, query_walks;
  for (const Walk& w : walks) {
    (w.index % static_cast<std::size_t>(options.query_every) == 0 ? query_walks : map_walks).push_back(&w);
    res.records_stale_dropped += w.stale;
    res.records_other_band_dropped += w.other_band;
    res.scans_outside_waypoints += w.outside;
    if (w.scans.empty()) ++res.walks_without_wifi;
  }
  res.walks = walks.size();
  try {
    res.map = write_run(fs::path(stage.path()) / "map", "map", map_walks, floor_dir, options);
    res.query = write_run(fs::path(stage.path()) / "query", "query", query_walks, floor_dir, options);
  } catch (const fs::filesystem_error& e) {
    throw IoError(std::string("import ilc: ") + e.what());
  }
  stage.publish();
  return res;
}

}  // namespace radiomap::io
