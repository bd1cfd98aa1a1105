#pragma once
// Small synthetic sites with analytic answers (free-space grids, log-distance radio surveys), shared by the
// radio and the view tests.
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "common/test_util.hpp"
#include "radiomap/radio/radio_map.hpp"

namespace fixtures {

/// A fresh scratch folder for one test.
inline std::string temp_dir(const std::string& name) { return test_util::fresh_dir("views", name).string(); }

using namespace radiomap;
using namespace radiomap::radio;

/// A room [0, w] x [0, h] of free cells inside a one-cell occupied border (the grid spans [-res, w+res]).
inline FreeSpaceGrid room(double w, double h, double res) {
  GridGeometry g;
  g.origin_x = -res;
  g.origin_y = -res;
  g.resolution = res;
  g.width = static_cast<int>(std::lround(w / res)) + 2;
  g.height = static_cast<int>(std::lround(h / res)) + 2;
  FreeSpaceGrid grid = FreeSpaceGrid::filled(g, CellState::Occupied);
  grid.fill_rect(0, 0, w, h, CellState::Free);
  return grid;
}

/// Log-distance path loss: RSSI(d) = p0 - 10 n log10(max(d, 1) / 1 m)  [dBm].
inline double log_distance(double d, double p0 = -40.0, double n = 2.5) {
  return p0 - 10.0 * n * std::log10(std::max(d, 1.0));
}

inline Fingerprint fingerprint(double x, double y, std::vector<ApReading> readings) {
  Fingerprint f;
  f.position_map = {x, y, 0.0};
  f.readings = std::move(readings);
  return f;
}

inline ApReading reading(Mac mac, int rssi, const std::string& ssid = "net") {
  ApReading r;
  r.mac = mac;
  r.rssi_dbm = rssi;
  r.ssid = ssid;
  r.channel = 6;
  return r;
}

/// Fingerprints on a regular grid over [x0, x1] x [y0, y1] (step), each hearing one AP at `ap` with the
/// log-distance model (rounded to integer dBm as a scanner reports it).
inline std::vector<Fingerprint> grid_survey(double x0, double y0, double x1, double y1, double step,
                                            const Eigen::Vector2d& ap, Mac mac = 0x024f1a000007ULL) {
  std::vector<Fingerprint> out;
  for (double y = y0; y <= y1 + 1e-9; y += step)
    for (double x = x0; x <= x1 + 1e-9; x += step) {
      const double d = (Eigen::Vector2d(x, y) - ap).norm();
      out.push_back(fingerprint(x, y, {reading(mac, static_cast<int>(std::lround(log_distance(d))))}));
    }
  return out;
}

}  // namespace fixtures
