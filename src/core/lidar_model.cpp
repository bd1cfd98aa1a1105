#include "radiomap/lidar_model.hpp"

#include <cmath>

#include "radiomap/error.hpp"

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
  throw UsageError("unknown LiDAR model '" + name + "' (known: vlp16-hires, os1-32)");
}

}  // namespace radiomap
