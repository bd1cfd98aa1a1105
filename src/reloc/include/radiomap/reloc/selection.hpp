#pragma once
/// @file selection.hpp
/// Method.md (C): candidate evaluation (LiDAR noise, Wi-Fi weak signal) and selection (the switching rule and
/// the intersection by place). Plain data in, plain data out; thread-safe free functions.
#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "radiomap/descriptor.hpp"
#include "radiomap/types.hpp"

namespace radiomap::reloc {

/// Immerkaer's fast noise variance estimate (J. Immerkaer, "Fast Noise Variance Estimation", CVIU 1996).
/// Convolves `values` (rows x cols, row-major) with N = [[1,-2,1],[-2,4,-2],[1,-2,1]] over the interior pixels
/// whose 3x3 window holds no invalid pixel (value < 0), and returns sigma^2 = sum (I*N)^2 / (36 * windows).
/// An image of one or two rows (a planar scanner) has no 3x3 window: it is convolved along each row with the 1-D
/// kernel k = [1, -2, 1] over the windows of three valid pixels, with a robust scale, sigma^2 = (1.4826 median
/// |I*k|)^2 / 6 (6 = the sum of k's squared weights: both give the variance of white noise; both cancel a linear
/// trend). The median, not the mean square: a single row has no second direction to cancel its structure, whose
/// few large responses (edges, grazing walls) would otherwise read as noise (measured on the real 2-D logs:
/// docs/evaluation.md).
/// Returns 0 when no window is valid (fewer than 3 columns, or every window holds an invalid pixel). Throws
/// UsageError when values.size() != rows * cols.
struct NoiseEstimate {
  double variance = 0.0;    ///< sigma^2 in the units of `values` squared
  std::size_t windows = 0;  ///< number of windows used (3x3, or 1x3 when one_row)
  bool one_row = false;     ///< the 1-D kernel was used (fewer than 3 rows)
};
NoiseEstimate immerkaer_variance(const std::vector<float>& values, int rows, int cols);

/// The noise test on a range image: ranges normalised to [0, 1] by `max_range_m` (empty pixels stay invalid).
struct LidarNoiseConfig {
  double max_range_m = 100.0;          ///< [m] normalisation of the range image (the sensor's max range)
  double variance_threshold = 2.0e-3;  ///< sigma^2 on the normalised image at or above which LiDAR is "noisy" [-]
};
struct LidarNoiseResult {
  double variance = 0.0;  ///< Immerkaer sigma^2 of the normalised range image [-]
  std::size_t windows = 0;
  bool noisy = false;  ///< variance >= threshold (also true when no window is valid: no usable image)
};
LidarNoiseResult lidar_noise_test(const RangeImage& image, const LidarNoiseConfig& cfg);

/// The Wi-Fi weak-signal test. The query is "weak" when any of:
/// (1) it holds fewer than `min_aps` readings at or above `min_rssi_dbm`;
/// (2) its strongest reading is below `min_strongest_dbm`;
/// (3) over the APs it shares with its best fingerprint, the query is on average more than `max_drop_db` below
///     the fingerprint (the signal is far below the anchor's), or it shares fewer than `min_shared` APs with it.
struct WifiWeakConfig {
  int min_aps = 3;              ///< [APs]
  int min_rssi_dbm = -95;       ///< [dBm] readings weaker than this do not count for (1)
  int min_strongest_dbm = -85;  ///< [dBm]
  double max_drop_db = 15.0;    ///< [dB] mean (fingerprint - query) RSSI over shared APs above which weak
  int min_shared = 2;           ///< [APs] with the best fingerprint
};
struct WifiWeakResult {
  bool weak = false;
  std::string reason;  ///< "" when not weak, else which clause fired
  int usable_aps = 0;
  int strongest_dbm = -127;
  double mean_drop_db = 0.0;  ///< mean (fingerprint - query) over shared APs with the best fingerprint
  int shared_with_best = 0;
};
/// `best` may be nullptr when there is no Wi-Fi candidate (then weak by clause 3).
WifiWeakResult wifi_weak_test(const WifiScan& query, const Fingerprint* best, const WifiWeakConfig& cfg);

/// A candidate of either modality, with its map position.
struct PlaceCandidate {
  std::size_t id = 0;                                      ///< keyframe index (LiDAR) or fingerprint index (Wi-Fi)
  Eigen::Vector3d position_map = Eigen::Vector3d::Zero();  ///< [m]
  double score = 0.0;  ///< the modality's score (LiDAR: -descriptor distance; Wi-Fi: scorer value)
};

enum class Branch { kFused, kLidarOnly, kWifiOnly, kUnionFallback };
/// "fused", "lidar_only", "wifi_only", "union_fallback" (the eval.json names).
const char* branch_name(Branch b);

/// One selected candidate. `source` says where it came from.
struct FusedCandidate {
  Eigen::Vector3d position_map = Eigen::Vector3d::Zero();  ///< [m] the LiDAR keyframe's position when there is one
  long lidar_rank = -1;                                    ///< 0-based rank in K_l, -1 when not from LiDAR
  long wifi_rank = -1;                                     ///< 0-based rank in K_w, -1 when not from Wi-Fi
  std::size_t lidar_id = 0, wifi_id = 0;
  double verify_score = -1.0;  ///< [0, 1] scan-match score of the verification step; -1 when not verified
};

/// The agreement radius scales with the site: a LiDAR and a Wi-Fi candidate agree when their positions are within
/// r of each other, r = clamp(agree_spread_factor * spread, agree_radius_min_m, agree_radius_max_m) per query, where
/// the spread is the median distance of Wi-Fi candidates 2..agree_spread_k from the first (how far apart the places
/// are that the Wi-Fi cannot tell apart: about a metre in a flat full of anchors, tens of metres between sparse
/// mesh nodes in a mine). agree_radius_m > 0 fixes r instead. Chosen on every example site x 3 seeds
/// (docs/evaluation.md, "Scale-aware selection").
struct SelectionConfig {
  double agree_radius_m = 0.0;       ///< [m] > 0: this fixed radius; 0: per query from the Wi-Fi spread (default)
  double agree_radius_min_m = 1.5;   ///< [m] the per-query radius's floor
  double agree_radius_max_m = 5.0;   ///< [m] its ceiling
  double agree_spread_factor = 1.0;  ///< [-] radius = factor * spread before the clamp
  std::size_t agree_spread_k = 5;    ///< [-] Wi-Fi candidates 1..k whose distances from the first make the spread
  std::size_t lidar_k = 10;          ///< [-] |K_l| taken into the intersection (the paper's k)
  std::size_t wifi_k = 10;           ///< [-] |K_w| taken into the intersection
  bool wifi_first = true;         ///< intersection ranked by (wifi_rank, lidar_rank) and union interleaved w0, l0, ...
                                  ///< (default, measured: docs/evaluation.md); false: by rank sum, union l0, w0, ...
  bool weak_wifi_reranks = true;  ///< Wi-Fi weak (LiDAR not noisy): K_f = K_l with the LiDAR candidates that agree
                                  ///< with one of the first wifi_k Wi-Fi candidates first (default; measured), so a
                                  ///< weak signal still orders what the verification sees; false: K_l as ranked
};

/// The spread of a Wi-Fi candidate list: the median distance of candidates 2..k (1-based) from the first [m]; 0 with
/// fewer than two.
double wifi_spread_m(const std::vector<PlaceCandidate>& wifi, std::size_t k);
/// The agreement radius for one query's Wi-Fi candidates (SelectionConfig above) [m].
double agree_radius_for(const std::vector<PlaceCandidate>& wifi, const SelectionConfig& cfg);
/// The weak-signal test as this map allows: min_aps lowered to the median number of readings at or above
/// min_rssi_dbm per map fingerprint (at least 1) where the survey itself heard fewer (a tunnel with one mesh node in
/// range everywhere: a query that hears one AP is as good as the map's own fingerprints). The other clauses unchanged.
WifiWeakConfig weak_test_for_map(const WifiWeakConfig& cfg, const std::vector<Fingerprint>& fingerprints);

struct SelectionResult {
  Branch branch = Branch::kFused;
  std::string reason;                      ///< why this branch (always set)
  std::vector<FusedCandidate> candidates;  ///< K_f in rank order (may be empty when both lists are empty)
};

/// The switching rule of method.md (C):
/// - LiDAR noisy and Wi-Fi not weak -> K_f = K_w ("wifi_only");
/// - Wi-Fi weak and LiDAR not noisy -> K_f = K_l ("lidar_only"; with weak_wifi_reranks those of the first lidar_k
///   that agree with one of the first wifi_k Wi-Fi candidates come first, each group in LiDAR order);
/// - both flagged -> the ranked union ("union_fallback", reason says both were flagged);
/// - otherwise K_f = K_l intersect K_w by place: each LiDAR candidate of the first lidar_k that has a Wi-Fi
///   candidate of the first wifi_k within the agreement radius (its best = lowest Wi-Fi rank), ranked by
///   (wifi_rank, lidar_rank) when wifi_first, else by (lidar_rank + wifi_rank, lidar_rank) ("fused").
///   When that intersection is empty: the ranked union ("union_fallback").
/// The ranked union interleaves w0, l0, w1, l1, ... (l0, w0, ... when !wifi_first), dropping a candidate that
/// agrees (within the agreement radius) with one already listed of the other modality. An empty modality list makes the
/// rule use the other one ("lidar_only" / "wifi_only" with the reason "no <modality> candidate").
SelectionResult select_candidates(const std::vector<PlaceCandidate>& lidar, const std::vector<PlaceCandidate>& wifi,
                                  bool lidar_noisy, bool wifi_weak, const SelectionConfig& cfg);

}  // namespace radiomap::reloc
