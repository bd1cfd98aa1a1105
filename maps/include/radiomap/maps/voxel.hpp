#pragma once
/// @file voxel.hpp
/// Voxel-grid downsampling by hashing integer voxel keys (one centroid per occupied voxel).
///
/// Why not pcl::VoxelGrid: it indexes voxels with int32 over the cloud's bounding box and, when
/// (extent / leaf)^3 overflows, prints a warning and returns its input unchanged. This grid keys voxels by
/// 21-bit signed integers per axis (about +-1e6 voxels from the origin, i.e. +-100 km at 0.1 m) and throws
/// UsageError for a point outside that range instead of falling back. Not thread-safe (one writer).
#include <Eigen/Core>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace radiomap::maps {

class VoxelGrid {
 public:
  /// Throws UsageError unless leaf_m > 0 and finite.
  explicit VoxelGrid(double leaf_m);
  /// Adds a point [m]. Throws UsageError when it is outside the key range.
  void add(const Eigen::Vector3f& p);
  std::size_t voxels() const { return cells_.size(); }
  /// Centroids (float), sorted by voxel key (z, then y, then x): the same for the same inserted sequence.
  std::vector<Eigen::Vector3f> centroids() const;

 private:
  struct Cell {
    double x = 0, y = 0, z = 0;
    std::uint32_t n = 0;
  };
  double leaf_;
  std::unordered_map<std::uint64_t, Cell> cells_;
};

}  // namespace radiomap::maps
