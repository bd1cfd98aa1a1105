#pragma once
/// @file octomap_file.hpp
/// A strict check of an OctoMap binary file (.bt) before OctoMap's own reader sees it (issue 15). OcTree::readBinary
/// trusts the file: a node byte that claims children below the tree's depth, or a stream that ends early, makes it
/// recurse or allocate without bound. check_octomap_file() walks the same bit stream first:
/// - the first line is "# Octomap OcTree binary file"; then '#' comments and the keys `id` (OcTree), `size`
///   (integer), `res` (a resolution in [1e-4, 1e4] m), then the line `data`;
/// - the data: per inner node two bytes of 2-bit child codes (00 none, 01 occupied leaf, 10 free leaf, 11 inner
///   node, depth first in child order), no inner node at the tree's depth 16, no inner node without children (only
///   the root may have none: a tree pruned to one leaf), the stream consumed exactly, and the number of nodes equal
///   to `size` (< 2^32).
#include <cstdint>
#include <string>

namespace radiomap::maps {

struct OctomapFileInfo {
  double resolution_m = 0.0;
  std::uint64_t nodes = 0;   ///< every node (inner and leaves), as OcTree::size() counts them
  std::uint64_t leaves = 0;  ///< as OcTree::getNumLeafNodes() counts them
};

/// Throws InputError naming the file and what is wrong.
OctomapFileInfo check_octomap_file(const std::string& path);

}  // namespace radiomap::maps
