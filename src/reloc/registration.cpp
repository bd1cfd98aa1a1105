// Voxel-grid downsampling of the registration (the GICP itself is gicp.cpp).
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "radiomap/reloc/registration.hpp"

namespace radiomap::reloc {

std::vector<Eigen::Vector3f> voxel_downsample(const std::vector<Eigen::Vector3f>& points, double leaf_m) {
  if (!(leaf_m > 0.0)) return points;
  std::vector<std::pair<std::int64_t, std::size_t>> keys;
  keys.reserve(points.size());
  const double inv = 1.0 / leaf_m;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    if (!p.allFinite()) continue;
    const std::int64_t x = static_cast<std::int64_t>(std::floor(p.x() * inv)) + (1 << 20);
    const std::int64_t y = static_cast<std::int64_t>(std::floor(p.y() * inv)) + (1 << 20);
    const std::int64_t z = static_cast<std::int64_t>(std::floor(p.z() * inv)) + (1 << 20);
    keys.push_back({(x << 42) | (y << 21) | z, i});
  }
  std::sort(keys.begin(), keys.end());
  std::vector<Eigen::Vector3f> out;
  for (std::size_t i = 0; i < keys.size();) {
    std::size_t j = i;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    while (j < keys.size() && keys[j].first == keys[i].first) sum += points[keys[j++].second].cast<double>();
    out.push_back((sum / static_cast<double>(j - i)).cast<float>());
    i = j;
  }
  return out;
}

}  // namespace radiomap::reloc
