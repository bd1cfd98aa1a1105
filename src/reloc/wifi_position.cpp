// The Wi-Fi position estimate from the ranked matches (wifi_position.hpp).
#include "radiomap/reloc/wifi_position.hpp"

#include <algorithm>
#include <cmath>

#include "radiomap/error.hpp"

namespace radiomap::reloc {
namespace {

/// The scorer's distance of a match (>= 0, smaller = better).
double distance_of(const WifiMatch& m, bool distance_scorer) {
  return distance_scorer ? std::max(0.0, -m.score) : 1.0 / std::max(1e-12, m.score);
}

}  // namespace

std::string to_string(WifiPositionMethod m) {
  switch (m) {
    case WifiPositionMethod::kFingerprint:
      return "fingerprint";
    case WifiPositionMethod::kWeightedKnn:
      return "weighted-knn";
    case WifiPositionMethod::kKernel:
      break;
  }
  return "kernel";
}

WifiPositionMethod wifi_position_method_from_string(const std::string& s) {
  if (s == "fingerprint") return WifiPositionMethod::kFingerprint;
  if (s == "weighted-knn") return WifiPositionMethod::kWeightedKnn;
  if (s == "kernel") return WifiPositionMethod::kKernel;
  throw UsageError("unknown Wi-Fi position method '" + s + "' (known: fingerprint, kernel, weighted-knn)");
}

std::size_t wifi_position_matches_needed(const WifiPositionConfig& cfg) {
  switch (cfg.method) {
    case WifiPositionMethod::kFingerprint:
      return 1;
    case WifiPositionMethod::kWeightedKnn:
      return cfg.knn_k;
    case WifiPositionMethod::kKernel:
      break;
  }
  return cfg.kernel_k;
}

WifiPositionEstimate estimate_wifi_position(const std::vector<WifiMatch>& matches,
                                            const std::vector<Fingerprint>& fingerprints, const std::string& scorer,
                                            const WifiPositionConfig& cfg) {
  if (cfg.knn_k < 1) throw UsageError("WifiPositionConfig::knn_k must be >= 1");
  if (cfg.kernel_k < 1) throw UsageError("WifiPositionConfig::kernel_k must be >= 1");
  if (!(cfg.kernel_width > 0)) throw UsageError("WifiPositionConfig::kernel_width must be > 0");
  const auto names = wifi_scorer_names();
  if (std::find(names.begin(), names.end(), scorer) == names.end())
    throw UsageError("unknown Wi-Fi scorer '" + scorer + "'");
  for (const auto& m : matches)
    if (m.fingerprint >= fingerprints.size())
      throw UsageError("estimate_wifi_position: fingerprint index out of range");
  WifiPositionEstimate e;
  if (matches.empty()) return e;
  e.valid = true;
  if (cfg.method == WifiPositionMethod::kFingerprint) {
    e.position = fingerprints[matches.front().fingerprint].position_map;
    e.matches_used = 1;
    e.best_weight_fraction = 1.0;
    return e;
  }
  const bool distance_scorer = scorer == "wknn" || scorer == "sorensen";
  const std::size_t n = std::min(matches.size(), wifi_position_matches_needed(cfg));
  const double d0 = distance_of(matches.front(), distance_scorer);
  std::vector<double> w(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double d = distance_of(matches[i], distance_scorer);
    if (cfg.method == WifiPositionMethod::kWeightedKnn)
      w[i] = 1.0 / (1e-6 + d);
    else if (d0 > 0)
      w[i] = std::exp(-(d / d0 - 1.0) / cfg.kernel_width);
    else
      w[i] = d <= 0 ? 1.0 : 0.0;
  }
  double wsum = 0.0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    if (!(w[i] > 0)) continue;
    sum += w[i] * fingerprints[matches[i].fingerprint].position_map;
    wsum += w[i];
    ++e.matches_used;
  }
  e.position = sum / wsum;
  e.best_weight_fraction = w[0] / wsum;
  return e;
}

}  // namespace radiomap::reloc
