#include "radiomap/voxel.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>

#include "radiomap/error.hpp"

namespace radiomap {
namespace {

double checked_leaf(double leaf_m, const char* who) {
  if (!(leaf_m > 0) || !std::isfinite(leaf_m))
    throw UsageError(std::string(who) + ": leaf must be > 0 m and finite (got " + std::to_string(leaf_m) + ")");
  return leaf_m;
}

}  // namespace

VoxelKeyer::VoxelKeyer(double leaf_m) : leaf_(checked_leaf(leaf_m, "voxel grid")) {}

std::int64_t VoxelKeyer::key(const Eigen::Vector3f& p) const {
  std::array<std::int64_t, 3> ijk{};
  for (int a = 0; a < 3; ++a) {
    const double k = std::floor(static_cast<double>(p[a]) / leaf_);
    if (!(k >= -VoxelKey::kHalf && k < VoxelKey::kHalf))
      throw UsageError("voxel grid: point (" + std::to_string(p.x()) + ", " + std::to_string(p.y()) + ", " +
                       std::to_string(p.z()) + ") is not finite or outside the key range at leaf " +
                       std::to_string(leaf_) + " m");
    ijk[a] = static_cast<std::int64_t>(k);
  }
  return VoxelKey::pack(ijk[0], ijk[1], ijk[2]);
}

VoxelGrid::VoxelGrid(double leaf_m) : keyer_(leaf_m) {}

void VoxelGrid::add(const Eigen::Vector3f& p) {
  Cell& c = cells_[keyer_.key(p)];
  c.x += p.x();
  c.y += p.y();
  c.z += p.z();
  ++c.n;
}

std::vector<Eigen::Vector3f> VoxelGrid::centroids(VoxelOrder order) const {
  std::vector<std::pair<std::int64_t, const Cell*>> sorted;
  sorted.reserve(cells_.size());
  for (const auto& kv : cells_) sorted.emplace_back(kv.first, &kv.second);
  if (order == VoxelOrder::kXyz) {
    std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  } else {
    std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) {
      const auto ka = VoxelKey::unpack(a.first), kb = VoxelKey::unpack(b.first);
      return std::tie(ka[2], ka[1], ka[0]) < std::tie(kb[2], kb[1], kb[0]);
    });
  }
  std::vector<Eigen::Vector3f> out;
  out.reserve(sorted.size());
  for (const auto& [key, c] : sorted)
    out.emplace_back(static_cast<float>(c->x / c->n), static_cast<float>(c->y / c->n), static_cast<float>(c->z / c->n));
  return out;
}

std::vector<Eigen::Vector3f> voxel_downsample(const std::vector<Eigen::Vector3f>& points, double leaf_m) {
  VoxelGrid grid(checked_leaf(leaf_m, "voxel_downsample"));
  for (const auto& p : points)
    if (p.allFinite()) grid.add(p);
  return grid.centroids(VoxelOrder::kXyz);
}

}  // namespace radiomap
