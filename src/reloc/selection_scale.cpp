// The selection's scale: the agreement radius of one query from its Wi-Fi candidates' spread, and the weak-signal
// test's AP count from the map's own fingerprints (docs/evaluation.md, "Scale-aware selection").
#include <algorithm>
#include <cmath>
#include <map>

#include "radiomap/reloc/selection.hpp"

namespace radiomap::reloc {

double wifi_spread_m(const std::vector<PlaceCandidate>& wifi, std::size_t k) {
  const std::size_t n = std::min(k, wifi.size());
  if (n < 2) return 0.0;
  std::vector<double> d;
  for (std::size_t i = 1; i < n; ++i) d.push_back((wifi[i].position_map - wifi[0].position_map).norm());
  std::sort(d.begin(), d.end());
  const std::size_t m = d.size();
  return m % 2 == 1 ? d[m / 2] : 0.5 * (d[m / 2 - 1] + d[m / 2]);
}

double agree_radius_for(const std::vector<PlaceCandidate>& wifi, const SelectionConfig& cfg) {
  if (cfg.agree_radius_m > 0) return cfg.agree_radius_m;
  const double r = cfg.agree_spread_factor * wifi_spread_m(wifi, cfg.agree_spread_k);
  return std::clamp(r, cfg.agree_radius_min_m, std::max(cfg.agree_radius_min_m, cfg.agree_radius_max_m));
}

WifiWeakConfig weak_test_for_map(const WifiWeakConfig& cfg, const std::vector<Fingerprint>& fingerprints) {
  WifiWeakConfig out = cfg;
  std::vector<int> counts;
  counts.reserve(fingerprints.size());
  for (const Fingerprint& f : fingerprints) {
    int n = 0;
    for (const auto& a : f.readings) n += a.rssi_dbm >= cfg.min_rssi_dbm ? 1 : 0;
    counts.push_back(n);
  }
  if (counts.empty()) return out;
  std::nth_element(counts.begin(), counts.begin() + static_cast<long>(counts.size() / 2), counts.end());
  const int median = std::max(1, counts[counts.size() / 2]);  // the upper median
  out.min_aps = std::min(cfg.min_aps, median);
  return out;
}

}  // namespace radiomap::reloc
