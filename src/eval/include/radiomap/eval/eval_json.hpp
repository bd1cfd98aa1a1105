#pragma once
/// @file eval_json.hpp
/// The JSON documents of the evaluation, as types: eval.json (docs/evaluation.md) and one query's answer (the
/// `queries` element of eval.json, also printed by `radiomap query --json`). One writer and one reader, shared by
/// every tool that reads them (check, render, report), tested to round-trip.
///
/// Writing: EvalResult -> to_document() -> write_eval_json() (eval_to_json() does both). Reading:
/// read_eval_json() / read_query_json(). The reader takes what a document has: a field it lacks stays empty
/// (std::optional) or at its default, so hand-written and partial documents are read too; a field of the wrong
/// type or out of range is an InputError that names the document, the dotted path of the field and what is wrong
/// ("eval.json: field 'queries[3].fused.position[1]': expected a number"). What a consumer needs it asks for with
/// require(), which names a missing field the same way. Numbers that may be null (a statistic that could not be
/// measured) are read as NaN and written as null.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <map>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "radiomap/eval/eval.hpp"

namespace radiomap::eval {

// The records mirror the documents field for field (docs/evaluation.md); units as in the engine's results.

struct LidarCandidateRecord {
  std::optional<std::size_t> keyframe;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< [m] map frame (required)
  std::optional<double> score;                         ///< -descriptor distance
  std::optional<double> error_m;                       ///< [m] to the ground truth (evaluated queries only)
};

struct WifiCandidateRecord {
  std::optional<std::size_t> fingerprint;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< [m] (required)
  std::optional<double> score;
  int shared_aps = 0;
  std::optional<double> error_m;  ///< [m]
};

struct FusedCandidateRecord {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< [m] (required)
  long lidar_rank = -1, wifi_rank = -1;                ///< 0-based; -1 when not from that modality
  double verify_score = -1.0;                          ///< -1 when not verified
  std::optional<double> error_m;                       ///< [m]
};

struct FusedRecord {
  std::optional<Eigen::Vector3d> position;  ///< [m] the fused top-1; written as null when there is none
  std::optional<double> error_m;            ///< [m] NaN (null) when there is no candidate; absent without truth
  std::optional<bool> correct;              ///< within the correct radius (evaluated queries only)
  std::string branch, reason;
  double noise_variance = 0.0;
  bool lidar_noisy = false, wifi_weak = false;
  std::string wifi_weak_reason;
  std::vector<FusedCandidateRecord> candidates;
};

struct VerificationEntryRecord {
  std::size_t selection_rank = 0, anchor_keyframe = 0;
  Eigen::Vector3d seed_position = Eigen::Vector3d::Zero(), position = Eigen::Vector3d::Zero();  ///< [m]
  double yaw_deg = 0.0, score = 0.0, scan_score = 0.0, map_score = 0.0, other_heading_score = 0.0;
  bool flipped = false;
  bool other_heading =
      false;  ///< the matched yaw is one of the other headings (ScanMatchConfig::other_headings_weight)
  std::size_t map_cells = 0;
  std::optional<double> error_m;  ///< [m]
  std::optional<bool> extra;      ///< a seed beyond K_f's first verify_k (RelocConfig::verify_extra_k)
  std::optional<bool> cover;      ///< a seed covering the map (RelocConfig::verify_cover_no_radio_m); written when true
  std::optional<double> wifi_support;        ///< [0, 1] the Wi-Fi support of the matched position (relocalizer.hpp)
  std::optional<double> local_radio_db;      ///< [dB] the map's radio there against the query's (relocalizer.hpp)
  std::optional<double> local_radio_factor;  ///< [-] the order's factor from it (1 without it)
};

struct VerificationRecord {
  bool attempted = false;
  std::string reason;
  std::size_t query_points = 0, poses_scored = 0;
  std::vector<VerificationEntryRecord> entries;
  std::optional<double> wifi_support_max;    ///< the highest Wi-Fi support over every matched seed (relocalizer.hpp)
  std::optional<double> local_radio_db_min;  ///< [dB] the lowest local radio disagreement over them (relocalizer.hpp)
  std::optional<double> wifi_floor;  ///< [-] the order's floor actually applied (VerificationResult::wifi_floor)
};

/// The profile check of a noisy scan (profile_check.hpp; QueryResult::profile_check: the radio's candidates checked, or
/// its answer refined); written only for the queries it ran on.
struct ProfileCheckEntryRecord {
  std::size_t input_rank = 0;  ///< the candidate's rank in the list checked (K_w or K_f) before the check
  Eigen::Vector3d seed_position = Eigen::Vector3d::Zero(), position = Eigen::Vector3d::Zero();  ///< [m]
  double yaw_deg = 0.0, log_likelihood = 0.0;
  std::optional<double> error_m;    ///< [m] of position
  std::optional<double> log_prior;  ///< [-] the input order's (absent in documents before it: 0)
};
struct ProfileCheckRecord {
  bool attempted = false;
  std::string reason;
  double sigma_m = 0.0;  ///< [m] the noise model's standard deviation (refit: ProfileCheckConfig::fit_sigma)
  std::optional<double> scan_sigma_m;  ///< [m] the noise test's, given to the check (absent in documents before it)
  std::size_t returns = 0, bins = 0, poses_scored = 0;
  std::optional<std::size_t> clamped_cells;  ///< cells with a return at a clamp (absent in documents before it)
  /// [-] at the best pose, each cell's mean range against its censored mean, per cell over sigma_m^2
  /// (ProfileCheckResult::chi2_per_bin)
  std::optional<double> chi2_per_bin;
  std::vector<ProfileCheckEntryRecord> entries;
};

/// The verification's runner-up registered too (an ambiguous verification; RelocConfig::ambiguity_margin).
struct RunnerUpRecord {
  bool converged = false;
  double fitness = 0.0;  ///< [m^2]
  double overlap = 0.0;  ///< [-]
  std::string reason;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< [m] its registered position
  std::optional<double> translation_error_m;           ///< [m] evaluated queries only
};

struct RegistrationRecord {
  std::optional<Eigen::Matrix4d> T_map_robot;  ///< the answer; written as null when the query has no pose
  bool attempted = false;
  std::optional<bool> converged;
  double fitness = 0.0;  ///< [m^2]
  int iterations = 0;
  std::size_t anchor_keyframe = 0;
  double yaw_prior_deg = 0.0;
  std::string reason;
  std::optional<double> translation_error_m;  ///< [m] evaluated queries with a pose only
  std::optional<double> yaw_error_deg;        ///< [deg]
  // Since issue 12 (absent in older documents):
  std::optional<double> overlap;              ///< [-] query points within overlap_distance_m of the map at the end
  std::optional<bool> optimizer_converged;    ///< the optimiser's update fell below its thresholds
  std::optional<int> attempts;                ///< optimisations run (1 + retries)
  std::optional<double> moved_m, turned_deg;  ///< [m, deg] of the result from the guess
  std::optional<RunnerUpRecord> runner_up;    ///< present when the verification was ambiguous
};

struct StageTimesRecord {
  double descriptor = 0, lidar_search = 0, wifi_search = 0, selection = 0, verification = 0,
         registration = 0;  ///< [ms]
};

/// One query's answer (eval.json's queries[i], or `radiomap query --json` without the ground-truth fields).
struct QueryRecord {
  std::optional<std::size_t> index;            ///< the Wi-Fi scan's index in wifi.log
  std::optional<double> stamp;                 ///< [s] of the LiDAR frame used
  std::optional<std::string> scan_file;        ///< the LiDAR frame used
  std::optional<Eigen::Vector3d> gt_position;  ///< [m] ground truth
  std::optional<double> gt_yaw_deg;
  std::vector<LidarCandidateRecord> lidar_candidates;
  std::vector<WifiCandidateRecord> wifi_candidates;
  std::optional<Eigen::Vector3d> wifi_position;  ///< [m] the Wi-Fi position estimate (the Wi-Fi row's rank 1)
  std::optional<double> wifi_position_error_m;   ///< [m] its distance to the ground truth
  std::optional<FusedRecord> fused;              ///< absent (or null) in a document that lacks it
  VerificationRecord verification;
  std::optional<ProfileCheckRecord>
      profile_check;  ///< absent: not considered (the scan not noisy or the radio not weak)
  std::optional<RegistrationRecord> registration;  ///< absent or null: not registered
  std::optional<double> time_ms;                   ///< [ms] timing: not deterministic
  StageTimesRecord stage_time_ms;                  ///< [ms] timing
  std::optional<bool> degraded;                    ///< noise was added (evaluated queries only)
  std::optional<double> nearest_place_m;   ///< [m] ground truth to the nearest map place (evaluated; null: none)
  std::optional<bool> on_map;              ///< a map place within correct_radius_m: recall counts it (evaluated)
  std::optional<double> map_before_stamp;  ///< [s] a self-query protocol's bound (written when finite)
};

struct RankErrorRecord {
  std::optional<int> rank;                    ///< 1-based
  std::optional<double> mean, std, min, max;  ///< [m] NaN (null) when no query had this rank
  std::optional<std::size_t> count;
};

struct ModeRecord {
  std::optional<std::vector<double>> recall_at;  ///< recall@N, N = 1..; NaN for null
  std::optional<std::vector<RankErrorRecord>> rank_error;
  std::optional<double> top1_recall;      ///< over the queries on the map (eval.hpp)
  std::optional<double> top1_recall_all;  ///< over every query, those off the map counted as misses
  std::optional<double> mean_error_m, std_error_m, median_error_m;  ///< [m] of the rank-1 candidate
};

struct StatRecord {
  std::optional<double> mean, median, max;
};

struct RegistrationSummaryRecord {
  std::optional<StatRecord> translation_error_m;  ///< [m]
  std::optional<StatRecord> yaw_error_deg;        ///< [deg]
  std::optional<double> converged_fraction;
};

struct TimingRecord {
  std::optional<double> median, max;  ///< [ms] per query
  std::optional<StageTimesRecord> stages;
};

/// The configuration an evaluation ran with (eval.json's "config"; EvalConfig and the engine's RelocConfig).
struct EvalConfigRecord {
  std::optional<double> correct_radius_m;
  std::optional<int> max_rank;
  std::optional<double> lidar_noise_var, noise_fraction;
  std::optional<std::uint64_t> seed;
  std::optional<int> query_stride;
  std::optional<std::string> extractor, extractor_params, wifi_scorer;
  std::optional<std::size_t> lidar_k, wifi_k;
  std::optional<std::string> wifi_position;    ///< "kernel", "weighted-knn", "fingerprint"
  std::optional<std::size_t> wifi_position_k;  ///< matches the position estimate uses
  std::optional<double> wifi_kernel_width;     ///< [-] the kernel's relative width
  std::optional<bool> ap_grouping;             ///< virtual APs of one radio counted once
  std::optional<double> agree_radius_m, noise_variance_threshold;
  std::optional<bool> use_noise_test, use_weak_test, run_registration, run_verification;
  std::optional<std::size_t> verify_k, verify_k_lidar_only, verify_k_no_radio, verify_extra_k;
  std::optional<double> verify_cover_no_radio_m;      ///< [m] RelocConfig::verify_cover_no_radio_m (0 = off)
  std::optional<double> planar_cover_no_radio_m;      ///< [m] RelocConfig::planar_cover_no_radio_m (0 = off)
  std::optional<std::size_t> verify_cover_max_seeds;  ///< [-] RelocConfig::verify_cover_max_seeds
  std::optional<double> verify_wifi_floor;  ///< [-] RelocConfig::verify_wifi_floor (1 = by scan-match score alone)
  std::optional<double> verify_wifi_sigma;  ///< [-] RelocConfig::verify_wifi_sigma_factor
  std::optional<double> verify_wifi_weak_weight;  ///< [-] RelocConfig::verify_wifi_weak_weight
  /// RelocConfig::verify_local_radio_floor [-], _radius_m [m], _scale_db, _tolerance_db, _cap_db [dB]
  std::optional<double> verify_local_radio_floor, verify_local_radio_radius_m, verify_local_radio_scale_db,
      verify_local_radio_tolerance_db, verify_local_radio_cap_db;
  std::optional<double> planar_yaw_window_deg;  ///< [deg] RelocConfig::planar_yaw_window_deg
  std::optional<double> planar_yaw_step_deg;    ///< [deg] RelocConfig::planar_yaw_step_deg
  /// where the radio alone answers a scan: "wifi_position" (the estimate) or "best_match" (its fingerprint);
  /// RelocConfig::radio_answer_at_wifi_position (absent in documents before the choice: "best_match")
  std::optional<std::string> radio_answer;
  /// [m] RelocConfig::radio_answer_refine_radius_m, written when the radio's answer is refined (radio_answer_refine)
  std::optional<double> radio_answer_refine_radius_m;
  /// Written only when they differ from the defaults (so an evaluation of a paired run reads as before):
  std::optional<bool> horizontal;            ///< errors are horizontal distances (written when true)
  std::optional<std::string> queries_kind;   ///< "lidar" or "wifi" (written when not "lidar+wifi", queries.hpp)
  std::optional<std::string> protocol;       ///< the self-query protocol ("self_revisit"), when the run has one
  std::optional<int> exclude_recent_frames;  ///< its window [frames]
  struct Verification {
    std::optional<double> resolution_m, sigma_m, band_m, max_range_m, search_radius_m, yaw_window_deg, yaw_step_deg;
    std::optional<bool> both_headings, use_map_score;
    std::optional<double> other_headings_weight, other_headings_step_deg;  ///< written when searched (weight > 0)
    std::optional<int> levels;                          ///< the branch and bound's levels (work, not answers)
    std::optional<double> displacement_weight_per_m;    ///< the displacement prior [1/m] (written when > 0)
    std::optional<bool> displacement_prior_fused_only;  ///< RelocConfig::verify_displacement_prior_fused_only (idem)
  };
  std::optional<Verification> verification;
  std::optional<bool> run_profile_check;  ///< absent in documents before the profile check
  struct ProfileCheck {
    std::optional<std::size_t> k;
    std::optional<double> max_elevation_deg, range_m, search_radius_m, search_step_m;
    std::optional<int> azimuths;
    std::optional<double> spread_m;  ///< RelocConfig::profile_check_spread_m (absent in documents before it)
    /// ProfileCheckConfig::off_horizon_max_deg (absent in documents before it)
    std::optional<double> off_horizon_max_deg;
    /// the candidates checked: "wifi" (K_w) or "selection" (K_f) (absent in documents before the choice: K_f)
    std::optional<std::string> candidates;
    std::optional<std::size_t> lidar_k;  ///< RelocConfig::profile_check_lidar_k (absent in documents before it)
    /// ProfileCheckConfig::model: "likelihood" or "mean" (absent in documents before the choice: "mean")
    std::optional<std::string> model;
    std::optional<bool> fit_sigma;     ///< ProfileCheckConfig::fit_sigma (absent in documents before it: false)
    std::optional<double> rank_prior;  ///< ProfileCheckConfig::rank_prior (absent in documents before it: 0)
  };
  std::optional<ProfileCheck> profile_check;
};

/// The eval.json document.
struct EvalDocument {
  std::optional<std::string> store, queries_dir;
  std::optional<std::size_t> num_queries;
  std::optional<std::size_t> off_map_queries;  ///< no map place within correct_radius_m: left out of recall
  std::optional<EvalConfigRecord> config;
  /// "lidar", "wifi", "fused", "fused_no_noise_test", "fused_selection_only" (those the document has).
  std::optional<std::map<std::string, ModeRecord>> modes;
  std::optional<RegistrationSummaryRecord> registration;
  std::optional<TimingRecord> timing_ms;
  std::optional<std::vector<QueryRecord>> queries;
};

// ---- writing ---------------------------------------------------------------------------------------------------

/// The document of an evaluation (every field set).
EvalDocument to_document(const EvalResult& r);
/// One query's answer; with `truth`, the ground-truth fields and the errors (as in eval.json).
struct QueryTruth {
  std::size_t index = 0;
  double stamp = 0.0;
  std::string scan_file;
  Eigen::Isometry3d T_map_robot = Eigen::Isometry3d::Identity();
  double correct_radius_m = 3.0;  ///< [m]
  bool horizontal = false;        ///< errors on the horizontal distance
};
QueryRecord to_record(const reloc::QueryResult& r, const QueryTruth* truth = nullptr);

/// eval.json's text (one-space indent). Fields that are empty are left out, except the fused position and the
/// registered pose, written as null.
std::string write_eval_json(const EvalDocument& doc);
/// One query's JSON text; `indent` < 0: compact.
std::string write_query_json(const QueryRecord& q, int indent = 2);

/// The eval.json document of an evaluation (= write_eval_json(to_document(r))).
std::string eval_to_json(const EvalResult& r);
/// One query as the JSON object of eval.json's "queries" element, without the ground-truth fields (the CLI's
/// `radiomap query --json`). `indent` < 0: compact.
std::string query_to_json(const reloc::QueryResult& r, int indent = 2);

// ---- reading ---------------------------------------------------------------------------------------------------

/// Reads eval.json's text. `source` names the document in errors. Throws InputError (not JSON, not an object, a
/// field of the wrong type).
EvalDocument read_eval_json(const std::string& text, const std::string& source);
/// The same on a parsed document.
EvalDocument read_eval_json(const nlohmann::json& doc, const std::string& source);
/// Reads one query's answer (a `queries` element or `radiomap query --json`'s output).
QueryRecord read_query_json(const std::string& text, const std::string& source);

/// Throws InputError(source, 0, path, "missing").
[[noreturn]] void missing_field(const std::string& source, const std::string& path);
/// What a consumer needs: the value of `field`, or InputError(source, path, "missing") when the document lacks it.
template <class T>
const T& require(const std::optional<T>& field, const std::string& source, const std::string& path) {
  if (!field) missing_field(source, path);
  return *field;
}

}  // namespace radiomap::eval
