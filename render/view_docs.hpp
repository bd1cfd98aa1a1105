#pragma once
// Internal to radiomap_render: the engine's documents (eval_json.hpp) as the views draw them.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "radiomap/eval/eval_json.hpp"

namespace radiomap::render {

struct CandidateDoc {
  long index = -1;  ///< keyframe or fingerprint index
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double score = 0.0;
};
struct QueryDoc {
  std::optional<Eigen::Vector3d> gt_position;
  std::vector<CandidateDoc> lidar, wifi;
  std::optional<Eigen::Vector3d> fused_position;
  std::string fused_branch, fused_reason;
  std::optional<bool> correct;
  std::optional<Eigen::Matrix4d> T_map_robot;
  bool registration_converged = false;
  double registration_fitness = 0.0;
  std::string registration_reason;
  std::string scan_file;
  std::optional<std::size_t> index;            ///< the query's index in eval.json
  std::optional<double> fused_error_m;         ///< [m] finite values only
  std::optional<double> registration_error_m;  ///< [m] of T_map_robot against the ground truth
  std::optional<double> registration_yaw_deg;  ///< [deg]
  /// The error of the estimate a robot would use: the registered pose's when there is one, else the fused top-1's.
  std::optional<double> estimate_error_m() const { return registration_error_m ? registration_error_m : fused_error_m; }
};
struct ModeDoc {
  std::vector<double> recall_at;  ///< recall@N, N = 1.. (fractions 0..1 or percent, as written)
  struct RankError {
    int rank = 0;
    double mean = 0, std = 0, min = 0, max = 0;
  };
  std::vector<RankError> rank_error;
};
struct EvalDoc {
  std::vector<std::pair<std::string, ModeDoc>> modes;  ///< in the order lidar, wifi, fused (those present)
  std::vector<QueryDoc> queries;
  double correct_radius_m = 3.0;  ///< [m] config.correct_radius_m when the document has it
};

/// What the views draw of a query / an evaluation. Throw InputError naming the field (`prefix` + name) that is
/// missing (the fused answer, the modes) or not drawable (a recall that is not a number).
QueryDoc query_doc(const eval::QueryRecord& q, const std::string& source, const std::string& prefix);
EvalDoc eval_doc(const eval::EvalDocument& e, const std::string& source);

/// Reads `arg` as a file, or returns it when it is JSON text (first non-blank character '{'); `source_name` is
/// the file's path or "(inline JSON)".
std::string json_argument_text(const std::string& arg, std::string* source_name = nullptr);

}  // namespace radiomap::render
