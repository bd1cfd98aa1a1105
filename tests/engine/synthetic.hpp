#pragma once
// Test fixtures of the engine tests: an analytic scene (a room with pillars, floor and ceiling) ray cast
// exactly, so that scans taken from known poses are references independent of the code under test.
#include <cmath>
#include <random>
#include <vector>

#include "radiomap/angles.hpp"
#include "radiomap/lidar_model.hpp"
#include "radiomap/types.hpp"

namespace radiomap::test {

/// T_map_robot of a robot at (x, y, 0) [m] with heading yaw [rad].
inline Eigen::Isometry3d pose(double x, double y, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, 0);
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

struct Pillar {
  double x, y, r;
};

struct Scene {
  double xmin = -12, xmax = 15, ymin = -5, ymax = 9;  // room walls [m]
  double floor_z = -1.2, ceil_z = 2.8;                // [m]
  std::vector<Pillar> pillars = {{3, 2, 0.6}, {-6, 4, 0.9}, {8, -2, 0.5}, {-2, -3, 0.4}, {11, 6, 1.2}};

  /// Range along the unit direction (dx, dy, dz) from (ox, oy, oz); < 0 when nothing is hit.
  double cast(double ox, double oy, double oz, double dx, double dy, double dz) const {
    double best = 1e9;
    auto plane = [&](double o, double d, double v) {
      if (std::abs(d) < 1e-12) return;
      const double t = (v - o) / d;
      if (t > 1e-6 && t < best) best = t;
    };
    plane(ox, dx, xmin);
    plane(ox, dx, xmax);
    plane(oy, dy, ymin);
    plane(oy, dy, ymax);
    plane(oz, dz, floor_z);
    plane(oz, dz, ceil_z);
    for (const auto& p : pillars) {  // vertical cylinders
      const double fx = ox - p.x, fy = oy - p.y;
      const double a = dx * dx + dy * dy, b = 2 * (fx * dx + fy * dy), c = fx * fx + fy * fy - p.r * p.r;
      const double disc = b * b - 4 * a * c;
      if (a < 1e-12 || disc < 0) continue;
      const double t = (-b - std::sqrt(disc)) / (2 * a);
      if (t > 1e-6 && t < best) best = t;
    }
    return best < 1e8 ? best : -1.0;
  }
};

/// Scan taken by `model` at (x, y, 0) with heading `yaw` [rad]; points in the sensor frame, rings filled.
/// `azimuth_offset` [rad] shifts the beams so that rotated scans do not share the same beam directions.
inline LidarScan cast_scan(const Scene& scene, const LidarModel& model, double x, double y, double yaw,
                           double azimuth_offset = 0.0) {
  LidarScan scan;
  const int beams = static_cast<int>(std::lround(model.azimuth_bins * model.azimuth_fov_deg / 360.0));
  for (int r = 0; r < model.rings; ++r) {
    const double el = model.ring_elevation_deg(r) * kPi / 180.0;
    for (int b = 0; b < beams; ++b) {
      const double az = -model.azimuth_fov_deg / 2 * kPi / 180.0 + (b + 0.5) * 2 * kPi / model.azimuth_bins +
                        azimuth_offset;  // sensor frame
      const double wx = std::cos(el) * std::cos(az + yaw), wy = std::cos(el) * std::sin(az + yaw), wz = std::sin(el);
      const double t = scene.cast(x, y, 0.0, wx, wy, wz);
      if (t < model.min_range_m || t > model.max_range_m) continue;
      scan.points.emplace_back(static_cast<float>(t * std::cos(el) * std::cos(az)),
                               static_cast<float>(t * std::cos(el) * std::sin(az)),
                               static_cast<float>(t * std::sin(el)));
      scan.ring.push_back(static_cast<std::uint16_t>(r));
    }
  }
  return scan;
}

}  // namespace radiomap::test
