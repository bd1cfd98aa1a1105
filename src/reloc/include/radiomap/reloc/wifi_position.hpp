#pragma once
/// @file wifi_position.hpp
/// The Wi-Fi position estimate: where the query is, from its ranked matches (wifi.hpp). The relocalizer reports it
/// as QueryResult::wifi_position (relocalizer.hpp), the Wi-Fi row's rank-1 answer; the candidates themselves stay at
/// their fingerprints (the selection compares places).
///
/// Methods (d_i = the scorer's distance of match i: -score for "wknn" and "sorensen", 1 / score for "paper" and
/// "gaussian"; matches in rank order, i = 0 the best):
/// - kFingerprint: the best match's fingerprint position (what a plain nearest neighbour answers).
/// - kWeightedKnn: the mean of the best k positions weighted by 1 / (1e-6 + d_i): weighted_position() of wifi.hpp,
///   the plain weighted k-NN (docs/evaluation.md's baseline is "wknn" with k = 3).
/// - kKernel: the mean of the best kernel_k positions weighted by w_i = exp(-(d_i / d_0 - 1) / kernel_width): a
///   match counts as much as it is nearly as good as the best, relative to how good the best is, so the weights
///   do not depend on the scorer's units. A clear best match dominates; many nearly equal ones are averaged (a
///   large neighbourhood when the radio map is ambiguous, a small one when it is not). With d_0 = 0 only the
///   matches at distance 0 count.
/// Pure functions; thread-safe.
#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "radiomap/reloc/wifi.hpp"
#include "radiomap/types.hpp"

namespace radiomap::reloc {

enum class WifiPositionMethod { kFingerprint, kWeightedKnn, kKernel };

/// "fingerprint", "weighted-knn", "kernel".
std::string to_string(WifiPositionMethod m);
/// Inverse of to_string(); throws UsageError naming the known methods otherwise.
WifiPositionMethod wifi_position_method_from_string(const std::string& s);

struct WifiPositionConfig {
  WifiPositionMethod method = WifiPositionMethod::kKernel;  ///< chosen on the five ILC floors (docs/evaluation.md)
  std::size_t knn_k = 3;                                    ///< [-] kWeightedKnn: matches averaged, >= 1
  double kernel_width = 0.08;                               ///< [-] kKernel: relative width, > 0
  std::size_t kernel_k = 25;                                ///< [-] kKernel: matches considered, >= 1
};

struct WifiPositionEstimate {
  bool valid = false;                                  ///< false when there is no match
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< [m] map frame
  std::size_t matches_used = 0;                        ///< matches with a non-zero weight
  double best_weight_fraction = 0.0;                   ///< [-] weight of the best match / total weight
};

/// The matches the estimate needs (the caller queries at least this many).
std::size_t wifi_position_matches_needed(const WifiPositionConfig& cfg);

/// Estimates the position from `matches` (sorted best first, as WifiIndex::query returns them) of `fingerprints`
/// under `scorer`'s distance. Throws UsageError on an invalid configuration, an unknown scorer or a match index
/// out of range.
WifiPositionEstimate estimate_wifi_position(const std::vector<WifiMatch>& matches,
                                            const std::vector<Fingerprint>& fingerprints, const std::string& scorer,
                                            const WifiPositionConfig& cfg);

}  // namespace radiomap::reloc
