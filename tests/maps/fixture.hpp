#pragma once
// A small synthetic survey with analytic ground truth, written in the simulator's layout:
//   DIR/trajectory.tum, DIR/lidar/NNNNNN.pcd + DIR/lidar/times.txt, DIR/wifi.log, DIR/run.json.
// Scene: a straight corridor along +x (walls y = +-2 m, floor z = -1 m, ceiling z = +2 m) with pillars every 8 m.
// Motion: x(t) = x0 + v t, y(t) = 0.3 sin(0.2 t), yaw(t) = 0.1 sin(0.3 t), so the pose at any t is known exactly.
// Wi-Fi: APs at known positions, RSSI = -40 - 20 log10(d) (rounded), one scan every 1.5 s.
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "radiomap/angles.hpp"
#include "radiomap/io/cloud.hpp"
#include "radiomap/io/esp32_log.hpp"
#include "radiomap/io/kitti_poses.hpp"
#include "radiomap/io/tum.hpp"
#include "radiomap/lidar_model.hpp"
#include "radiomap/types.hpp"

namespace fixture {

namespace fs = std::filesystem;
using radiomap::kPi;

struct Motion {
  double x0 = 0.0, v = 1.0;  // [m], [m/s]
  Eigen::Isometry3d pose(double t) const {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(0.1 * std::sin(0.3 * t), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T.translation() = Eigen::Vector3d(x0 + v * t, 0.3 * std::sin(0.2 * t), 0.0);
    return T;
  }
};

inline radiomap::LidarModel model() {
  radiomap::LidarModel m;
  m.name = "test-8x120";
  m.rings = 8;
  m.elevation_min_deg = -15;
  m.elevation_max_deg = 15;
  m.azimuth_bins = 120;
  m.max_range_m = 40;
  return m;
}

/// Ray cast against the corridor from `o` along unit `d` (map frame); returns range or -1.
inline double cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_range) {
  double best = max_range + 1;
  auto plane = [&](int axis, double value) {
    if (std::abs(d[axis]) < 1e-12) return;
    const double t = (value - o[axis]) / d[axis];
    if (t > 1e-6 && t < best) best = t;
  };
  plane(1, 2.0);
  plane(1, -2.0);
  plane(2, -1.0);
  plane(2, 2.0);
  // Pillars: 0.4 m squares at x = 8k, y in [1.2, 1.6] (slab test).
  for (int k = -2; k < 40; ++k) {
    const Eigen::Vector3d lo(8.0 * k - 0.2, 1.2, -1.0), hi(8.0 * k + 0.2, 1.6, 2.0);
    double t0 = 0, t1 = best;
    bool hit = true;
    for (int a = 0; a < 3 && hit; ++a) {
      if (std::abs(d[a]) < 1e-12) {
        if (o[a] < lo[a] || o[a] > hi[a]) hit = false;
        continue;
      }
      double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      if (t0 > t1) hit = false;
    }
    if (hit && t0 > 1e-6 && t0 < best) best = t0;
  }
  return best <= max_range ? best : -1;
}

inline radiomap::LidarScan scan_at(const Eigen::Isometry3d& T_map_robot, const radiomap::LidarModel& m) {
  radiomap::LidarScan s;
  for (int r = 0; r < m.rings; ++r) {
    const double el = m.ring_elevation_deg(r) * kPi / 180;
    for (int c = 0; c < m.azimuth_bins; ++c) {
      const double az = kPi - 2 * kPi * (c + 0.5) / m.azimuth_bins;
      const Eigen::Vector3d d_s(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      const double range = cast(T_map_robot.translation(), T_map_robot.rotation() * d_s, m.max_range_m);
      if (range < m.min_range_m) continue;
      s.points.push_back((range * d_s).cast<float>());
      s.intensity.push_back(static_cast<float>(r * 10 + c % 7));
      s.ring.push_back(static_cast<std::uint16_t>(r));
    }
  }
  return s;
}

struct Ap {
  radiomap::Mac mac;
  Eigen::Vector3d position;
  std::string ssid;
  int channel;
};

inline std::vector<Ap> aps() {
  return {{0x024f1a000001ULL, {5, 1.5, 1}, "corridor-net", 1},
          {0x024f1a000002ULL, {20, -1.5, 1}, "corridor-net", 6},
          {0x024f1a000003ULL, {35, 1.5, 1}, "", 11},
          {0x024f1a000004ULL, {50, -1.5, 1}, "lab, \"guest\"", 6}};
}

inline int rssi_at(const Ap& ap, const Eigen::Vector3d& p) {
  const double d = std::max(0.5, (ap.position - p).norm());
  return static_cast<int>(std::lround(-40 - 20 * std::log10(d)));
}

struct Survey {
  std::string dir, trajectory, scans, wifi;
  Motion motion;
  std::vector<double> frame_stamps;
  std::vector<radiomap::WifiScan> wifi_scans;
};

/// Writes a survey of `frames` LiDAR frames at 10 Hz starting at t0 + 0.05 s. The trajectory covers
/// [t0, t0 + frames / 10 + 0.1] at 20 Hz; `wifi_extra_outside` scans are placed after its end.
inline Survey write_survey(const std::string& dir, int frames, double t0 = 100.0, double x0 = 0.0,
                           int wifi_extra_outside = 0, std::uint64_t mac_offset = 0) {
  Survey s;
  s.dir = dir;
  s.motion.x0 = x0;
  fs::create_directories(fs::path(dir) / "lidar");
  const double t_end = frames / 10.0 + 0.1;
  radiomap::Trajectory traj;
  for (int i = 0; i * 0.05 <= t_end + 1e-9; ++i) {
    radiomap::StampedPose p;
    p.stamp = t0 + i * 0.05;
    p.T_map_robot = s.motion.pose(i * 0.05);
    traj.push_back(p);
  }
  s.trajectory = (fs::path(dir) / "trajectory_estimate.tum").string();
  radiomap::io::write_tum(s.trajectory, traj);
  s.scans = (fs::path(dir) / "lidar").string();
  const auto m = model();
  for (int i = 0; i < frames; ++i) {
    const double t = 0.05 + i * 0.1;
    char name[32];
    std::snprintf(name, sizeof name, "%06d.pcd", i);
    radiomap::io::write_pcd_binary((fs::path(s.scans) / name).string(), scan_at(s.motion.pose(t), m));
    s.frame_stamps.push_back(t0 + t);
  }
  radiomap::io::write_times((fs::path(s.scans) / "times.txt").string(), s.frame_stamps);
  std::ofstream(fs::path(dir) / "run.json")
      << "{\"lidar_model\": {\"name\": \"test-8x120\", \"rings\": 8, \"elevation_min_deg\": -15, "
         "\"elevation_max_deg\": 15, \"azimuth_bins\": 120, \"max_range_m\": 40}}\n";
  const auto access_points = aps();
  const int n_wifi = static_cast<int>(t_end / 1.5);
  for (int k = 0; k < n_wifi + wifi_extra_outside; ++k) {
    radiomap::WifiScan w;
    const double t = 0.7 + 1.5 * k;
    w.stamp = t0 + t;
    const Eigen::Vector3d p = s.motion.pose(t).translation();
    for (const auto& ap : access_points) {
      const int rssi = rssi_at(ap, p);
      if (rssi < -95) continue;
      w.readings.push_back({ap.mac + mac_offset, ap.ssid, rssi, ap.channel});
    }
    if (!w.readings.empty()) s.wifi_scans.push_back(w);
  }
  s.wifi = (fs::path(dir) / "wifi.log").string();
  radiomap::io::write_esp32_log(s.wifi, s.wifi_scans);
  return s;
}

}  // namespace fixture
