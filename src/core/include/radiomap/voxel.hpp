#pragma once
/// @file voxel.hpp
/// Integer voxel keys and voxel-grid downsampling: the one implementation, used by the map builder (the store's
/// map cloud), registration (query scan and map crop) and the scan matcher's map filter.
///
/// Why not pcl::VoxelGrid: it indexes voxels with int32 over the cloud's bounding box and, when
/// (extent / leaf)^3 overflows, prints a warning and returns its input unchanged. Here a voxel is keyed by its
/// integer coordinates floor(p / leaf), 21 bits per axis (about +-1e6 voxels from the origin, i.e. +-100 km at
/// 0.1 m); a leaf <= 0 or not finite, a non-finite point or one outside the key range is a UsageError, never a
/// silent pass-through.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

namespace radiomap {

/// Packing of integer voxel coordinates (ix, iy, iz), each in [-2^20, 2^20), into one key: offset binary, x in
/// the high bits, z in the low ones. Keys sort by (x, y, z); the voxels of one column have consecutive keys; the
/// neighbour (dx, dy, dz) of an in-range voxel has key + dx * kStepX + dy * kStepY + dz * kStepZ.
struct VoxelKey {
  static constexpr int kBits = 21;
  static constexpr std::int64_t kHalf = std::int64_t{1} << (kBits - 1);  ///< coordinates lie in [-kHalf, kHalf)
  static constexpr std::int64_t kStepX = std::int64_t{1} << (2 * kBits);
  static constexpr std::int64_t kStepY = std::int64_t{1} << kBits;
  static constexpr std::int64_t kStepZ = 1;

  static constexpr bool in_range(std::int64_t i) { return i >= -kHalf && i < kHalf; }
  /// The key of (ix, iy, iz); the caller keeps them in range (in_range()).
  static constexpr std::int64_t pack(std::int64_t ix, std::int64_t iy, std::int64_t iz) {
    return ((ix + kHalf) << (2 * kBits)) | ((iy + kHalf) << kBits) | (iz + kHalf);
  }
  /// (ix, iy, iz) of a key made by pack().
  static constexpr std::array<std::int64_t, 3> unpack(std::int64_t key) {
    constexpr std::int64_t mask = (std::int64_t{1} << kBits) - 1;
    return {(key >> (2 * kBits)) - kHalf, ((key >> kBits) & mask) - kHalf, (key & mask) - kHalf};
  }
};

/// The voxel of side leaf_m that holds a point.
class VoxelKeyer {
 public:
  /// Throws UsageError unless leaf_m > 0 and finite.
  explicit VoxelKeyer(double leaf_m);
  double leaf() const { return leaf_; }
  /// The key of the voxel floor(p / leaf) (computed in double). Throws UsageError naming the point when it is not
  /// finite or outside the key range.
  std::int64_t key(const Eigen::Vector3f& p) const;

 private:
  double leaf_;
};

/// Order of the centroids a VoxelGrid returns.
enum class VoxelOrder {
  kXyz,  ///< by key: x, then y, then z (voxel_downsample(), registration)
  kZyx,  ///< z, then y, then x (the order the store's map_cloud.pcd has always been written in)
};

/// Accumulating voxel grid: add points one by one (scan after scan), then one centroid per occupied voxel. Memory
/// grows with the voxels, not the points. Not thread-safe (one writer).
///
/// The cells live in an open-addressing table (linear probing, at most half full) of key -> cell index, the cells
/// in a vector; the last cell looked up is remembered, so a scan's runs of neighbouring points in one voxel cost
/// one key computation each; add(points) looks cells up a few points ahead of summing them (prefetched). A voxel's sums
/// are added in the order its points came, whatever the table does, so the centroids are the same bytes as summing each
/// voxel's points in order (tests/core/test_voxel.cpp).
class VoxelGrid {
 public:
  /// Throws UsageError unless leaf_m > 0 and finite.
  explicit VoxelGrid(double leaf_m);
  /// Adds a point [m]. Throws UsageError when it is not finite or outside the key range (nothing added).
  void add(const Eigen::Vector3f& p);
  /// add() of each point in order; on a bad point the ones before it are added, then UsageError.
  void add(const std::vector<Eigen::Vector3f>& points);
  std::size_t voxels() const { return cells_.size(); }
  /// The centroid (mean in double, returned as float) of each occupied voxel, in the given order: the same bytes
  /// for the same inserted sequence.
  std::vector<Eigen::Vector3f> centroids(VoxelOrder order = VoxelOrder::kXyz) const;

 private:
  struct Cell {
    double x = 0, y = 0, z = 0;
    std::uint32_t n = 0;
  };
  struct Slot {
    std::int64_t key = -1;  ///< -1: empty (pack() keys are >= 0)
    std::uint32_t cell = 0;
  };
  std::uint32_t cell_index(std::int64_t key);  ///< the voxel's cell, created when new
  void grow();
  VoxelKeyer keyer_;
  std::vector<Slot> slots_;         ///< size a power of two
  std::vector<Cell> cells_;         ///< in the order their voxels were first seen
  std::vector<std::int64_t> keys_;  ///< keys_[i]: cells_[i]'s key
  std::int64_t last_key_ = -1;      ///< the last key looked up, and its cell
  std::uint32_t last_cell_ = 0;
  std::vector<std::int64_t> batch_keys_;  ///< add(points)'s scratch
  std::vector<std::uint32_t> batch_cells_;
};

/// One centroid per occupied voxel of side leaf_m, sorted by key (x, y, z). Non-finite points are skipped.
/// Throws UsageError when leaf_m is not > 0 and finite (no downsampling is the caller's explicit choice, not a
/// leaf of 0) or a point is outside the key range.
std::vector<Eigen::Vector3f> voxel_downsample(const std::vector<Eigen::Vector3f>& points, double leaf_m);

}  // namespace radiomap
