#pragma once
// Internal (not installed): the JSON of one query, shared by `radiomap query --json` and eval.json.
#include <nlohmann/json.hpp>
#include <string>

#include "radiomap/reloc/relocalizer.hpp"

namespace radiomap::reloc::detail {

/// The ground truth of an evaluated query.
struct QueryTruth {
  std::size_t index = 0;
  double stamp = 0.0;
  std::string scan_file;
  Eigen::Isometry3d T_map_robot = Eigen::Isometry3d::Identity();
  double correct_radius_m = 3.0;
};

nlohmann::json vec3(const Eigen::Vector3d& v);
nlohmann::json query_json(const QueryResult& r, const QueryTruth* gt);
double yaw_deg(const Eigen::Isometry3d& T);
double yaw_error_deg(const Eigen::Isometry3d& T_gt, const Eigen::Isometry3d& T_est);

}  // namespace radiomap::reloc::detail
