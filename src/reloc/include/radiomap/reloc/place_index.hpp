#pragma once
/// @file place_index.hpp
/// Method.md (A) 3: the k-d tree over the map's q vectors, queried for the top-k nearest (Euclidean in R^64).
#include <cstddef>
#include <memory>
#include <vector>

#include "radiomap/descriptor.hpp"

namespace radiomap::reloc {

/// One neighbour of a query q.
struct PlaceMatch {
  std::size_t index = 0;  ///< index of the map descriptor (= keyframe index in a store)
  float distance = 0.0f;  ///< Euclidean distance ||q_map - q_query|| [-]
};

/// A k-d tree (nanoflann) over a fixed set of q vectors. Immutable after construction; knn() is thread-safe.
/// Results are sorted by increasing distance, ties broken by increasing index (deterministic).
class PlaceIndex {
 public:
  struct Config {
    int leaf_size = 16;  ///< max points per k-d tree leaf [-]
  };
  explicit PlaceIndex(std::vector<DescriptorVector> q, const Config& cfg);
  explicit PlaceIndex(std::vector<DescriptorVector> q) : PlaceIndex(std::move(q), Config{}) {}
  ~PlaceIndex();
  PlaceIndex(PlaceIndex&&) noexcept;
  PlaceIndex& operator=(PlaceIndex&&) noexcept;

  std::size_t size() const;
  /// The min(k, size()) nearest map descriptors. Empty when the index is empty or k == 0.
  std::vector<PlaceMatch> knn(const DescriptorVector& q, std::size_t k) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The reference: exhaustive search with the same ordering rule (used by the tests and for tiny maps).
std::vector<PlaceMatch> brute_force_knn(const std::vector<DescriptorVector>& map_q, const DescriptorVector& q,
                                        std::size_t k);

}  // namespace radiomap::reloc
