#include "radiomap/lidar_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "radiomap/error.hpp"
#include "radiomap/io/json_reader.hpp"

namespace radiomap {

double LidarModel::ring_elevation_deg(int r) const {
  if (r < 0 || r >= rings)
    throw UsageError("LidarModel::ring_elevation_deg: ring " + std::to_string(r) + " out of range [0, " +
                     std::to_string(rings) + ")");
  if (!ring_elevations_deg.empty()) return ring_elevations_deg[static_cast<std::size_t>(r)];
  if (rings == 1) return elevation_min_deg;
  return elevation_min_deg + (elevation_max_deg - elevation_min_deg) * r / (rings - 1);
}

std::vector<double> LidarModel::elevations_deg() const {
  std::vector<double> e;
  for (int r = 0; r < rings; ++r) e.push_back(ring_elevation_deg(r));
  return e;
}

int LidarModel::ring_of_elevation(double elevation_deg) const {
  if (rings == 1) return std::abs(elevation_deg - elevation_min_deg) <= 1.0 ? 0 : -1;
  if (ring_elevations_deg.empty()) {
    const double spacing = (elevation_max_deg - elevation_min_deg) / (rings - 1);
    const double idx = (elevation_deg - elevation_min_deg) / spacing;
    const long r = std::lround(idx);
    if (r < 0 || r >= rings) return -1;
    return static_cast<int>(r);
  }
  const auto& t = ring_elevations_deg;
  const std::size_t n = t.size();
  if (elevation_deg < t[0] - 0.5 * (t[1] - t[0]) || elevation_deg > t[n - 1] + 0.5 * (t[n - 1] - t[n - 2])) return -1;
  const auto it = std::lower_bound(t.begin(), t.end(), elevation_deg);
  if (it == t.begin()) return 0;
  if (it == t.end()) return static_cast<int>(n - 1);
  const std::size_t hi = static_cast<std::size_t>(it - t.begin());
  return static_cast<int>(elevation_deg - t[hi - 1] <= t[hi] - elevation_deg ? hi - 1 : hi);
}

void LidarModel::validate() const {
  const std::string who = "LiDAR model '" + name + "': ";
  if (rings < 1) throw UsageError(who + "rings must be >= 1");
  if (azimuth_bins < 1) throw UsageError(who + "azimuth_bins must be >= 1");
  if (!(max_range_m > min_range_m)) throw UsageError(who + "max_range_m must exceed min_range_m");
  if (!(elevation_max_deg >= elevation_min_deg)) throw UsageError(who + "elevation_max_deg < elevation_min_deg");
  if (ring_elevations_deg.empty()) return;
  const auto& t = ring_elevations_deg;
  if (t.size() != static_cast<std::size_t>(rings))
    throw UsageError(who + "ring_elevations_deg has " + std::to_string(t.size()) + " entries for " +
                     std::to_string(rings) + " rings");
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t[i])) throw UsageError(who + "ring_elevations_deg[" + std::to_string(i) + "] is not finite");
    if (i > 0 && !(t[i] > t[i - 1]))
      throw UsageError(who + "ring_elevations_deg must increase (ring 0 = lowest); entry " + std::to_string(i) +
                       " does not");
  }
  if (t.front() != elevation_min_deg || t.back() != elevation_max_deg)
    throw UsageError(who + "elevation_min_deg / elevation_max_deg must equal the table's first and last entries");
}

namespace {

LidarModel spinning(const char* name, int rings, double el_min, double el_max, int columns, double max_range) {
  LidarModel m;
  m.name = name;
  m.rings = rings;
  m.elevation_min_deg = el_min;
  m.elevation_max_deg = el_max;
  m.azimuth_bins = columns;
  m.max_range_m = max_range;
  return m;
}

LidarModel with_table(LidarModel m, std::vector<double> table) {
  std::sort(table.begin(), table.end());
  m.rings = static_cast<int>(table.size());
  m.elevation_min_deg = table.front();
  m.elevation_max_deg = table.back();
  m.ring_elevations_deg = std::move(table);
  m.validate();
  return m;
}

}  // namespace

LidarModel LidarModel::vlp16_hires() {
  return spinning("vlp16-hires", 16, -10, 10, 1800, 100);  // 0.2 deg at 10 Hz
}

LidarModel LidarModel::os1_32() { return spinning("os1-32", 32, -22.5, 22.5, 1024, 120); }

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

std::vector<std::string> LidarModel::preset_names() {
  return {"vlp16-hires", "os1-32", "vlp16", "vlp32c", "hdl32e", "hdl64e", "os1-64", "os1-128"};
}

LidarModel LidarModel::by_name(const std::string& name) {
  if (name == "vlp16-hires") return vlp16_hires();
  if (name == "os1-32") return os1_32();
  // Velodyne VLP-16 (Puck): 16 rings every 2 deg over 30 deg, 100 m, 0.2 deg at 10 Hz.
  if (name == "vlp16") return spinning("vlp16", 16, -15, 15, 1800, 100);
  // Velodyne VLP-32C (Ultra Puck): the 32 elevations of its user manual (denser around the horizon), 200 m.
  if (name == "vlp32c")
    return with_table(spinning("vlp32c", 32, 0, 0, 1800, 200),
                      {-25.0, -15.639, -11.31, -8.843, -7.254, -6.148, -5.333, -4.667, -4.0,   -3.667, -3.333,
                       -3.0,  -2.667,  -2.333, -2.0,   -1.667, -1.333, -1.0,   -0.667, -0.333, 0.0,    0.333,
                       0.667, 1.0,     1.333,  1.667,  2.333,  3.333,  4.667,  7.0,    10.333, 15.0});
  // Velodyne HDL-32E: 32 rings every 4/3 deg from -30.67 to +10.67, 100 m, 0.16 deg at 10 Hz.
  if (name == "hdl32e") return spinning("hdl32e", 32, -30.67, 10.67, 2250, 100);
  // Velodyne HDL-64E S2 (nominal calibration): an upper block of 32 lasers every 1/3 deg from +2 to -8.33 and a
  // lower block of 32 every 1/2 deg from -8.83 to -24.33: two spacings, so the rings are not evenly spaced.
  if (name == "hdl64e") {
    std::vector<double> t;
    for (int k = 0; k < 32; ++k) t.push_back(std::round((2.0 - k / 3.0) * 1000.0) / 1000.0);
    for (int k = 0; k < 32; ++k) t.push_back(-8.83 - 0.5 * k);
    return with_table(spinning("hdl64e", 64, 0, 0, 2048, 120), t);
  }
  // Ouster OS1-64 (Gen 1, nominal): 64 rings evenly over 33.2 deg, 1024 columns, 120 m.
  if (name == "os1-64") return spinning("os1-64", 64, -16.6, 16.6, 1024, 120);
  // Ouster OS1-128: 128 rings evenly over 45 deg, 1024 columns, 120 m.
  if (name == "os1-128") return spinning("os1-128", 128, -22.5, 22.5, 1024, 120);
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
  if (!m.ring_elevations_deg.empty()) j["ring_elevations_deg"] = m.ring_elevations_deg;  // only uneven models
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
                "min_range_m", "max_range_m", "rate_hz", "ring_elevations_deg"},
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
  if (const auto* t = io::JsonReader::optional(j, "ring_elevations_deg")) {
    const auto& a = r.array(*t, "lidar_model.ring_elevations_deg");
    for (std::size_t i = 0; i < a.size(); ++i)
      m.ring_elevations_deg.push_back(r.number(a[i], io::JsonReader::index("lidar_model.ring_elevations_deg", i)));
  }
  if (m.rings < 1) r.fail("lidar_model.rings", "must be >= 1");
  if (m.azimuth_bins < 1) r.fail("lidar_model.azimuth_bins", "must be >= 1");
  if (!(m.max_range_m > m.min_range_m)) r.fail("lidar_model.max_range_m", "must exceed min_range_m");
  try {
    m.validate();
  } catch (const UsageError& e) {
    r.fail("lidar_model.ring_elevations_deg", e.what());
  }
  return m;
}

}  // namespace radiomap
