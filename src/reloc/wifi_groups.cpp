// Virtual APs of one radio (wifi_groups.hpp): links between BSSIDs that differ in the lowest 4 bits, share the
// channel and agree in RSSI wherever both were heard; groups = connected components.
#include "radiomap/reloc/wifi_groups.hpp"

#include <algorithm>
#include <cstdlib>
#include <map>
#include <numeric>
#include <set>

#include "radiomap/error.hpp"

namespace radiomap::reloc {

ApGrouping::ApGrouping(const std::vector<Fingerprint>& fingerprints, const ApGroupingConfig& cfg) {
  if (!(cfg.max_rssi_diff_db >= 0)) throw UsageError("ApGroupingConfig::max_rssi_diff_db must be >= 0");
  if (!(cfg.min_agree_fraction >= 0 && cfg.min_agree_fraction <= 1))
    throw UsageError("ApGroupingConfig::min_agree_fraction must be in [0, 1]");
  if (cfg.min_scans < 1) throw UsageError("ApGroupingConfig::min_scans must be >= 1");
  std::set<Mac> seen;
  for (const auto& f : fingerprints)
    for (const auto& r : f.readings) seen.insert(r.mac);
  result_.bssids_seen = seen.size();
  if (!cfg.enabled) return;

  struct Counts {
    int both = 0, agree = 0;
  };
  std::map<std::pair<Mac, Mac>, Counts> pairs;  // ordered: the result does not depend on hashing
  std::vector<const ApReading*> r;
  for (const auto& f : fingerprints) {
    r.clear();
    for (const auto& a : f.readings) r.push_back(&a);
    std::sort(r.begin(), r.end(), [](const ApReading* a, const ApReading* b) { return a->mac < b->mac; });
    for (std::size_t i = 0; i < r.size(); ++i)
      for (std::size_t j = i + 1; j < r.size() && (r[j]->mac >> 4) == (r[i]->mac >> 4); ++j) {
        if (r[i]->mac == r[j]->mac || r[i]->channel != r[j]->channel) continue;
        Counts& c = pairs[{r[i]->mac, r[j]->mac}];
        ++c.both;
        if (std::abs(r[i]->rssi_dbm - r[j]->rssi_dbm) <= cfg.max_rssi_diff_db) ++c.agree;
      }
  }

  // Union-find over the linked BSSIDs; the root of a component is its smallest MAC.
  std::vector<Mac> nodes;
  for (const auto& [p, c] : pairs) {
    nodes.push_back(p.first);
    nodes.push_back(p.second);
  }
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  std::vector<std::size_t> parent(nodes.size());
  std::iota(parent.begin(), parent.end(), std::size_t{0});
  auto id = [&](Mac m) {
    return static_cast<std::size_t>(std::lower_bound(nodes.begin(), nodes.end(), m) - nodes.begin());
  };
  auto find = [&](std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const auto& [p, c] : pairs) {
    if (c.both < cfg.min_scans || c.agree < cfg.min_agree_fraction * c.both) continue;
    const std::size_t a = find(id(p.first)), b = find(id(p.second));
    if (a != b) parent[std::max(a, b)] = std::min(a, b);  // nodes are sorted: the smaller index is the smaller MAC
  }
  std::map<std::size_t, std::size_t> sizes;
  for (std::size_t i = 0; i < nodes.size(); ++i) ++sizes[find(i)];
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const std::size_t root = find(i);
    if (sizes[root] < 2) continue;
    ++result_.bssids_grouped;
    if (root != i) mapping_.emplace_back(nodes[i], nodes[root]);
  }
  for (const auto& [root, n] : sizes)
    if (n >= 2) ++result_.groups;
}

Mac ApGrouping::representative(Mac mac) const {
  const auto it = std::lower_bound(mapping_.begin(), mapping_.end(), mac,
                                   [](const std::pair<Mac, Mac>& e, Mac m) { return e.first < m; });
  return (it != mapping_.end() && it->first == mac) ? it->second : mac;
}

}  // namespace radiomap::reloc
