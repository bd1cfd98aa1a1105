#include "radiomap/voxel.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "radiomap/error.hpp"
#include "radiomap/hash.hpp"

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

VoxelGrid::VoxelGrid(double leaf_m) : keyer_(leaf_m), slots_(std::size_t{1} << 12) {}

namespace {
inline std::size_t mix(std::uint64_t x) { return static_cast<std::size_t>(mix64(x)); }
}  // namespace

void VoxelGrid::grow() {
  std::vector<Slot> slots(2 * slots_.size());
  const std::size_t mask = slots.size() - 1;
  for (std::size_t i = 0; i < keys_.size(); ++i) {
    std::size_t s = mix(static_cast<std::uint64_t>(keys_[i])) & mask;
    while (slots[s].key != -1) s = (s + 1) & mask;
    slots[s] = {keys_[i], static_cast<std::uint32_t>(i)};
  }
  slots_.swap(slots);
}

std::uint32_t VoxelGrid::cell_index(std::int64_t key) {
  if (key == last_key_) return last_cell_;
  const std::size_t mask = slots_.size() - 1;
  std::size_t s = mix(static_cast<std::uint64_t>(key)) & mask;
  while (slots_[s].key != key && slots_[s].key != -1) s = (s + 1) & mask;
  last_key_ = key;
  if (slots_[s].key == key) return last_cell_ = slots_[s].cell;
  if (cells_.size() >= std::numeric_limits<std::uint32_t>::max())
    throw UsageError("voxel grid: more than 2^32 - 1 voxels");
  last_cell_ = static_cast<std::uint32_t>(cells_.size());
  slots_[s] = {key, last_cell_};
  cells_.emplace_back();
  keys_.push_back(key);
  if (2 * cells_.size() > slots_.size()) grow();
  return last_cell_;
}

void VoxelGrid::add(const Eigen::Vector3f& p) {
  Cell& c = cells_[cell_index(keyer_.key(p))];
  c.x += p.x();
  c.y += p.y();
  c.z += p.z();
  ++c.n;
}

void VoxelGrid::add(const std::vector<Eigen::Vector3f>& points) {
  // The keys first (a bad point: add() one by one, which adds the points before it and throws on it).
  const std::size_t n = points.size();
  batch_keys_.resize(n);
  const double leaf = keyer_.leaf();
  bool all_in_range = true;
  for (std::size_t i = 0; i < n; ++i) {
    std::int64_t ijk[3];
    for (int a = 0; a < 3; ++a) {
      const double k = std::floor(static_cast<double>(points[i][a]) / leaf);
      all_in_range &= k >= -VoxelKey::kHalf && k < VoxelKey::kHalf;
      ijk[a] = all_in_range ? static_cast<std::int64_t>(k) : 0;
    }
    batch_keys_[i] = VoxelKey::pack(ijk[0], ijk[1], ijk[2]);
  }
  if (!all_in_range) {
    for (const auto& p : points) add(p);
    return;
  }
  // Then the cells, looked up kAhead points before they are summed (their slots kAhead before that), so that
  // the memory of several lookups is in flight at once; the sums are still added point after point.
  constexpr std::size_t kAhead = 8;
  batch_cells_.resize(n);
  auto slot_of = [this](std::int64_t key) {
    return &slots_[mix(static_cast<std::uint64_t>(key)) & (slots_.size() - 1)];
  };
  for (std::size_t i = 0; i < std::min(n, 2 * kAhead); ++i) __builtin_prefetch(slot_of(batch_keys_[i]));
  for (std::size_t i = 0; i < std::min(n, kAhead); ++i) batch_cells_[i] = cell_index(batch_keys_[i]);
  for (std::size_t i = 0; i < n; ++i) {
    if (i + 2 * kAhead < n) __builtin_prefetch(slot_of(batch_keys_[i + 2 * kAhead]));
    if (i + kAhead < n) {
      batch_cells_[i + kAhead] = cell_index(batch_keys_[i + kAhead]);
      __builtin_prefetch(&cells_[batch_cells_[i + kAhead]]);
    }
    Cell& c = cells_[batch_cells_[i]];
    c.x += points[i].x();
    c.y += points[i].y();
    c.z += points[i].z();
    ++c.n;
  }
}

std::vector<Eigen::Vector3f> VoxelGrid::centroids(VoxelOrder order) const {
  std::vector<std::pair<std::int64_t, std::uint32_t>> sorted;
  sorted.reserve(cells_.size());
  for (std::size_t i = 0; i < cells_.size(); ++i) sorted.emplace_back(keys_[i], static_cast<std::uint32_t>(i));
  if (order == VoxelOrder::kXyz) {
    std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  } else {
    // (z, y, x) order: the key with its three 21-bit fields reversed sorts so (keys are unique).
    auto zyx = [](std::int64_t k) {
      constexpr std::int64_t m = (std::int64_t{1} << VoxelKey::kBits) - 1;
      const int b = VoxelKey::kBits;
      return ((k & m) << (2 * b)) | (((k >> b) & m) << b) | ((k >> (2 * b)) & m);
    };
    for (auto& e : sorted) e.first = zyx(e.first);
    std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  }
  std::vector<Eigen::Vector3f> out;
  out.reserve(sorted.size());
  for (const auto& [key, i] : sorted) {
    const Cell& c = cells_[i];
    out.emplace_back(static_cast<float>(c.x / c.n), static_cast<float>(c.y / c.n), static_cast<float>(c.z / c.n));
  }
  return out;
}

std::vector<Eigen::Vector3f> voxel_downsample(const std::vector<Eigen::Vector3f>& points, double leaf_m) {
  VoxelGrid grid(checked_leaf(leaf_m, "voxel_downsample"));
  for (const auto& p : points)
    if (p.allFinite()) grid.add(p);
  return grid.centroids(VoxelOrder::kXyz);
}

}  // namespace radiomap
