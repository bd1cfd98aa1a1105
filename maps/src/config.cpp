// BuildConfig and LidarModel <-> JSON, lidar_model_from_name().
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "radiomap/error.hpp"
#include "radiomap/maps/build.hpp"

using nlohmann::json;
using ojson = nlohmann::ordered_json;

namespace radiomap::maps {
namespace {

json parse_object(const std::string& text, const std::string& source) {
  json j;
  try {
    j = json::parse(text);
  } catch (const std::exception& e) {
    throw InputError(source, std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object()) throw InputError(source, "expected a JSON object");
  return j;
}

void check_keys(const json& j, const std::set<std::string>& known, const std::string& source,
                const std::string& where) {
  for (auto it = j.begin(); it != j.end(); ++it)
    if (!known.count(it.key())) throw InputError(source, 0, where + it.key(), "unknown key");
}

template <typename T>
void get(const json& j, const char* key, T& out, const std::string& source, const std::string& where) {
  if (!j.contains(key)) return;
  try {
    out = j.at(key).get<T>();
  } catch (const json::exception&) {
    throw InputError(source, 0, where + key, "wrong type (" + j.at(key).dump() + ")");
  }
}

void require(bool ok, const std::string& source, const std::string& field, const std::string& problem) {
  if (!ok) throw InputError(source, 0, field, problem);
}

}  // namespace

BuildConfig BuildConfig::from_json(const std::string& json_text, const std::string& source) {
  const json j = parse_object(json_text, source);
  check_keys(j,
             {"keyframes", "map", "octomap", "radio", "descriptors", "skip_empty_scans", "skip_non_monotonic_stamps"},
             source, "");
  BuildConfig c;
  auto section = [&](const char* name, const std::set<std::string>& keys) -> json {
    if (!j.contains(name)) return json::object();
    const json& s = j.at(name);
    if (!s.is_object()) throw InputError(source, 0, name, "expected an object");
    check_keys(s, keys, source, std::string(name) + ".");
    return s;
  };
  const json k = section("keyframes", {"min_distance_m", "min_yaw_deg"});
  get(k, "min_distance_m", c.keyframes.min_distance_m, source, "keyframes.");
  get(k, "min_yaw_deg", c.keyframes.min_yaw_deg, source, "keyframes.");
  const json m = section("map", {"voxel_m", "frame_stride"});
  get(m, "voxel_m", c.map.voxel_m, source, "map.");
  get(m, "frame_stride", c.map.frame_stride, source, "map.");
  const json o = section("octomap", {"resolution_m", "max_range_m"});
  get(o, "resolution_m", c.octomap.resolution_m, source, "octomap.");
  get(o, "max_range_m", c.octomap.max_range_m, source, "octomap.");
  const json r = section("radio", {"ap_min_fingerprints", "ap_strongest_n", "ilc_max_age_s"});
  get(r, "ap_min_fingerprints", c.radio.ap_min_fingerprints, source, "radio.");
  get(r, "ap_strongest_n", c.radio.ap_strongest_n, source, "radio.");
  get(r, "ilc_max_age_s", c.radio.ilc_max_age_s, source, "radio.");
  const json d = section("descriptors", {"extractor", "params"});
  get(d, "extractor", c.descriptors.extractor, source, "descriptors.");
  if (d.contains("params")) {
    require(d.at("params").is_object(), source, "descriptors.params", "expected an object");
    c.descriptors.params_json = d.at("params").empty() ? "" : d.at("params").dump();
  }
  get(j, "skip_empty_scans", c.skip_empty_scans, source, "");
  get(j, "skip_non_monotonic_stamps", c.skip_non_monotonic_stamps, source, "");

  require(c.keyframes.min_distance_m >= 0, source, "keyframes.min_distance_m", "must be >= 0");
  require(c.keyframes.min_yaw_deg >= 0, source, "keyframes.min_yaw_deg", "must be >= 0");
  require(c.map.voxel_m > 0, source, "map.voxel_m", "must be > 0");
  require(c.map.frame_stride >= 1, source, "map.frame_stride", "must be >= 1");
  require(c.octomap.resolution_m > 0, source, "octomap.resolution_m", "must be > 0");
  require(c.octomap.max_range_m > 0, source, "octomap.max_range_m", "must be > 0");
  require(c.radio.ap_min_fingerprints >= 1, source, "radio.ap_min_fingerprints", "must be >= 1");
  require(c.radio.ap_strongest_n >= 1, source, "radio.ap_strongest_n", "must be >= 1");
  require(!c.descriptors.extractor.empty(), source, "descriptors.extractor", "must not be empty");
  return c;
}

std::string BuildConfig::to_json() const {
  ojson j;
  j["keyframes"]["min_distance_m"] = keyframes.min_distance_m;
  j["keyframes"]["min_yaw_deg"] = keyframes.min_yaw_deg;
  j["map"]["voxel_m"] = map.voxel_m;
  j["map"]["frame_stride"] = map.frame_stride;
  j["octomap"]["resolution_m"] = octomap.resolution_m;
  j["octomap"]["max_range_m"] = octomap.max_range_m;
  j["radio"]["ap_min_fingerprints"] = radio.ap_min_fingerprints;
  j["radio"]["ap_strongest_n"] = radio.ap_strongest_n;
  j["radio"]["ilc_max_age_s"] = radio.ilc_max_age_s;
  j["descriptors"]["extractor"] = descriptors.extractor;
  j["descriptors"]["params"] =
      descriptors.params_json.empty() ? ojson::object() : ojson::parse(descriptors.params_json);
  j["skip_empty_scans"] = skip_empty_scans;
  j["skip_non_monotonic_stamps"] = skip_non_monotonic_stamps;
  return j.dump();
}

LidarModel lidar_model_from_name(const std::string& name) {
  if (name.rfind("planar-", 0) == 0) {
    int beams = 0;
    double fov = -1, max_range = 80;
    char tail = 0;
    const int got = std::sscanf(name.c_str(), "planar-%d-%lf-%lf%c", &beams, &fov, &max_range, &tail);
    if (got < 1 || got > 3 || beams < 2)
      throw UsageError("LiDAR model '" + name + "': expected planar-<beams>[-<fov_deg>[-<max_range_m>]]");
    if (got < 2) fov = beams;
    if (!(fov > 0 && fov <= 360) || !(max_range > 0))
      throw UsageError("LiDAR model '" + name + "': fov must be in (0, 360], max range > 0");
    return LidarModel::planar(beams, fov, max_range);
  }
  for (const auto& known : LidarModel::preset_names())
    if (known == name) return LidarModel::by_name(name);
  std::string list;
  for (const auto& known : LidarModel::preset_names()) list += known + ", ";
  throw UsageError("unknown LiDAR model '" + name + "' (known: " + list +
                   "planar-<beams>[-<fov_deg>[-<max_range_m>]])");
}

std::string lidar_model_to_json(const LidarModel& m) {
  ojson j;
  j["name"] = m.name;
  j["rings"] = m.rings;
  j["elevation_min_deg"] = m.elevation_min_deg;
  j["elevation_max_deg"] = m.elevation_max_deg;
  j["azimuth_bins"] = m.azimuth_bins;
  j["azimuth_fov_deg"] = m.azimuth_fov_deg;
  j["min_range_m"] = m.min_range_m;
  j["max_range_m"] = m.max_range_m;
  j["rate_hz"] = m.rate_hz;
  return j.dump();
}

LidarModel lidar_model_from_json(const std::string& json_text, const std::string& source) {
  const json j = parse_object(json_text, source);
  LidarModel m;
  if (j.contains("name") && j.size() == 1) {
    try {
      return lidar_model_from_name(j.at("name").get<std::string>());
    } catch (const UsageError& e) {
      throw InputError(source, 0, "lidar_model.name", e.what());
    }
  }
  check_keys(j,
             {"name", "rings", "elevation_min_deg", "elevation_max_deg", "azimuth_bins", "azimuth_fov_deg",
              "min_range_m", "max_range_m", "rate_hz"},
             source, "lidar_model.");
  for (const char* key : {"name", "rings", "elevation_min_deg", "elevation_max_deg", "azimuth_bins"})
    if (!j.contains(key)) throw InputError(source, 0, std::string("lidar_model.") + key, "missing");
  get(j, "name", m.name, source, "lidar_model.");
  get(j, "rings", m.rings, source, "lidar_model.");
  get(j, "elevation_min_deg", m.elevation_min_deg, source, "lidar_model.");
  get(j, "elevation_max_deg", m.elevation_max_deg, source, "lidar_model.");
  get(j, "azimuth_bins", m.azimuth_bins, source, "lidar_model.");
  get(j, "azimuth_fov_deg", m.azimuth_fov_deg, source, "lidar_model.");
  get(j, "min_range_m", m.min_range_m, source, "lidar_model.");
  get(j, "max_range_m", m.max_range_m, source, "lidar_model.");
  get(j, "rate_hz", m.rate_hz, source, "lidar_model.");
  require(m.rings >= 1, source, "lidar_model.rings", "must be >= 1");
  require(m.azimuth_bins >= 1, source, "lidar_model.azimuth_bins", "must be >= 1");
  require(m.max_range_m > m.min_range_m, source, "lidar_model.max_range_m", "must exceed min_range_m");
  return m;
}

}  // namespace radiomap::maps
