// Site files: JSON -> Site, with errors that name the file and the JSON field path.
#include "radiomap/sim/site.hpp"
#include "radiomap/angles.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>

#include "radiomap/error.hpp"
#include "radiomap/io/json_reader.hpp"
#include "radiomap/io/text.hpp"
#include "site_limits.hpp"

namespace radiomap::sim {

using nlohmann::json;

std::vector<Material> default_materials() {
  // Radio losses at 2.4 GHz per crossing, typical published figures (ITU-R P.1238 / measurement surveys).
  std::vector<Material> m(7);
  m[0] = {"concrete", 12.0, 0.55, false, 0.0, 0.0};
  m[1] = {"drywall", 4.0, 0.7, false, 0.0, 0.0};
  m[2] = {"brick", 8.0, 0.5, false, 0.0, 0.0};
  m[3] = {"glass", 2.0, 0.15, true, 0.1, 0.6};
  m[4] = {"door", 3.0, 0.6, false, 0.0, 0.0};
  m[5] = {"metal", 20.0, 0.9, false, 0.0, 0.0};
  m[6] = {"rock", 35.0, 0.3, false, 0.0, 0.0};
  return m;
}

bool AccessPoint::present_in(const std::string& run) const {
  if (runs.empty()) return true;
  for (const auto& r : runs)
    if (r == run) return true;
  return false;
}

bool Obstacle::present_in(const std::string& run) const {
  if (runs.empty()) return true;
  for (const auto& r : runs)
    if (r == run) return true;
  return false;
}

double distance_to_footprint(const Obstacle& o, const Eigen::Vector2d& p) {
  const auto& v = o.footprint;
  bool inside = true;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Eigen::Vector2d a = v[i], e = v[(i + 1) % v.size()] - a;
    if (e.x() * (p - a).y() - e.y() * (p - a).x() < 0) inside = false;
    const double s = std::clamp((p - a).dot(e) / e.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (a + s * e - p).norm());
  }
  return inside ? 0.0 : best;
}

int Site::run_index(const std::string& n) const {
  for (std::size_t i = 0; i < runs.size(); ++i)
    if (runs[i].name == n) return static_cast<int>(i);
  return -1;
}

int Site::material_index(const std::string& n) const {
  for (std::size_t i = 0; i < materials.size(); ++i)
    if (materials[i].name == n) return static_cast<int>(i);
  return -1;
}

namespace {

/// Site files through the one validating JSON reader, plus the site's own shapes.
class Reader : public io::JsonReader {
 public:
  using io::JsonReader::JsonReader;

  double number_req(const json& obj, const std::string& key, const std::string& path) const {
    return number(required(obj, key, path), join(path, key));
  }
  std::vector<Eigen::Vector2d> polyline(const json& j, const std::string& path, std::size_t min_points) const {
    array(j, path);
    if (j.size() < min_points) fail(path, "needs at least " + std::to_string(min_points) + " points");
    std::vector<Eigen::Vector2d> pts;
    for (std::size_t i = 0; i < j.size(); ++i) {
      pts.push_back(point2(j[i], index(path, i)));
      if (i > 0 && (pts[i] - pts[i - 1]).norm() < 1e-6) fail(index(path, i), "repeats the previous point");
    }
    return pts;
  }
  int material(const Site& site, const json& obj, const std::string& key, const std::string& path,
               const std::string& fallback) const {
    const std::string name = string(obj, key, path, fallback);
    const int m = site.material_index(name);
    if (m < 0) {
      std::string known;
      for (const auto& mat : site.materials) known += (known.empty() ? "" : ", ") + mat.name;
      fail(join(path, key), "unknown material '" + name + "' (known: " + known + ")");
    }
    return m;
  }
};

void parse_materials(const Reader& r, const json& j, const std::string& path, Site& site) {
  r.object(j, path);
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string p = Reader::join(path, it.key());
    r.object(it.value(), p);
    r.known_keys(it.value(), {"attenuation_db", "reflectivity", "glass", "glass_return_p", "glass_dropout_p"}, p);
    int idx = site.material_index(it.key());
    if (idx < 0) {
      site.materials.push_back(Material{});
      site.materials.back().name = it.key();
      idx = static_cast<int>(site.materials.size()) - 1;
    }
    Material& m = site.materials[static_cast<std::size_t>(idx)];
    m.attenuation_db = r.non_negative(it.value(), "attenuation_db", p, m.attenuation_db);
    m.reflectivity = r.probability(it.value(), "reflectivity", p, m.reflectivity);
    m.glass = r.boolean(it.value(), "glass", p, m.glass);
    m.glass_return_p = r.probability(it.value(), "glass_return_p", p, m.glass_return_p);
    m.glass_dropout_p = r.probability(it.value(), "glass_dropout_p", p, m.glass_dropout_p);
    if (m.glass_return_p + m.glass_dropout_p > 1.0) r.fail(p, "glass_return_p + glass_dropout_p must not exceed 1");
  }
}

WallFeature parse_feature(const Reader& r, const Site& site, const json& j, const std::string& path) {
  r.object(j, path);
  r.known_keys(j, {"kind", "every_m", "offset_m", "width_m", "depth_m", "material", "sides"}, path);
  WallFeature f;
  const std::string kind = r.string(j, "kind", path, "door");
  std::string default_material = "door";
  if (kind == "door") {
    f.depth_m = 0.15;
  } else if (kind == "window") {
    f.depth_m = 0.0;
    default_material = "glass";
    f.width_m = 2.0;
  } else if (kind == "pilaster") {
    f.depth_m = -0.3;
    default_material = "concrete";
    f.width_m = 0.5;
  } else {
    r.fail(Reader::join(path, "kind"), "unknown feature kind '" + kind + "' (known: door, window, pilaster)");
  }
  f.every_m = r.positive(j, "every_m", path, f.every_m);
  f.offset_m = r.non_negative(j, "offset_m", path, f.offset_m);
  f.width_m = r.positive(j, "width_m", path, f.width_m);
  f.depth_m = r.number(j, "depth_m", path, f.depth_m);
  if (std::abs(f.depth_m) > 2.0) r.fail(Reader::join(path, "depth_m"), "must be within [-2, 2] m");
  if (f.width_m >= f.every_m) r.fail(Reader::join(path, "width_m"), "must be smaller than every_m");
  f.material = r.material(site, j, "material", path, default_material);
  const std::string sides = r.string(j, "sides", path, "both");
  if (sides == "both") {
    f.left = f.right = true;
  } else if (sides == "left") {
    f.left = true;
    f.right = false;
  } else if (sides == "right") {
    f.left = false;
    f.right = true;
  } else {
    r.fail(Reader::join(path, "sides"), "expected \"left\", \"right\" or \"both\" ('" + sides + "')");
  }
  return f;
}

Space parse_space(const Reader& r, const Site& site, const json& j, const std::string& path) {
  r.object(j, path);
  r.known_keys(j, {"name", "corridor", "room", "width_m", "wall", "features", "roughness"}, path);
  Space s;
  s.name = r.string(j, "name", path, "");
  const json* corridor = r.optional(j, "corridor");
  const json* room = r.optional(j, "room");
  if ((corridor != nullptr) == (room != nullptr))
    r.fail(path, "a space needs exactly one of \"corridor\" (centre line) or \"room\" ({min, max})");
  if (corridor) {
    s.path = r.polyline(*corridor, Reader::join(path, "corridor"), 2);
    s.width_m = r.positive(j, "width_m", path, s.width_m);
  } else {
    const std::string p = Reader::join(path, "room");
    r.object(*room, p);
    r.known_keys(*room, {"min", "max"}, p);
    s.is_room = true;
    s.min = r.point2(r.required(*room, "min", p), Reader::join(p, "min"));
    s.max = r.point2(r.required(*room, "max", p), Reader::join(p, "max"));
    if (!(s.max.x() > s.min.x() && s.max.y() > s.min.y())) r.fail(p, "max must exceed min in x and y");
    if (r.optional(j, "features")) r.fail(Reader::join(path, "features"), "only corridors have features");
  }
  const json* wall = r.optional(j, "wall");
  if (wall && wall->is_object()) {
    // A room's sides, each its own material (an exterior wall, a glass front): {"south": .., "east": .., ...}.
    const std::string p = Reader::join(path, "wall");
    if (!s.is_room) r.fail(p, "only a room's wall may name a material per side (a corridor's is one name)");
    r.known_keys(*wall, {"south", "east", "north", "west"}, p);
    s.wall_material = site.material_index("concrete");
    const char* sides[4] = {"south", "east", "north", "west"};
    for (int k = 0; k < 4; ++k) s.side_material[k] = r.material(site, *wall, sides[k], p, "concrete");
  } else {
    s.wall_material = r.material(site, j, "wall", path, "concrete");
  }
  if (const json* f = r.optional(j, "features")) {
    const std::string p = Reader::join(path, "features");
    r.array(*f, p);
    for (std::size_t i = 0; i < f->size(); ++i)
      s.features.push_back(parse_feature(r, site, (*f)[i], Reader::index(p, i)));
  }
  if (const json* g = r.optional(j, "roughness")) {
    const std::string p = Reader::join(path, "roughness");
    r.object(*g, p);
    r.known_keys(*g, {"amplitude_m", "wavelength_m", "step_m"}, p);
    s.roughness.amplitude_m = r.non_negative(*g, "amplitude_m", p, 0.0);
    s.roughness.wavelength_m = r.positive(*g, "wavelength_m", p, s.roughness.wavelength_m);
    s.roughness.step_m = r.positive(*g, "step_m", p, s.roughness.step_m);
    if (s.roughness.amplitude_m > 2.0) r.fail(Reader::join(p, "amplitude_m"), "must be <= 2 m");
  }
  return s;
}

// One entry of geometry.obstacles -> its copies (a grid of identical footprints).
void parse_obstacle(const Reader& r, Site& site, const json& j, const std::string& path, int group) {
  r.object(j, path);
  r.known_keys(j,
               {"name", "shape", "center", "size_m", "yaw_deg", "radius_m", "sides", "grid", "material", "height_m",
                "runs", "note"},
               path);
  Obstacle o;
  o.name = r.string(j, "name", path, "");
  o.group = group;
  const std::string shape = r.string(j, "shape", path, "box");
  const Eigen::Vector2d center = r.point2(r.required(j, "center", path), Reader::join(path, "center"));
  const double yaw = r.number(j, "yaw_deg", path, 0.0) * kPi / 180.0;
  const Eigen::Rotation2Dd R(yaw);
  std::vector<Eigen::Vector2d> local;
  if (shape == "box") {
    if (r.optional(j, "radius_m") || r.optional(j, "sides")) r.fail(path, "a box has size_m, not radius_m / sides");
    const json& sz = r.required(j, "size_m", path);
    const Eigen::Vector2d size = r.point2(sz, Reader::join(path, "size_m"));
    if (!(size.x() > 0 && size.y() > 0)) r.fail(Reader::join(path, "size_m"), "both sides must be > 0");
    const Eigen::Vector2d h = size / 2;
    local = {{-h.x(), -h.y()}, {h.x(), -h.y()}, {h.x(), h.y()}, {-h.x(), h.y()}};
  } else if (shape == "cylinder") {
    if (r.optional(j, "size_m")) r.fail(Reader::join(path, "size_m"), "a cylinder has radius_m, not size_m");
    r.required(j, "radius_m", path);
    const double radius = r.positive(j, "radius_m", path, 1.0);
    const double sides = r.number(j, "sides", path, 12);
    if (sides != std::floor(sides) || sides < 3 || sides > 64)
      r.fail(Reader::join(path, "sides"), "must be an integer in [3, 64]");
    const int n = static_cast<int>(sides);
    for (int k = 0; k < n; ++k) {
      const double a = 2 * kPi * k / n;
      local.emplace_back(radius * std::cos(a), radius * std::sin(a));
    }
  } else {
    r.fail(Reader::join(path, "shape"), "unknown shape '" + shape + "' (known: box, cylinder)");
  }
  o.material = r.material(site, j, "material", path, "concrete");
  const double room_height = site.ceiling_z_m - site.floor_z_m;
  const double height = r.positive(j, "height_m", path, room_height);
  if (height > room_height + 1e-9)
    r.fail(Reader::join(path, "height_m"), "higher than the ceiling (" + std::to_string(room_height) + " m)");
  o.full_height = height >= room_height - 1e-9;
  o.top_z_m = o.full_height ? site.ceiling_z_m : site.floor_z_m + height;
  if (const json* runs = r.optional(j, "runs")) {
    const std::string p = Reader::join(path, "runs");
    r.array(*runs, p);
    if (runs->empty()) r.fail(p, "empty: list the runs in which it is there, or leave the field out (all runs)");
    for (std::size_t i = 0; i < runs->size(); ++i) o.runs.push_back(r.string((*runs)[i], Reader::index(p, i)));
  }
  int nx = 1, ny = 1;
  Eigen::Vector2d every = Eigen::Vector2d::Zero();
  if (const json* g = r.optional(j, "grid")) {
    const std::string p = Reader::join(path, "grid");
    r.object(*g, p);
    r.known_keys(*g, {"count", "every_m"}, p);
    const Eigen::Vector2d count = r.point2(r.required(*g, "count", p), Reader::join(p, "count"));
    if (count.x() != std::floor(count.x()) || count.y() != std::floor(count.y()) || count.minCoeff() < 1 ||
        count.maxCoeff() > 1000)
      r.fail(Reader::join(p, "count"), "expected [nx, ny], integers in [1, 1000]");
    nx = static_cast<int>(count.x());
    ny = static_cast<int>(count.y());
    every = r.point2(r.required(*g, "every_m", p), Reader::join(p, "every_m"));
    if ((nx > 1 && !(every.x() > 0)) || (ny > 1 && !(every.y() > 0)))
      r.fail(Reader::join(p, "every_m"), "the spacing must be > 0 along an axis with more than one copy");
  }
  if (site.obstacles.size() + static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny) > detail::kMaxObstacles)
    r.fail(j.contains("grid") ? Reader::join(path, "grid") : path, "the site would hold more than " +
                                                                       std::to_string(detail::kMaxObstacles) +
                                                                       " obstacles (every copy of every grid counted)");
  for (int iy = 0; iy < ny; ++iy)
    for (int ix = 0; ix < nx; ++ix) {
      Obstacle copy = o;
      const Eigen::Vector2d c = center + Eigen::Vector2d(ix * every.x(), iy * every.y());
      for (const auto& v : local) copy.footprint.push_back(c + R * v);
      site.obstacles.push_back(std::move(copy));
    }
}

AccessPoint parse_ap(const Reader& r, const json& j, const std::string& path) {
  r.object(j, path);
  r.known_keys(j, {"mac", "ssid", "hidden", "channel", "tx_power_dbm", "position", "runs", "note"}, path);
  AccessPoint ap;
  const std::string mac = r.string(r.required(j, "mac", path), Reader::join(path, "mac"));
  if (!parse_mac(mac, ap.mac)) r.fail(Reader::join(path, "mac"), "not a MAC address ('" + mac + "')");
  ap.ssid = r.string(j, "ssid", path, "");
  if (ap.ssid.size() > 32) r.fail(Reader::join(path, "ssid"), "longer than 32 bytes");
  ap.hidden = r.boolean(j, "hidden", path, false);
  const double ch = r.number_req(j, "channel", path);
  if (ch != std::floor(ch) || ch < 1 || ch > 13)
    r.fail(Reader::join(path, "channel"), "must be a 2.4 GHz channel 1-13");
  ap.channel = static_cast<int>(ch);
  ap.tx_power_dbm = r.number(j, "tx_power_dbm", path, ap.tx_power_dbm);
  if (ap.tx_power_dbm < -10 || ap.tx_power_dbm > 36)
    r.fail(Reader::join(path, "tx_power_dbm"), "must be in [-10, 36] dBm");
  ap.position = r.point3(r.required(j, "position", path), Reader::join(path, "position"));
  if (const json* runs = r.optional(j, "runs")) {
    const std::string p = Reader::join(path, "runs");
    r.array(*runs, p);
    if (runs->empty()) r.fail(p, "empty: list the runs in which the AP is on, or leave the field out (all runs)");
    for (std::size_t i = 0; i < runs->size(); ++i) ap.runs.push_back(r.string((*runs)[i], Reader::index(p, i)));
  }
  return ap;
}

RunSpec parse_run(const Reader& r, const json& j, const std::string& path) {
  r.object(j, path);
  r.known_keys(j,
               {"name", "waypoints", "speed_mps", "sensor_height_m", "lidar_model", "start_time_s",
                "wifi_start_offset_s", "platform", "motion", "drift", "note"},
               path);
  RunSpec run;
  run.name = r.string(r.required(j, "name", path), Reader::join(path, "name"));
  if (run.name.empty() || run.name.find_first_of("/\\ .") != std::string::npos)
    r.fail(Reader::join(path, "name"), "must be a non-empty name without '/', '\\', ' ' or '.' (it names a folder)");
  run.waypoints = r.polyline(r.required(j, "waypoints", path), Reader::join(path, "waypoints"), 2);
  r.required(j, "speed_mps", path);
  run.speed_mps = r.positive(j, "speed_mps", path, 1.0);
  if (run.speed_mps > 30) r.fail(Reader::join(path, "speed_mps"), "must be <= 30 m/s");
  run.sensor_height_m = r.positive(j, "sensor_height_m", path, run.sensor_height_m);
  const std::string model = r.string(r.required(j, "lidar_model", path), Reader::join(path, "lidar_model"));
  try {
    run.lidar = LidarModel::by_name(model);
  } catch (const UsageError&) {
    r.fail(
        Reader::join(path, "lidar_model"),
        "unknown LiDAR model '" + model + "' (known: vlp16-hires, os1-32, planar-<beams>[-<fov_deg>[-<max_range_m>]])");
  }
  run.lidar.name = model;  // run.json names the model as the site file does (a planar one keeps its fov and range)
  run.start_time_s = r.non_negative(j, "start_time_s", path, 0.0);
  run.wifi_start_offset_s = r.non_negative(j, "wifi_start_offset_s", path, run.wifi_start_offset_s);
  run.platform = r.string(j, "platform", path, "legged");
  MotionConfig& m = run.motion;
  if (run.platform == "legged") {
    m.bounce_amplitude_m = 0.015;
    m.bounce_frequency_hz = 2.0;
    m.roll_amplitude_deg = 1.0;
    m.pitch_amplitude_deg = 0.8;
    m.max_yaw_rate_deg_s = 60.0;
    m.corner_radius_m = 0.8;
  } else if (run.platform == "vehicle") {
    m.bounce_amplitude_m = 0.02;
    m.bounce_frequency_hz = 1.3;
    m.roll_amplitude_deg = 0.6;
    m.pitch_amplitude_deg = 0.8;
    m.max_yaw_rate_deg_s = 30.0;
    m.corner_radius_m = 6.0;
  } else {
    r.fail(Reader::join(path, "platform"), "expected \"legged\" or \"vehicle\" ('" + run.platform + "')");
  }
  if (const json* mj = r.optional(j, "motion")) {
    const std::string p = Reader::join(path, "motion");
    r.object(*mj, p);
    r.known_keys(*mj,
                 {"bounce_amplitude_m", "bounce_frequency_hz", "roll_amplitude_deg", "pitch_amplitude_deg",
                  "max_yaw_rate_deg_s", "corner_radius_m"},
                 p);
    m.bounce_amplitude_m = r.non_negative(*mj, "bounce_amplitude_m", p, m.bounce_amplitude_m);
    m.bounce_frequency_hz = r.positive(*mj, "bounce_frequency_hz", p, m.bounce_frequency_hz);
    m.roll_amplitude_deg = r.non_negative(*mj, "roll_amplitude_deg", p, m.roll_amplitude_deg);
    m.pitch_amplitude_deg = r.non_negative(*mj, "pitch_amplitude_deg", p, m.pitch_amplitude_deg);
    m.max_yaw_rate_deg_s = r.positive(*mj, "max_yaw_rate_deg_s", p, m.max_yaw_rate_deg_s);
    m.corner_radius_m = r.non_negative(*mj, "corner_radius_m", p, m.corner_radius_m);
  }
  if (const json* dj = r.optional(j, "drift")) {
    const std::string p = Reader::join(path, "drift");
    r.object(*dj, p);
    r.known_keys(
        *dj,
        {"scale_error_sigma", "yaw_random_walk_rad_sqrt_m", "z_random_walk_m_sqrt_m", "lateral_random_walk_m_sqrt_m"},
        p);
    DriftConfig& d = run.drift;
    d.scale_error_sigma = r.non_negative(*dj, "scale_error_sigma", p, d.scale_error_sigma);
    d.yaw_random_walk_rad_sqrt_m = r.non_negative(*dj, "yaw_random_walk_rad_sqrt_m", p, d.yaw_random_walk_rad_sqrt_m);
    d.z_random_walk_m_sqrt_m = r.non_negative(*dj, "z_random_walk_m_sqrt_m", p, d.z_random_walk_m_sqrt_m);
    d.lateral_random_walk_m_sqrt_m =
        r.non_negative(*dj, "lateral_random_walk_m_sqrt_m", p, d.lateral_random_walk_m_sqrt_m);
  }
  return run;
}

// Point in the convex polygon of one corridor segment / room (CCW), with a small tolerance.
bool in_rect(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, double width, const Eigen::Vector2d& p) {
  const Eigen::Vector2d u = (p1 - p0).normalized();
  const double s = (p - p0).dot(u);
  const double l = (p - p0).dot(Eigen::Vector2d(-u.y(), u.x()));
  const double len = (p1 - p0).norm();
  return s >= -width / 2 - 1e-9 && s <= len + width / 2 + 1e-9 && std::abs(l) <= width / 2 + 1e-9;
}

}  // namespace

bool in_free_space(const Site& site, const Eigen::Vector2d& p) {
  for (const auto& s : site.spaces) {
    if (s.is_room) {
      if (p.x() >= s.min.x() && p.x() <= s.max.x() && p.y() >= s.min.y() && p.y() <= s.max.y()) return true;
      continue;
    }
    for (std::size_t i = 0; i + 1 < s.path.size(); ++i)
      if (in_rect(s.path[i], s.path[i + 1], s.width_m, p)) return true;
  }
  return false;
}

Site parse_site(const std::string& json_text, const std::string& source_name) {
  const Reader r(source_name);
  const json root = io::parse_json(json_text, source_name);
  r.object(root, "(root)");
  r.known_keys(
      root, {"format", "name", "description", "geometry", "access_points", "radio", "lidar_noise", "runs", "note"}, "");
  Site site;
  site.source_text = json_text;
  const std::string format = r.string(root, "format", "", "radiomap-site v1");
  if (format != "radiomap-site v1")
    r.fail("format", "unsupported format '" + format + "' (expected \"radiomap-site v1\")");
  site.name = r.string(r.required(root, "name", ""), "name");
  site.description = r.string(root, "description", "", "");
  site.materials = default_materials();

  const json& g = r.object(r.required(root, "geometry", ""), "geometry");
  r.known_keys(g, {"floor_z_m", "ceiling_z_m", "materials", "spaces", "walls", "obstacles"}, "geometry");
  site.floor_z_m = r.number(g, "floor_z_m", "geometry", 0.0);
  site.ceiling_z_m = r.number(g, "ceiling_z_m", "geometry", 3.0);
  if (!(site.ceiling_z_m > site.floor_z_m + 0.5))
    r.fail("geometry.ceiling_z_m", "must be at least 0.5 m above floor_z_m");
  if (const json* m = r.optional(g, "materials")) parse_materials(r, *m, "geometry.materials", site);
  const json& spaces = r.array(r.required(g, "spaces", "geometry"), "geometry.spaces");
  if (spaces.empty()) r.fail("geometry.spaces", "empty: a site needs at least one corridor, tunnel or room");
  for (std::size_t i = 0; i < spaces.size(); ++i)
    site.spaces.push_back(parse_space(r, site, spaces[i], Reader::index("geometry.spaces", i)));
  if (const json* walls = r.optional(g, "walls")) {
    r.array(*walls, "geometry.walls");
    for (std::size_t i = 0; i < walls->size(); ++i) {
      const std::string p = Reader::index("geometry.walls", i);
      const json& w = r.object((*walls)[i], p);
      r.known_keys(w, {"from", "to", "material"}, p);
      WallSpec spec;
      spec.from = r.point2(r.required(w, "from", p), Reader::join(p, "from"));
      spec.to = r.point2(r.required(w, "to", p), Reader::join(p, "to"));
      if ((spec.to - spec.from).norm() < 1e-6) r.fail(p, "zero-length wall");
      spec.material = r.material(site, w, "material", p, "concrete");
      site.walls.push_back(spec);
    }
  }

  if (const json* obstacles = r.optional(g, "obstacles")) {
    r.array(*obstacles, "geometry.obstacles");
    for (std::size_t i = 0; i < obstacles->size(); ++i)
      parse_obstacle(r, site, (*obstacles)[i], Reader::index("geometry.obstacles", i), static_cast<int>(i));
  }

  if (const json* radio = r.optional(root, "radio")) {
    const std::string p = "radio";
    r.object(*radio, p);
    r.known_keys(*radio,
                 {"d0_m", "pl_d0_db", "path_loss_exponent", "shadowing_sigma_db", "shadowing_correlation_m",
                  "noise_sigma_db", "sensitivity_dbm", "miss_base_p", "miss_knee_db", "miss_width_db", "rssi_max_dbm"},
                 p);
    RadioConfig& c = site.radio;
    c.d0_m = r.positive(*radio, "d0_m", p, c.d0_m);
    c.pl_d0_db = r.number(*radio, "pl_d0_db", p, c.pl_d0_db);
    c.path_loss_exponent = r.positive(*radio, "path_loss_exponent", p, c.path_loss_exponent);
    c.shadowing_sigma_db = r.non_negative(*radio, "shadowing_sigma_db", p, c.shadowing_sigma_db);
    c.shadowing_correlation_m = r.positive(*radio, "shadowing_correlation_m", p, c.shadowing_correlation_m);
    c.noise_sigma_db = r.non_negative(*radio, "noise_sigma_db", p, c.noise_sigma_db);
    c.sensitivity_dbm = r.number(*radio, "sensitivity_dbm", p, c.sensitivity_dbm);
    c.miss_base_p = r.probability(*radio, "miss_base_p", p, c.miss_base_p);
    c.miss_knee_db = r.number(*radio, "miss_knee_db", p, c.miss_knee_db);
    c.miss_width_db = r.positive(*radio, "miss_width_db", p, c.miss_width_db);
    c.rssi_max_dbm = r.number(*radio, "rssi_max_dbm", p, c.rssi_max_dbm);
    if (c.sensitivity_dbm < -127 || c.rssi_max_dbm > 0 || c.sensitivity_dbm >= c.rssi_max_dbm)
      r.fail(p, "need -127 <= sensitivity_dbm < rssi_max_dbm <= 0");
  }
  if (const json* ln = r.optional(root, "lidar_noise")) {
    const std::string p = "lidar_noise";
    r.object(*ln, p);
    r.known_keys(*ln, {"range_sigma_m", "dropout_p", "grazing_limit_deg", "floor_reflectivity", "ceiling_reflectivity"},
                 p);
    LidarNoiseConfig& c = site.lidar_noise;
    c.range_sigma_m = r.non_negative(*ln, "range_sigma_m", p, c.range_sigma_m);
    c.dropout_p = r.probability(*ln, "dropout_p", p, c.dropout_p);
    c.grazing_limit_deg = r.positive(*ln, "grazing_limit_deg", p, c.grazing_limit_deg);
    if (c.grazing_limit_deg > 90) r.fail(Reader::join(p, "grazing_limit_deg"), "must be <= 90");
    c.floor_reflectivity = r.probability(*ln, "floor_reflectivity", p, c.floor_reflectivity);
    c.ceiling_reflectivity = r.probability(*ln, "ceiling_reflectivity", p, c.ceiling_reflectivity);
  }

  const json& runs = r.array(r.required(root, "runs", ""), "runs");
  if (runs.empty()) r.fail("runs", "empty: a site needs at least one run");
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const std::string p = Reader::index("runs", i);
    RunSpec run = parse_run(r, runs[i], p);
    if (site.run_index(run.name) >= 0) r.fail(Reader::join(p, "name"), "duplicate run name '" + run.name + "'");
    if (run.sensor_height_m >= site.ceiling_z_m - site.floor_z_m)
      r.fail(Reader::join(p, "sensor_height_m"), "must be below the ceiling");
    site.runs.push_back(std::move(run));
  }
  for (const Obstacle& o : site.obstacles)
    for (std::size_t k = 0; k < o.runs.size(); ++k)
      if (site.run_index(o.runs[k]) < 0)
        r.fail(
            Reader::index("geometry.obstacles", static_cast<std::size_t>(o.group)) + ".runs[" + std::to_string(k) + "]",
            "no run named '" + o.runs[k] + "'");
  detail::check_site_limits(site, source_name);
  // Waypoint paths must stay in the free space (sampled every 0.25 m along the straight segments) and keep
  // kObstacleClearance from the obstacles that are there during the run.
  constexpr double kObstacleClearance = 0.2;  // [m]
  for (std::size_t i = 0; i < site.runs.size(); ++i) {
    std::vector<const Obstacle*> present;
    std::vector<Eigen::AlignedBox2d> boxes;
    for (const Obstacle& o : site.obstacles) {
      if (!o.present_in(site.runs[i].name)) continue;
      Eigen::AlignedBox2d box;
      for (const auto& v : o.footprint) box.extend(v);
      box.min().array() -= kObstacleClearance;
      box.max().array() += kObstacleClearance;
      present.push_back(&o);
      boxes.push_back(box);
    }
    const auto& w = site.runs[i].waypoints;
    for (std::size_t k = 0; k + 1 < w.size(); ++k) {
      const double len = (w[k + 1] - w[k]).norm();
      const int n = std::max(1, static_cast<int>(std::ceil(len / 0.25)));
      for (int q = 0; q <= n; ++q) {
        const Eigen::Vector2d p = w[k] + (w[k + 1] - w[k]) * (static_cast<double>(q) / n);
        if (!in_free_space(site, p)) {
          char buf[96];
          std::snprintf(buf, sizeof buf, "the path leaves the free space at (%.2f, %.2f)", p.x(), p.y());
          r.fail(Reader::index("runs", i) + ".waypoints" + "[" + std::to_string(k + 1) + "]", buf);
        }
        for (std::size_t b = 0; b < present.size(); ++b) {
          if (!boxes[b].contains(p) || distance_to_footprint(*present[b], p) >= kObstacleClearance) continue;
          char buf[160];
          std::snprintf(buf, sizeof buf, "the path passes within %.2f m of obstacle %d ('%s') at (%.2f, %.2f)",
                        kObstacleClearance, present[b]->group, present[b]->name.c_str(), p.x(), p.y());
          r.fail(Reader::index("runs", i) + ".waypoints" + "[" + std::to_string(k + 1) + "]", buf);
        }
      }
    }
  }

  if (const json* aps = r.optional(root, "access_points")) {
    r.array(*aps, "access_points");
    std::set<Mac> macs;
    for (std::size_t i = 0; i < aps->size(); ++i) {
      const std::string p = Reader::index("access_points", i);
      AccessPoint ap = parse_ap(r, (*aps)[i], p);
      if (!macs.insert(ap.mac).second) r.fail(Reader::join(p, "mac"), "duplicate MAC " + format_mac(ap.mac));
      for (std::size_t k = 0; k < ap.runs.size(); ++k)
        if (site.run_index(ap.runs[k]) < 0)
          r.fail(Reader::join(p, "runs") + "[" + std::to_string(k) + "]", "no run named '" + ap.runs[k] + "'");
      detail::check_access_point_limits(ap, p, source_name);
      site.access_points.push_back(std::move(ap));
    }
  }
  return site;
}

Site load_site(const std::string& path) {
  Site site = parse_site(io::read_file(path), path);
  site.source_path = path;
  return site;
}

}  // namespace radiomap::sim
