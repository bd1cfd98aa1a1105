// check_site_limits(): physical bounds of every number of a parsed site (site_limits.hpp, docs/simulator.md).
#include "site_limits.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "radiomap/error.hpp"

namespace radiomap::sim::detail {
namespace {

constexpr double kMaxExtentM = 1e5;       // [m] every coordinate of the site: 100 km around the origin
constexpr double kMaxRunSeconds = 86400;  // [s] one run lasts at most a day (864 000 LiDAR frames)
constexpr double kMaxStartS = 1e10;       // [s] survey clock: unix times fit, and 1e-5 s steps still add up
constexpr double kMaxPieces = 2e5;        // wall pieces a site may generate (roughness steps, features)

struct Checker {
  const std::string& source;
  [[noreturn]] void fail(const std::string& field, const std::string& problem) const {
    throw InputError(source, 0, field, problem);
  }
  void range(double v, double lo, double hi, const std::string& field, const char* unit) const {
    if (!(v >= lo && v <= hi)) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "%g is outside [%g, %g]%s%s", v, lo, hi, *unit ? " " : "", unit);
      fail(field, buf);
    }
  }
  void point(const Eigen::Vector2d& p, const std::string& field) const {
    range(p.x(), -kMaxExtentM, kMaxExtentM, field + "[0]", "m");
    range(p.y(), -kMaxExtentM, kMaxExtentM, field + "[1]", "m");
  }
};

std::string at(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

}  // namespace

void check_site_limits(const Site& site, const std::string& source) {
  const Checker c{source};
  c.range(site.floor_z_m, -kMaxExtentM, kMaxExtentM, "geometry.floor_z_m", "m");
  c.range(site.ceiling_z_m - site.floor_z_m, 0.5, 1000.0, "geometry.ceiling_z_m", "m above floor_z_m");
  for (const Material& m : site.materials)
    c.range(m.attenuation_db, 0.0, 200.0, "geometry.materials." + m.name + ".attenuation_db", "dB");
  double pieces = 0;
  for (std::size_t i = 0; i < site.spaces.size(); ++i) {
    const Space& s = site.spaces[i];
    const std::string p = at("geometry.spaces", i);
    double length = 0;
    if (s.is_room) {
      c.point(s.min, p + ".room.min");
      c.point(s.max, p + ".room.max");
      length = 2 * ((s.max - s.min).x() + (s.max - s.min).y());
    } else {
      for (std::size_t k = 0; k < s.path.size(); ++k) c.point(s.path[k], at(p + ".corridor", k));
      for (std::size_t k = 1; k < s.path.size(); ++k) length += 2 * (s.path[k] - s.path[k - 1]).norm();
      c.range(s.width_m, 0.1, 1000.0, p + ".width_m", "m");
    }
    for (std::size_t k = 0; k < s.features.size(); ++k) {
      const WallFeature& f = s.features[k];
      const std::string q = at(p + ".features", k);
      c.range(f.every_m, 0.05, kMaxExtentM, q + ".every_m", "m");
      c.range(f.offset_m, 0.0, kMaxExtentM, q + ".offset_m", "m");
      c.range(f.width_m, 0.01, 1000.0, q + ".width_m", "m");
      pieces += 4 * length / f.every_m;
    }
    if (s.roughness.amplitude_m > 0) {
      c.range(s.roughness.step_m, 0.01, 1000.0, p + ".roughness.step_m", "m");
      c.range(s.roughness.wavelength_m, 0.01, kMaxExtentM, p + ".roughness.wavelength_m", "m");
      pieces += length / s.roughness.step_m;
    }
    if (pieces > kMaxPieces) {
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "the site's walls would be cut into more than %g pieces (lengths / roughness.step_m, lengths / "
                    "features' every_m): make them coarser",
                    kMaxPieces);
      c.fail(p, buf);
    }
  }
  for (std::size_t i = 0; i < site.walls.size(); ++i) {
    c.point(site.walls[i].from, at("geometry.walls", i) + ".from");
    c.point(site.walls[i].to, at("geometry.walls", i) + ".to");
  }
  // Obstacles: only their footprints (every copy of a grid) remain after parsing, so the limits are on those:
  // every corner within the site's extent (center, size_m / radius_m, grid.every_m), no side shorter than 1 mm, a
  // top at least 1 cm above the floor, and their sides count as wall pieces.
  for (std::size_t i = 0; i < site.obstacles.size(); ++i) {
    const Obstacle& o = site.obstacles[i];
    const std::string p = at("geometry.obstacles", static_cast<std::size_t>(std::max(o.group, 0)));
    for (std::size_t k = 0; k < o.footprint.size(); ++k) {
      const Eigen::Vector2d& v = o.footprint[k];
      const Eigen::Vector2d& w = o.footprint[(k + 1) % o.footprint.size()];
      if (!(std::abs(v.x()) <= kMaxExtentM && std::abs(v.y()) <= kMaxExtentM)) {
        char buf[200];
        std::snprintf(buf, sizeof buf,
                      "a corner of its footprint lies at (%g, %g), outside [%g, %g] m (center, size_m / radius_m or "
                      "grid.every_m)",
                      v.x(), v.y(), -kMaxExtentM, kMaxExtentM);
        c.fail(p, buf);
      }
      if (!((w - v).norm() >= 1e-3)) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "a side of its footprint is %g m long, below 0.001 m (size_m / radius_m)",
                      (w - v).norm());
        c.fail(p, buf);
      }
    }
    if (!o.full_height) c.range(o.top_z_m - site.floor_z_m, 0.01, 1000.0, p + ".height_m", "m");
    pieces += static_cast<double>(o.footprint.size());
  }
  if (pieces > kMaxPieces) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "the site's walls and obstacle sides would be more than %g pieces: fewer or simpler obstacles",
                  kMaxPieces);
    c.fail("geometry.obstacles", buf);
  }
  const RadioConfig& r = site.radio;
  c.range(r.d0_m, 0.01, 1000.0, "radio.d0_m", "m");
  c.range(r.pl_d0_db, -100.0, 200.0, "radio.pl_d0_db", "dB");
  c.range(r.path_loss_exponent, 0.1, 10.0, "radio.path_loss_exponent", "");
  c.range(r.shadowing_sigma_db, 0.0, 50.0, "radio.shadowing_sigma_db", "dB");
  c.range(r.shadowing_correlation_m, 0.1, 1e4, "radio.shadowing_correlation_m", "m");
  c.range(r.noise_sigma_db, 0.0, 50.0, "radio.noise_sigma_db", "dB");
  c.range(r.miss_knee_db, -100.0, 100.0, "radio.miss_knee_db", "dB");
  c.range(r.miss_width_db, 0.01, 100.0, "radio.miss_width_db", "dB");
  c.range(site.lidar_noise.range_sigma_m, 0.0, 10.0, "lidar_noise.range_sigma_m", "m");
  for (std::size_t i = 0; i < site.runs.size(); ++i) {
    const RunSpec& run = site.runs[i];
    const std::string p = at("runs", i);
    for (std::size_t k = 0; k < run.waypoints.size(); ++k) c.point(run.waypoints[k], at(p + ".waypoints", k));
    c.range(run.speed_mps, 0.01, 30.0, p + ".speed_mps", "m/s");
    c.range(run.start_time_s, 0.0, kMaxStartS, p + ".start_time_s", "s");
    c.range(run.wifi_start_offset_s, 0.0, 3600.0, p + ".wifi_start_offset_s", "s");
    double length = 0;
    for (std::size_t k = 1; k < run.waypoints.size(); ++k) length += (run.waypoints[k] - run.waypoints[k - 1]).norm();
    if (length / run.speed_mps > kMaxRunSeconds) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "the run would last %.3g h (%.0f m at %g m/s); at most %g h",
                    length / run.speed_mps / 3600, length, run.speed_mps, kMaxRunSeconds / 3600);
      c.fail(p + ".speed_mps", buf);
    }
    const MotionConfig& m = run.motion;
    const std::string q = p + ".motion";
    c.range(m.bounce_amplitude_m, 0.0, 1.0, q + ".bounce_amplitude_m", "m");
    c.range(m.bounce_frequency_hz, 0.01, 100.0, q + ".bounce_frequency_hz", "Hz");
    c.range(m.roll_amplitude_deg, 0.0, 45.0, q + ".roll_amplitude_deg", "deg");
    c.range(m.pitch_amplitude_deg, 0.0, 45.0, q + ".pitch_amplitude_deg", "deg");
    c.range(m.max_yaw_rate_deg_s, 1.0, 3600.0, q + ".max_yaw_rate_deg_s", "deg/s");
    c.range(m.corner_radius_m, 0.0, 1000.0, q + ".corner_radius_m", "m");
    const DriftConfig& d = run.drift;
    const std::string e = p + ".drift";
    c.range(d.scale_error_sigma, 0.0, 0.5, e + ".scale_error_sigma", "");
    c.range(d.yaw_random_walk_rad_sqrt_m, 0.0, 1.0, e + ".yaw_random_walk_rad_sqrt_m", "rad/sqrt(m)");
    c.range(d.z_random_walk_m_sqrt_m, 0.0, 10.0, e + ".z_random_walk_m_sqrt_m", "m/sqrt(m)");
    c.range(d.lateral_random_walk_m_sqrt_m, 0.0, 10.0, e + ".lateral_random_walk_m_sqrt_m", "m/sqrt(m)");
  }
}

void check_access_point_limits(const AccessPoint& ap, const std::string& field, const std::string& source) {
  const Checker c{source};
  c.point(ap.position.head<2>(), field + ".position");
  c.range(ap.position.z(), -kMaxExtentM, kMaxExtentM, field + ".position[2]", "m");
}

}  // namespace radiomap::sim::detail
