// One scan into an OctoMap: OctoMap's insertPointCloud update, its ray casting on several threads (the contract is
// in octomap_insert.hpp).
#include "radiomap/maps/octomap_insert.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <thread>

#include "radiomap/hash.hpp"

namespace radiomap::maps {
namespace {

// A key as 48 bits (16 per axis); never equal to kEmpty.
inline std::uint64_t pack(const octomap::OcTreeKey& k) {
  return static_cast<std::uint64_t>(k[0]) | (static_cast<std::uint64_t>(k[1]) << 16) |
         (static_cast<std::uint64_t>(k[2]) << 32);
}
inline octomap::OcTreeKey unpack(std::uint64_t v) {
  return octomap::OcTreeKey(static_cast<octomap::key_type>(v & 0xffff),
                            static_cast<octomap::key_type>((v >> 16) & 0xffff),
                            static_cast<octomap::key_type>((v >> 32) & 0xffff));
}
constexpr std::uint64_t kEmpty = ~std::uint64_t{0};

inline std::uint64_t mix(std::uint64_t x) { return mix64(x); }

// An open-addressing set of packed keys (linear probing) that remembers its keys in insertion order; reused from
// scan to scan (clear() resets only the slots it used).
class FlatKeySet {
 public:
  FlatKeySet() : slots_(std::size_t{1} << 16, kEmpty) {}
  void clear() {
    for (const std::uint32_t s : used_) slots_[s] = kEmpty;
    used_.clear();
    keys_.clear();
  }
  bool contains(std::uint64_t k) const {
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t s = mix(k) & mask;; s = (s + 1) & mask) {
      if (slots_[s] == k) return true;
      if (slots_[s] == kEmpty) return false;
    }
  }
  void insert(std::uint64_t k) {
    if (2 * (keys_.size() + 1) > slots_.size()) grow();
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t s = mix(k) & mask;; s = (s + 1) & mask) {
      if (slots_[s] == k) return;
      if (slots_[s] == kEmpty) {
        slots_[s] = k;
        used_.push_back(static_cast<std::uint32_t>(s));
        keys_.push_back(k);
        return;
      }
    }
  }
  const std::vector<std::uint64_t>& keys() const { return keys_; }

 private:
  void grow() {
    std::vector<std::uint64_t> keys;
    keys.swap(keys_);
    clear();
    slots_.assign(2 * slots_.size(), kEmpty);
    for (const std::uint64_t k : keys) insert(k);
  }
  std::vector<std::uint64_t> slots_;
  std::vector<std::uint32_t> used_;
  std::vector<std::uint64_t> keys_;
};

// Runs fn(0) ... fn(n - 1), fn(0) on the calling thread and the others on their own threads.
template <class Fn>
void run_on_threads(int n, Fn&& fn) {
  std::vector<std::thread> helpers;
  helpers.reserve(static_cast<std::size_t>(n - 1));
  for (int t = 1; t < n; ++t) helpers.emplace_back([&fn, t] { fn(t); });
  fn(0);
  for (auto& h : helpers) h.join();
}

// = tree.updateNode(key, occupied, /*lazy_eval=*/true) in one descent: OctoMap's first searches the leaf (the early
// abort when it is clamped already) and then descends again (updateNodeRecurs); here the same checks and the same
// node creation / expansion, on the way down once.
void update_leaf(octomap::OcTree& tree, const octomap::OcTreeKey& key, bool occupied) {
  octomap::OcTreeNode* node = tree.getRoot();
  if (!node || tree.isChangeDetectionEnabled()) {  // OctoMap's own: it creates the root / records changes
    tree.updateNode(key, occupied, true);
    return;
  }
  const float update = occupied ? tree.getProbHitLog() : tree.getProbMissLog();
  auto clamped = [&](const octomap::OcTreeNode* n) {
    return (update >= 0 && n->getLogOdds() >= tree.getClampingThresMaxLog()) ||
           (update <= 0 && n->getLogOdds() <= tree.getClampingThresMinLog());
  };
  const int depth = static_cast<int>(tree.getTreeDepth());
  int d = 0;
  for (; d < depth; ++d) {  // down the nodes that exist (search())
    const unsigned pos = octomap::computeChildIdx(key, depth - 1 - d);
    if (!tree.nodeChildExists(node, pos)) break;
    node = tree.getNodeChild(node, pos);
  }
  if (d == depth) {  // the leaf exists
    if (!clamped(node)) tree.updateNodeLogOdds(node, update);
    return;
  }
  if (!tree.nodeHasChildren(node) && clamped(node)) return;  // a pruned leaf search() returns, clamped already
  bool just_created = false;                                 // updateNodeRecurs' node_just_created of `node`
  for (; d < depth; ++d) {
    const unsigned pos = octomap::computeChildIdx(key, depth - 1 - d);
    bool created = false;
    if (!tree.nodeChildExists(node, pos)) {
      if (!tree.nodeHasChildren(node) && !just_created) {
        tree.expandNode(node);  // a pruned node
      } else {
        tree.createNodeChild(node, pos);
        created = true;
      }
    }
    just_created = created;
    node = tree.getNodeChild(node, pos);
  }
  tree.updateNodeLogOdds(node, update);
}

}  // namespace

struct ScanInserter::Shards {
  // *_cast[t][s]: the keys thread t produced that belong to shard s (end points, free cells, occupied cells)
  std::vector<std::vector<std::vector<std::uint64_t>>> end_cast, free_cast, occupied_cast;
  std::vector<FlatKeySet> end_set, free_set, occupied_set;  // per shard: the scan's cells, de-duplicated
  std::vector<std::uint64_t> ends;                          // every shard's end points, one after the other
};

ScanInserter::ScanInserter(int threads)
    : threads_(threads > 0 ? threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()))),
      shards_(std::make_unique<Shards>()) {
  const auto n = static_cast<std::size_t>(threads_);
  for (auto* cast : {&shards_->end_cast, &shards_->free_cast, &shards_->occupied_cast})
    cast->assign(n, std::vector<std::vector<std::uint64_t>>(n));
  shards_->end_set.resize(n);
  shards_->free_set.resize(n);
  shards_->occupied_set.resize(n);
}

ScanInserter::~ScanInserter() = default;

void ScanInserter::cells(const octomap::OcTree& tree, const std::vector<Eigen::Vector3f>& points_map,
                         const Eigen::Vector3d& origin_map, double max_range_m, Cells& out) {
  const octomap::point3d origin(static_cast<float>(origin_map.x()), static_cast<float>(origin_map.y()),
                                static_cast<float>(origin_map.z()));
  Shards& sh = *shards_;
  const int n = threads_;
  const auto un = static_cast<std::size_t>(n);
  auto shard_of = [n](std::uint64_t k) { return static_cast<std::size_t>((mix(k) >> 40) % static_cast<unsigned>(n)); };
  auto range = [un](std::size_t count, int t) {
    const auto ut = static_cast<std::size_t>(t);
    return std::make_pair(count * ut / un, count * (ut + 1) / un);
  };
  auto dedup = [&](std::vector<std::vector<std::vector<std::uint64_t>>>& cast, std::vector<FlatKeySet>& sets, int s,
                   const FlatKeySet* exclude) {
    FlatKeySet& set = sets[static_cast<std::size_t>(s)];
    set.clear();
    for (std::size_t t = 0; t < un; ++t)
      for (const std::uint64_t k : cast[t][static_cast<std::size_t>(s)])
        if (!exclude || !exclude->contains(k)) set.insert(k);
  };

  // 1. computeDiscreteUpdate: one end point per cell (OctoMap's unchecked coordToKey, then the cell's centre).
  run_on_threads(n, [&](int t) {
    auto& ec = sh.end_cast[static_cast<std::size_t>(t)];
    for (auto& v : ec) v.clear();
    const auto [lo, hi] = range(points_map.size(), t);
    for (std::size_t i = lo; i < hi; ++i) {
      const std::uint64_t k =
          pack(tree.coordToKey(octomap::point3d(points_map[i].x(), points_map[i].y(), points_map[i].z())));
      ec[shard_of(k)].push_back(k);
    }
  });
  run_on_threads(n, [&](int s) { dedup(sh.end_cast, sh.end_set, s, nullptr); });
  sh.ends.clear();
  for (const FlatKeySet& set : sh.end_set) sh.ends.insert(sh.ends.end(), set.keys().begin(), set.keys().end());

  // 2. computeUpdate's loop body on those end points, split in n contiguous ranges (OcTreeBaseImpl's own rays).
  run_on_threads(n, [&](int t) {
    auto& fc = sh.free_cast[static_cast<std::size_t>(t)];
    auto& oc = sh.occupied_cast[static_cast<std::size_t>(t)];
    for (auto& v : fc) v.clear();
    for (auto& v : oc) v.clear();
    octomap::KeyRay ray;
    const auto [lo, hi] = range(sh.ends.size(), t);
    for (std::size_t i = lo; i < hi; ++i) {
      const octomap::point3d p = tree.keyToCoord(unpack(sh.ends[i]));
      if ((max_range_m < 0.0) || ((p - origin).norm() <= max_range_m)) {
        if (tree.computeRayKeys(origin, p, ray))
          for (const auto& key : ray) {
            const std::uint64_t k = pack(key);
            fc[shard_of(k)].push_back(k);
          }
        octomap::OcTreeKey key;
        if (tree.coordToKeyChecked(p, key)) {
          const std::uint64_t k = pack(key);
          oc[shard_of(k)].push_back(k);
        }
      } else {
        const octomap::point3d direction = (p - origin).normalized();
        const octomap::point3d new_end = origin + direction * static_cast<float>(max_range_m);
        if (tree.computeRayKeys(origin, new_end, ray))
          for (const auto& key : ray) {
            const std::uint64_t k = pack(key);
            fc[shard_of(k)].push_back(k);
          }
      }
    }
  });

  // 3. De-duplication per shard; a cell both free and occupied is occupied.
  run_on_threads(n, [&](int s) {
    dedup(sh.occupied_cast, sh.occupied_set, s, nullptr);
    dedup(sh.free_cast, sh.free_set, s, &sh.occupied_set[static_cast<std::size_t>(s)]);
  });

  // 4. The cells, shard after shard.
  out.free.clear();
  out.occupied.clear();
  for (const FlatKeySet& set : sh.free_set) out.free.insert(out.free.end(), set.keys().begin(), set.keys().end());
  for (const FlatKeySet& set : sh.occupied_set)
    out.occupied.insert(out.occupied.end(), set.keys().begin(), set.keys().end());
}

void ScanInserter::insert(octomap::OcTree& tree, const std::vector<Eigen::Vector3f>& points_map,
                          const Eigen::Vector3d& origin_map, double max_range_m) {
  if (tree.bbxSet()) {  // OctoMap's bounding-box variant: not reproduced here, OctoMap does it
    octomap::Pointcloud pc;
    pc.reserve(points_map.size());
    for (const auto& p : points_map) pc.push_back(p.x(), p.y(), p.z());
    const octomap::point3d origin(static_cast<float>(origin_map.x()), static_cast<float>(origin_map.y()),
                                  static_cast<float>(origin_map.z()));
    tree.insertPointCloud(pc, origin, max_range_m, true, true);
    return;
  }
  cells(tree, points_map, origin_map, max_range_m, scratch_);
  apply(tree, scratch_);
}

void ScanInserter::apply(octomap::OcTree& tree, const Cells& cells) {
  // Each cell once (the order does not matter, see the header; this one is fixed).
  for (const std::uint64_t k : cells.free) update_leaf(tree, unpack(k), false);
  for (const std::uint64_t k : cells.occupied) update_leaf(tree, unpack(k), true);
}

void ScanInserter::finish(octomap::OcTree& tree) {
  tree.updateInnerOccupancy();
  tree.prune();
}

}  // namespace radiomap::maps
