#include "radiomap/maps/voxel.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "radiomap/error.hpp"

namespace radiomap::maps {
namespace {
constexpr std::int64_t kHalf = 1 << 20;  // 21 bits per axis, offset binary
}

VoxelGrid::VoxelGrid(double leaf_m) {
  if (!(leaf_m > 0) || !std::isfinite(leaf_m))
    throw UsageError("VoxelGrid: leaf must be > 0 m (got " + std::to_string(leaf_m) + ")");
  leaf_ = leaf_m;
}

void VoxelGrid::add(const Eigen::Vector3f& p) {
  std::uint64_t key = 0;
  for (int a = 2; a >= 0; --a) {
    const double k = std::floor(static_cast<double>(p[a]) / leaf_);
    if (!(k >= -kHalf && k < kHalf))
      throw UsageError("VoxelGrid: point (" + std::to_string(p.x()) + ", " + std::to_string(p.y()) + ", " +
                       std::to_string(p.z()) + ") is outside the grid's key range");
    key = (key << 21) | static_cast<std::uint64_t>(static_cast<std::int64_t>(k) + kHalf);
  }
  Cell& c = cells_[key];
  c.x += p.x();
  c.y += p.y();
  c.z += p.z();
  ++c.n;
}

std::vector<Eigen::Vector3f> VoxelGrid::centroids() const {
  std::vector<std::pair<std::uint64_t, const Cell*>> sorted;
  sorted.reserve(cells_.size());
  for (const auto& kv : cells_) sorted.emplace_back(kv.first, &kv.second);
  std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<Eigen::Vector3f> out;
  out.reserve(sorted.size());
  for (const auto& [key, c] : sorted)
    out.emplace_back(static_cast<float>(c->x / c->n), static_cast<float>(c->y / c->n), static_cast<float>(c->z / c->n));
  return out;
}

}  // namespace radiomap::maps
