#include "radiomap/lidar_model.hpp"

#include <cmath>
#include <cstdio>

#include "radiomap/error.hpp"
#include "radiomap/io/json_reader.hpp"

namespace radiomap {

double LidarModel::ring_elevation_deg(int r) const {
  if (r < 0 || r >= rings)
    throw UsageError("LidarModel::ring_elevation_deg: ring " + std::to_string(r) + " out of range [0, " +
                     std::to_string(rings) + ")");
  if (rings == 1) return elevation_min_deg;
  return elevation_min_deg + (elevation_max_deg - elevation_min_deg) * r / (rings - 1);
}

int LidarModel::ring_of_elevation(double elevation_deg) const {
  if (rings == 1) return std::abs(elevation_deg - elevation_min_deg) <= 1.0 ? 0 : -1;
  const double spacing = (elevation_max_deg - elevation_min_deg) / (rings - 1);
  const double idx = (elevation_deg - elevation_min_deg) / spacing;
  const long r = std::lround(idx);
  if (r < 0 || r >= rings) return -1;
  return static_cast<int>(r);
}

LidarModel LidarModel::vlp16_hires() {
  LidarModel m;
  m.name = "vlp16-hires";
  m.rings = 16;
  m.elevation_min_deg = -10;
  m.elevation_max_deg = 10;
  m.azimuth_bins = 1800;  // 0.2 deg at 10 Hz
  m.max_range_m = 100;
  return m;
}

LidarModel LidarModel::os1_32() {
  LidarModel m;
  m.name = "os1-32";
  m.rings = 32;
  m.elevation_min_deg = -22.5;
  m.elevation_max_deg = 22.5;
  m.azimuth_bins = 1024;
  m.max_range_m = 120;
  return m;
}

LidarModel LidarModel::planar(int beams, double fov_deg, double max_range) {
  LidarModel m;
  m.name = "planar-" + std::to_string(beams);
  m.rings = 1;
  m.elevation_min_deg = 0;
  m.elevation_max_deg = 0;
  m.azimuth_bins = static_cast<int>(std::lround(beams * 360.0 / fov_deg));
  m.azimuth_fov_deg = fov_deg;
  m.max_range_m = max_range;
  m.min_range_m = 0.05;
  return m;
}

std::vector<std::string> LidarModel::preset_names() { return {"vlp16-hires", "os1-32"}; }

LidarModel LidarModel::by_name(const std::string& name) {
  if (name == "vlp16-hires") return vlp16_hires();
  if (name == "os1-32") return os1_32();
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
    return planar(beams, fov, max_range);
  }
  std::string list;
  for (const auto& known : preset_names()) list += known + ", ";
  throw UsageError("unknown LiDAR model '" + name + "' (known: " + list +
                   "planar-<beams>[-<fov_deg>[-<max_range_m>]])");
}

std::string lidar_model_to_json(const LidarModel& m) {
  nlohmann::ordered_json j;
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
  const nlohmann::json j = io::parse_json_object(json_text, source);
  const io::JsonReader r(source);
  if (j.contains("name") && j.size() == 1) {
    try {
      return LidarModel::by_name(r.string(j.at("name"), "lidar_model.name"));
    } catch (const UsageError& e) {
      r.fail("lidar_model.name", e.what());
    }
  }
  r.known_keys(j,
               {"name", "rings", "elevation_min_deg", "elevation_max_deg", "azimuth_bins", "azimuth_fov_deg",
                "min_range_m", "max_range_m", "rate_hz"},
               "lidar_model");
  for (const char* key : {"name", "rings", "elevation_min_deg", "elevation_max_deg", "azimuth_bins"})
    r.required(j, key, "lidar_model");
  LidarModel m;
  r.read_into(j, "name", "lidar_model", m.name);
  r.read_into(j, "rings", "lidar_model", m.rings);
  r.read_into(j, "elevation_min_deg", "lidar_model", m.elevation_min_deg);
  r.read_into(j, "elevation_max_deg", "lidar_model", m.elevation_max_deg);
  r.read_into(j, "azimuth_bins", "lidar_model", m.azimuth_bins);
  r.read_into(j, "azimuth_fov_deg", "lidar_model", m.azimuth_fov_deg);
  r.read_into(j, "min_range_m", "lidar_model", m.min_range_m);
  r.read_into(j, "max_range_m", "lidar_model", m.max_range_m);
  r.read_into(j, "rate_hz", "lidar_model", m.rate_hz);
  if (m.rings < 1) r.fail("lidar_model.rings", "must be >= 1");
  if (m.azimuth_bins < 1) r.fail("lidar_model.azimuth_bins", "must be >= 1");
  if (!(m.max_range_m > m.min_range_m)) r.fail("lidar_model.max_range_m", "must exceed min_range_m");
  return m;
}

}  // namespace radiomap
