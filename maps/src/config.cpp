// BuildConfig <-> JSON (the LiDAR model's JSON is core's: radiomap/lidar_model.hpp).
#include <cmath>
#include <nlohmann/json.hpp>

#include "radiomap/io/json_reader.hpp"
#include "radiomap/maps/build.hpp"

using nlohmann::json;
using ojson = nlohmann::ordered_json;

namespace radiomap::maps {
BuildConfig BuildConfig::from_json(const std::string& json_text, const std::string& source) {
  const json j = io::parse_json_object(json_text, source);
  const io::JsonReader r(source);
  r.known_keys(
      j, {"keyframes", "map", "octomap", "radio", "descriptors", "skip_empty_scans", "skip_non_monotonic_stamps"}, "");
  BuildConfig c;
  auto section = [&](const char* name, std::initializer_list<const char*> keys) -> json {
    const json* s = io::JsonReader::optional(j, name);
    if (!s) return json::object();
    r.object(*s, name);
    r.known_keys(*s, keys, name);
    return *s;
  };
  const json k = section("keyframes", {"min_distance_m", "min_yaw_deg"});
  r.read_into(k, "min_distance_m", "keyframes", c.keyframes.min_distance_m);
  r.read_into(k, "min_yaw_deg", "keyframes", c.keyframes.min_yaw_deg);
  const json m = section("map", {"voxel_m", "frame_stride"});
  r.read_into(m, "voxel_m", "map", c.map.voxel_m);
  r.read_into(m, "frame_stride", "map", c.map.frame_stride);
  const json o = section("octomap", {"resolution_m", "max_range_m"});
  r.read_into(o, "resolution_m", "octomap", c.octomap.resolution_m);
  r.read_into(o, "max_range_m", "octomap", c.octomap.max_range_m);
  const json rd = section("radio", {"ap_min_fingerprints", "ap_strongest_n", "ilc_max_age_s", "ilc_ble_window_s"});
  r.read_into(rd, "ap_min_fingerprints", "radio", c.radio.ap_min_fingerprints);
  r.read_into(rd, "ap_strongest_n", "radio", c.radio.ap_strongest_n);
  r.read_into(rd, "ilc_max_age_s", "radio", c.radio.ilc_max_age_s);
  r.read_into(rd, "ilc_ble_window_s", "radio", c.radio.ilc_ble_window_s);
  const json d = section("descriptors", {"extractor", "params"});
  r.read_into(d, "extractor", "descriptors", c.descriptors.extractor);
  if (const json* p = io::JsonReader::optional(d, "params")) {
    r.object(*p, "descriptors.params");
    c.descriptors.params_json = p->empty() ? "" : p->dump();
  }
  r.read_into(j, "skip_empty_scans", "", c.skip_empty_scans);
  r.read_into(j, "skip_non_monotonic_stamps", "", c.skip_non_monotonic_stamps);

  auto require = [&](bool ok, const char* field, const char* problem) {
    if (!ok) r.fail(field, problem);
  };
  require(c.keyframes.min_distance_m >= 0, "keyframes.min_distance_m", "must be >= 0");
  require(c.keyframes.min_yaw_deg >= 0, "keyframes.min_yaw_deg", "must be >= 0");
  require(c.map.voxel_m > 0, "map.voxel_m", "must be > 0");
  require(c.map.frame_stride >= 1, "map.frame_stride", "must be >= 1");
  require(c.octomap.resolution_m > 0, "octomap.resolution_m", "must be > 0");
  require(c.octomap.max_range_m > 0, "octomap.max_range_m", "must be > 0");
  require(c.radio.ap_min_fingerprints >= 1, "radio.ap_min_fingerprints", "must be >= 1");
  require(c.radio.ap_strongest_n >= 1, "radio.ap_strongest_n", "must be >= 1");
  require(std::isfinite(c.radio.ilc_ble_window_s) && c.radio.ilc_ble_window_s >= 0, "radio.ilc_ble_window_s",
          "must be finite and >= 0");
  require(!c.descriptors.extractor.empty(), "descriptors.extractor", "must not be empty");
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
  j["radio"]["ilc_ble_window_s"] = radio.ilc_ble_window_s;
  j["descriptors"]["extractor"] = descriptors.extractor;
  j["descriptors"]["params"] =
      descriptors.params_json.empty() ? ojson::object() : ojson::parse(descriptors.params_json);
  j["skip_empty_scans"] = skip_empty_scans;
  j["skip_non_monotonic_stamps"] = skip_non_monotonic_stamps;
  return j.dump();
}

}  // namespace radiomap::maps
