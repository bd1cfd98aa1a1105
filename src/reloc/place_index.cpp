// Method.md (A) 3: k-d tree over the map's q vectors (nanoflann, exact search).
#include "radiomap/reloc/place_index.hpp"

#include <algorithm>
#include <nanoflann.hpp>

namespace radiomap::reloc {
namespace {

struct QAdaptor {
  const std::vector<DescriptorVector>* q = nullptr;
  std::size_t kdtree_get_point_count() const { return q->size(); }
  float kdtree_get_pt(std::size_t i, std::size_t d) const { return (*q)[i][static_cast<Eigen::Index>(d)]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const {
    return false;
  }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, QAdaptor>, QAdaptor,
                                                 kDescriptorDim, std::size_t>;

bool by_distance_then_index(const PlaceMatch& a, const PlaceMatch& b) {
  return a.distance < b.distance || (a.distance == b.distance && a.index < b.index);
}

}  // namespace

struct PlaceIndex::Impl {
  std::vector<DescriptorVector> q;
  QAdaptor adaptor;
  std::unique_ptr<Tree> tree;
};

PlaceIndex::PlaceIndex(std::vector<DescriptorVector> q, const Config& cfg) : impl_(std::make_unique<Impl>()) {
  impl_->q = std::move(q);
  impl_->adaptor.q = &impl_->q;
  if (!impl_->q.empty()) {
    impl_->tree = std::make_unique<Tree>(
        kDescriptorDim, impl_->adaptor,
        nanoflann::KDTreeSingleIndexAdaptorParams(static_cast<std::size_t>(std::max(1, cfg.leaf_size))));
    impl_->tree->buildIndex();
  }
}
PlaceIndex::~PlaceIndex() = default;
PlaceIndex::PlaceIndex(PlaceIndex&&) noexcept = default;
PlaceIndex& PlaceIndex::operator=(PlaceIndex&&) noexcept = default;

std::size_t PlaceIndex::size() const { return impl_->q.size(); }

std::vector<PlaceMatch> PlaceIndex::knn(const DescriptorVector& q, std::size_t k) const {
  k = std::min(k, impl_->q.size());
  std::vector<PlaceMatch> out;
  if (k == 0) return out;
  // Ask for one more so that a tie at the k-th distance can be resolved by index.
  const std::size_t kk = std::min(k + 1, impl_->q.size());
  std::vector<std::size_t> idx(kk);
  std::vector<float> d2(kk);
  nanoflann::KNNResultSet<float, std::size_t> rs(kk);
  rs.init(idx.data(), d2.data());
  impl_->tree->findNeighbors(rs, q.data(), nanoflann::SearchParams());
  const std::size_t n = rs.size();
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i) out.push_back({idx[i], (impl_->q[idx[i]] - q).norm()});
  std::sort(out.begin(), out.end(), by_distance_then_index);
  out.resize(std::min(out.size(), k));
  return out;
}

std::vector<PlaceMatch> brute_force_knn(const std::vector<DescriptorVector>& map_q, const DescriptorVector& q,
                                        std::size_t k) {
  std::vector<PlaceMatch> all;
  all.reserve(map_q.size());
  for (std::size_t i = 0; i < map_q.size(); ++i) all.push_back({i, (map_q[i] - q).norm()});
  k = std::min(k, all.size());
  std::partial_sort(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(k), all.end(), by_distance_then_index);
  all.resize(k);
  return all;
}

}  // namespace radiomap::reloc
