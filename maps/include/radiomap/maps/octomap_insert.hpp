#pragma once
/// @file octomap_insert.hpp
/// One scan into an OctoMap with OctoMap's own update, the ray casting spread over threads.
///
/// ScanInserter::insert(tree, points, origin, max_range_m) followed, after the last scan, by finish(tree) leaves
/// `tree` exactly as
///
///     for each scan: tree.insertPointCloud(cloud, origin, max_range_m, /*lazy_eval=*/false, /*discretize=*/true)
///     tree.prune()
///
/// leaves it (every leaf's log-odds, the structure, the bytes of writeBinary). Per scan OctoMap keeps one end point
/// per cell (the cell's centre); every cell crossed by a ray from the origin to such a point (its end cell excluded;
/// rays longer than max_range_m are cut there and have no end cell) is "free", every end cell of a ray within
/// max_range_m "occupied"; a cell both ways is occupied; each of these cells is then updated once. Every cell
/// being updated once per scan, a leaf's value does not depend on the order of the updates, nor on when inner
/// nodes are refreshed or pruned (a pruned node holds its children's common value). So here the end points, the
/// ray casting and the de-duplication run on several threads (cells split between them by key) while the calling
/// thread alone updates the tree's leaves (lazily: inner nodes are refreshed once, by finish()). The result is the
/// same for every thread count.
///
/// The OctoMap type is only declared here: callers that build trees include <octomap/OcTree.h> themselves.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

namespace octomap {
class OcTree;
}

namespace radiomap::maps {

class ScanInserter {
 public:
  /// `threads` ray-casting threads (>= 1; 0 = the machine's hardware threads).
  explicit ScanInserter(int threads = 0);
  ~ScanInserter();
  ScanInserter(const ScanInserter&) = delete;
  ScanInserter& operator=(const ScanInserter&) = delete;

  /// Inserts `points_map` (map frame, [m]) seen from `origin_map` into `tree`; max_range_m < 0: no limit.
  /// The tree's inner nodes are stale until finish(). = cells() then apply() (or, for a tree with a bounding box
  /// set, OctoMap's own insertPointCloud).
  void insert(octomap::OcTree& tree, const std::vector<Eigen::Vector3f>& points_map, const Eigen::Vector3d& origin_map,
              double max_range_m);

  /// The cells one scan updates, each once, as 48-bit packed keys (16 bits per axis, x lowest): the free ones,
  /// then the occupied ones. Reads only `tree`'s resolution (no node; no bounding box): `tree` may be an empty tree
  /// of the same resolution while another thread updates the real one. Not thread-safe per ScanInserter.
  struct Cells {
    std::vector<std::uint64_t> free, occupied;
  };
  void cells(const octomap::OcTree& tree, const std::vector<Eigen::Vector3f>& points_map,
             const Eigen::Vector3d& origin_map, double max_range_m, Cells& out);
  /// Updates `tree`'s leaves by `cells` (as insert() does, lazily); scans applied in the order they were seen.
  static void apply(octomap::OcTree& tree, const Cells& cells);
  /// After the last insert(): refreshes the inner nodes (updateInnerOccupancy) and prunes the tree.
  static void finish(octomap::OcTree& tree);

  int threads() const { return threads_; }

  struct Shards;

 private:
  int threads_;
  std::unique_ptr<Shards> shards_;
  Cells scratch_;
};

}  // namespace radiomap::maps
