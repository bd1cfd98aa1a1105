#pragma once
// Real-size scans for the descriptor tests: every beam of a spinning model (an OS1-32 gives 32 x 1024 = 32.8k
// points) ray cast in the analytic room of synthetic.hpp, with the beam azimuths jittered over whole columns (so
// that points fall anywhere in a pixel, also next to its edges, and some pixels get two returns), range noise, and
// a few points every projection must drop (NaN, at the origin, beyond the maximum range, a ring the model lacks).
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include "synthetic.hpp"

namespace radiomap::test {

/// A scan of `model` at (x, y) with heading yaw [rad]; `seed` draws the jitter and noise. with_rings = false leaves
/// scan.ring empty (the projection then picks the row by elevation).
inline LidarScan real_size_scan(const LidarModel& model, double x, double y, double yaw, unsigned seed,
                                bool with_rings = true) {
  const Scene scene;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.02);
  LidarScan scan;
  const int beams = static_cast<int>(std::lround(model.azimuth_bins * model.azimuth_fov_deg / 360.0));
  for (int b = 0; b < beams; ++b) {  // column-major, as a spinning sensor sends its points
    for (int r = 0; r < model.rings; ++r) {
      const double el = model.ring_elevation_deg(r) * kPi / 180.0;
      const double az = -model.azimuth_fov_deg / 2 * kPi / 180.0 +
                        (b + 0.5 + 0.6 * jitter(rng)) * 2 * kPi / model.azimuth_bins;  // sensor frame
      const double wx = std::cos(el) * std::cos(az + yaw), wy = std::cos(el) * std::sin(az + yaw), wz = std::sin(el);
      const double hit = scene.cast(x, y, 0.0, wx, wy, wz);
      if (hit < 0.0) continue;
      const double t = hit + noise(rng);
      scan.points.emplace_back(static_cast<float>(t * std::cos(el) * std::cos(az)),
                               static_cast<float>(t * std::cos(el) * std::sin(az)),
                               static_cast<float>(t * std::sin(el)));
      if (with_rings) scan.ring.push_back(static_cast<std::uint16_t>(r));
    }
  }
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float far = static_cast<float>(model.max_range_m + 1.0);
  for (const Eigen::Vector3f& p : {Eigen::Vector3f(nan, 1.0f, 0.0f), Eigen::Vector3f(0.0f, 0.0f, 0.0f),
                                   Eigen::Vector3f(far, 0.0f, 0.0f), Eigen::Vector3f(3.0f, 2.0f, 0.1f)}) {
    scan.points.push_back(p);
    if (with_rings) scan.ring.push_back(0);
  }
  if (with_rings) scan.ring.back() = static_cast<std::uint16_t>(model.rings);  // a ring the model does not have
  return scan;
}

}  // namespace radiomap::test
