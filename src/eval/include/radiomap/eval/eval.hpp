#pragma once
/// @file eval.hpp
/// The evaluation protocol of method.md: run every query of a traversal with ground truth against a store and
/// report, for LiDAR-only, Wi-Fi-only and fused candidates, recall@N (N = 1..max_rank) and the per-rank error
/// statistics (the paper's Table I is the rank-1 row), plus the registration error of the final pose.
/// Documented with the eval.json layout in docs/evaluation.md. The query layout: queries.hpp; the engine's map
/// data from a store: store_binding.hpp; the eval.json document: eval_json.hpp.
///
/// Degradation: each query is made noisy with probability noise_fraction (mt19937_64 seeded with `seed`, one draw
/// per query in order): Gaussian noise of variance lidar_noise_var is added to every valid pixel of its range
/// image normalised to [0, 1] by the sensor's max range (clipped to [min_range, max_range]); the registration
/// then uses the noisy image's points.
///
/// Queries off the map: recall is a retrieval figure, defined over the queries that have a right answer. A query
/// whose ground truth has no map place (keyframe or fingerprint, observed before its map_before_stamp) within
/// correct_radius_m is "off the map" (a traversal that leaves the surveyed part: no engine can be right there):
/// recall@N leaves it out, as the self-revisit protocol of the real logs (queries.hpp) and the place-recognition
/// benchmarks do, and reports how many (off_map_queries); top1_recall_all counts it as a miss. The error
/// statistics are over every query.
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "radiomap/eval/queries.hpp"
#include "radiomap/progress.hpp"
#include "radiomap/reloc/relocalizer.hpp"

namespace radiomap::maps {
class Store;
}

namespace radiomap::eval {

struct EvalConfig {
  double correct_radius_m = 3.0;  ///< [m] a candidate is correct within this distance of the ground truth
  int max_rank = 25;              ///< [-] recall@N and rank errors for N = 1..max_rank
  double lidar_noise_var = 0.0;   ///< [-] variance of the noise added to the normalised range image
  double noise_fraction = 0.0;    ///< [-] fraction of the queries degraded
  std::uint64_t seed = 1;         ///< seed of the degradation draw and of the noise
  int query_stride = 1;           ///< [-] every n-th Wi-Fi scan (LiDAR frame in a LiDAR-only run) is a query
  bool horizontal = false;        ///< errors (and so correctness) on the horizontal distance, for ground truth
                                  ///< whose altitude is poor
  reloc::RelocConfig reloc;       ///< the engine's configuration (report_k is raised to max_rank)
  std::string extractor;          ///< "" = the store's; else recompute keyframe descriptors with this extractor
  std::string extractor_params;   ///< its parameters (JSON object, "" = defaults)
};

/// Statistics of one mode ("lidar", "wifi", "fused", "fused_no_noise_test", "fused_selection_only"). "fused" is
/// always the whole engine's answer; a LiDAR-only run has no "wifi" mode, a Wi-Fi-only run only "wifi" and
/// "fused".
struct ModeStats {
  std::vector<double> recall_at;  ///< [max_rank] index 0 = N = 1: fraction of the queries on the map (EvalQuery::
                                  ///< on_map) with a correct candidate among their first N
  struct RankError {
    int rank = 1;
    double mean = 0, std = 0, min = 0, max = 0;  ///< [m] over the queries that have a candidate at this rank
    std::size_t count = 0;
  };
  std::vector<RankError> rank_error;  ///< [max_rank]
  double top1_recall = 0;             ///< recall_at[0]
  double top1_recall_all = 0;         ///< rank 1 correct over every query, those off the map counted as misses
  double mean_error_m = 0, std_error_m = 0, median_error_m = 0;  ///< of the rank-1 candidate, every query
};

/// One evaluated query: its ground truth and the engine's full answer.
struct EvalQuery {
  std::size_t index = 0;  ///< EvalInput::index
  double stamp = 0.0;     ///< [s] stamp of the LiDAR frame used
  std::string scan_file;
  Eigen::Isometry3d T_map_robot_gt = Eigen::Isometry3d::Identity();
  bool degraded = false;  ///< noise was added to this query's range image
  /// [m] distance (horizontal when EvalConfig::horizontal) from the ground truth to the nearest map place the
  /// query could be answered with: a keyframe or fingerprint observed before its map_before_stamp (+inf: none)
  double nearest_place_m = std::numeric_limits<double>::infinity();
  bool on_map = true;  ///< nearest_place_m <= correct_radius_m: the query has a right answer (recall counts it)
  reloc::QueryResult result;
  reloc::SelectionResult without_noise_test;  ///< the selection + verification had the noise test been off
  reloc::SelectionResult selection_only;      ///< the selection without the verification (the paper's rule)
};

struct EvalResult {
  std::string store;
  std::string queries_dir;
  EvalConfig config;
  RunKind kind = RunKind::kLidarWifi;  ///< what the query run held (queries.hpp)
  QueryProtocol protocol;              ///< its self-query protocol (name "" when none)
  std::size_t num_queries = 0;
  std::size_t off_map_queries = 0;  ///< queries with no map place within correct_radius_m (left out of recall)
  std::map<std::string, ModeStats> modes;
  struct Stat {
    double mean = 0, median = 0, max = 0;
  };
  Stat translation_error_m, yaw_error_deg;  ///< of the final pose, over the queries that have one
  double converged_fraction = 0.0;          ///< registrations converged / queries with a pose
  double timing_median_ms = 0, timing_max_ms = 0;
  reloc::StageTimes stage_median_ms;  ///< median of each stage over the queries
  std::vector<EvalQuery> queries;
};

/// Runs the protocol. Throws InputError for a missing or malformed query file (naming it), UsageError for an
/// invalid configuration.
EvalResult evaluate(const maps::Store& store, const std::string& queries_dir, const EvalConfig& cfg,
                    const ProgressFn& progress = {});

/// The same on plain data (queries.hpp; used by the tests and by evaluate()). `kind` only selects the modes
/// reported (each input says itself whether it has a LiDAR scan).
EvalResult evaluate_queries(const reloc::Relocalizer& engine, const std::vector<EvalInput>& inputs,
                            const EvalConfig& cfg, const ProgressFn& progress = {}, RunKind kind = RunKind::kLidarWifi);

/// Recomputes the per-mode statistics of `r.queries` (used by evaluate_queries()).
void summarize(EvalResult& r);

/// Absolute yaw difference [deg] between two poses, wrapped to [0, 180].
double yaw_error_deg(const Eigen::Isometry3d& T_gt, const Eigen::Isometry3d& T_est);
/// The yaw of a pose [deg], as eval.json writes it.
double yaw_deg(const Eigen::Isometry3d& T);

/// eval.json, eval.csv, table.md, queries.csv (eval_queries_csv), estimates.tum and ground_truth.tum
/// (eval_trajectories, io::write_tum's format). Each file is published whole (temporary + rename).
void write_eval_outputs(const EvalResult& r, const std::string& out_dir);
std::string eval_table_markdown(const EvalResult& r);  ///< table.md (Table I layout)

/// The evaluation as trajectories for evo & co: `estimates` = the final (fused, registered) T_map_robot of every
/// query that has a pose, `ground_truth` = every query's truth, both at the query's LiDAR stamp. A query whose
/// stamp is not after the previous one (two Wi-Fi scans paired with one LiDAR frame) is left out of both (counted).
struct EvalTrajectories {
  Trajectory estimates, ground_truth;
  std::size_t repeated_stamps = 0;
};
EvalTrajectories eval_trajectories(const EvalResult& r);
/// queries.csv: one row per query: index, stamp_s, branch, has_pose, correct (fused top-1 within correct_radius_m),
/// error_m (fused top-1), registration_error_m and yaw_error_deg (final pose; empty without one), time_ms,
/// degraded, scan_file.
std::string eval_queries_csv(const EvalResult& r);

}  // namespace radiomap::eval
