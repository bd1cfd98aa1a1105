// LiDAR models for the bag importer: from an option (a preset name or a calibration file) or recognised from the
// clouds (import.hpp). No ROS header here.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "radiomap/angles.hpp"
#include "radiomap/error.hpp"
#include "radiomap/io/json_reader.hpp"
#include "radiomap/io/text.hpp"
#include "radiomap/lidar_model.hpp"
#include "radiomap/rosbag/import.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace radiomap::rosbag {
namespace {

std::string trim(const std::string& s) {
  const std::size_t a = s.find_first_not_of(" \t\r"), b = s.find_last_not_of(" \t\r");
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

/// An Ouster sensor metadata file (what ouster_ros / the Ouster SDK write): beam_altitude_angles (top beam first,
/// degrees), lidar_mode "<columns>x<rate>", prod_line "OS-1-64". Both the legacy flat layout and the newer one with
/// beam_intrinsics / config_params / sensor_info objects.
LidarModel from_ouster_metadata(const json& j, const std::string& path) {
  const io::JsonReader r(path);
  auto find = [&](const char* key, const char* section) -> std::pair<const json*, std::string> {
    if (const json* v = io::JsonReader::optional(j, key)) return {v, key};
    if (const json* s = io::JsonReader::optional(j, section); s && s->is_object())
      if (const json* v = io::JsonReader::optional(*s, key)) return {v, io::JsonReader::join(section, key)};
    return {nullptr, key};
  };
  const auto [angles, angles_path] = find("beam_altitude_angles", "beam_intrinsics");
  if (!angles) r.fail(angles_path, "missing");
  const json& a = r.array(*angles, angles_path);
  if (a.size() < 2) r.fail(angles_path, "fewer than 2 beams");
  std::vector<double> table;
  for (std::size_t i = 0; i < a.size(); ++i) table.push_back(r.number(a[i], io::JsonReader::index(angles_path, i)));
  std::sort(table.begin(), table.end());  // radiomap numbers rings from the lowest up
  for (std::size_t i = 1; i < table.size(); ++i)
    if (!(table[i] > table[i - 1]))
      throw InputError(path, 0, "beam_altitude_angles",
                       "two beams at the same altitude (" + std::to_string(table[i]) + " deg)");
  LidarModel m;
  m.rings = static_cast<int>(table.size());
  m.elevation_min_deg = table.front();
  m.elevation_max_deg = table.back();
  m.ring_elevations_deg = table;
  m.azimuth_bins = 1024;
  m.rate_hz = 10;
  m.max_range_m = 120;
  if (const auto [mode, mode_path] = find("lidar_mode", "config_params"); mode) {
    const std::string text = r.string(*mode, mode_path);
    int cols = 0, rate = 0;
    if (std::sscanf(text.c_str(), "%dx%d", &cols, &rate) != 2 || cols < 8 || rate < 1)
      r.fail(mode_path, "expected '<columns>x<rate>', found '" + text + "'");
    m.azimuth_bins = cols;
    m.rate_hz = rate;
  }
  std::string prod = "ouster";
  if (const auto [p, p_path] = find("prod_line", "sensor_info"); p) prod = r.string(*p, p_path);
  std::string name;  // "OS-1-64" -> "os1-64"
  for (char c : prod) name += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (name.rfind("os-", 0) == 0) name = "os" + name.substr(3);
  if (name.rfind("os0", 0) == 0) m.max_range_m = 50;
  if (name.rfind("os2", 0) == 0) m.max_range_m = 240;
  m.name = name + "-calibrated";
  m.validate();
  return m;
}

/// A velodyne_pointcloud calibration YAML: one `vert_correction: <rad>` per laser (other keys ignored). The driver
/// numbers rings by elevation from the lowest up, so the sorted corrections are the ring table.
LidarModel from_velodyne_yaml(const std::string& path) {
  const auto lines = io::read_lines(path);
  std::vector<double> table;
  for (std::size_t n = 0; n < lines.size(); ++n) {
    const std::string& l = lines[n];
    const std::size_t k = l.find("vert_correction:");
    if (k == std::string::npos) continue;
    std::string v = l.substr(k + 16);
    const std::size_t c = v.find_first_of(",}");
    if (c != std::string::npos) v = v.substr(0, c);
    table.push_back(rad_to_deg(io::parse_double(trim(v), path, n + 1, "vert_correction")));
  }
  if (table.size() < 2) throw InputError(path, "no 'vert_correction' of at least 2 lasers (a velodyne calibration?)");
  std::sort(table.begin(), table.end());
  for (std::size_t i = 1; i < table.size(); ++i)
    if (!(table[i] > table[i - 1])) throw InputError(path, 0, "vert_correction", "two lasers at the same elevation");
  LidarModel m;
  m.rings = static_cast<int>(table.size());
  m.name = "velodyne-" + std::to_string(m.rings) + "-calibrated";
  m.elevation_min_deg = table.front();
  m.elevation_max_deg = table.back();
  m.ring_elevations_deg = table;
  m.azimuth_bins = m.rings >= 64 ? 2048 : 1800;
  m.max_range_m = m.rings >= 64 ? 120 : 100;
  m.validate();
  return m;
}

}  // namespace

LidarModel lidar_model_from_option(const std::string& v) {
  std::error_code ec;
  if (!fs::is_regular_file(v, ec)) return LidarModel::by_name(v);
  const std::string ext = fs::path(v).extension().string();
  if (ext == ".yaml" || ext == ".yml") return from_velodyne_yaml(v);
  const std::string text = io::read_file(v);
  const json j = io::parse_json_object(text, v, " (a LidarModel or an Ouster metadata file)");
  if (j.contains("beam_altitude_angles") || j.contains("beam_intrinsics")) return from_ouster_metadata(j, v);
  return lidar_model_from_json(text, v);
}

std::vector<std::string> recognise_lidar(const std::vector<double>& el, int rings_seen) {
  std::vector<std::string> hits;
  std::size_t seen = 0;
  for (double e : el) seen += std::isfinite(e) ? 1 : 0;
  if (rings_seen < 2 || seen < 2) return hits;
  for (const auto& name : LidarModel::preset_names()) {
    const LidarModel m = LidarModel::by_name(name);
    if (m.rings != rings_seen || el.size() > static_cast<std::size_t>(m.rings)) continue;
    const std::vector<double> t = m.elevations_deg();
    bool ok = true;
    for (std::size_t r = 0; r < el.size() && ok; ++r) {
      if (!std::isfinite(el[r])) continue;
      double gap = std::numeric_limits<double>::infinity();
      if (r > 0) gap = std::min(gap, t[r] - t[r - 1]);
      if (r + 1 < t.size()) gap = std::min(gap, t[r + 1] - t[r]);
      ok = std::abs(el[r] - t[r]) <= std::min(0.5, 0.5 * gap);
    }
    if (ok) hits.push_back(name);
  }
  return hits;
}

}  // namespace radiomap::rosbag
