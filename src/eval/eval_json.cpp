// The evaluation's JSON documents: eval.json and one query's answer.
#include "radiomap/eval/eval_json.hpp"

#include <nlohmann/json.hpp>

namespace radiomap::eval {
namespace {

using nlohmann::json;

/// The ground truth of an evaluated query.
struct QueryTruth {
  std::size_t index = 0;
  double stamp = 0.0;
  std::string scan_file;
  Eigen::Isometry3d T_map_robot = Eigen::Isometry3d::Identity();
  double correct_radius_m = 3.0;
};

json vec3(const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

json query_json(const reloc::QueryResult& r, const QueryTruth* gt) {
  json j = json::object();
  if (gt) {
    j["index"] = gt->index;
    j["stamp"] = gt->stamp;
    j["scan_file"] = gt->scan_file;
    j["gt_position"] = vec3(gt->T_map_robot.translation());
    j["gt_yaw_deg"] = yaw_deg(gt->T_map_robot);
  }
  auto err = [&](const Eigen::Vector3d& p) { return (p - gt->T_map_robot.translation()).norm(); };
  json lc = json::array();
  for (const auto& c : r.lidar) {
    json e = {{"keyframe", c.keyframe}, {"position", vec3(c.position_map)}, {"score", -c.distance}};
    if (gt) e["error_m"] = err(c.position_map);
    lc.push_back(e);
  }
  j["lidar_candidates"] = lc;
  json wc = json::array();
  for (const auto& c : r.wifi) {
    json e = {{"fingerprint", c.fingerprint},
              {"position", vec3(c.position_map)},
              {"score", c.score},
              {"shared_aps", c.shared_aps}};
    if (gt) e["error_m"] = err(c.position_map);
    wc.push_back(e);
  }
  j["wifi_candidates"] = wc;
  json f = json::object();
  if (!r.selection.candidates.empty()) {
    const Eigen::Vector3d p = r.selection.candidates.front().position_map;
    f["position"] = vec3(p);
    if (gt) {
      f["error_m"] = err(p);
      f["correct"] = err(p) <= gt->correct_radius_m;
    }
  } else {
    f["position"] = nullptr;
    if (gt) {
      f["error_m"] = nullptr;
      f["correct"] = false;
    }
  }
  f["branch"] = reloc::branch_name(r.selection.branch);
  f["reason"] = r.selection.reason;
  f["noise_variance"] = r.noise.variance;
  f["lidar_noisy"] = r.noise.noisy;
  f["wifi_weak"] = r.weak.weak;
  f["wifi_weak_reason"] = r.weak.reason;
  json fc = json::array();
  for (const auto& c : r.selection.candidates) {
    json e = {{"position", vec3(c.position_map)},
              {"lidar_rank", c.lidar_rank},
              {"wifi_rank", c.wifi_rank},
              {"verify_score", c.verify_score}};
    if (gt) e["error_m"] = err(c.position_map);
    fc.push_back(e);
  }
  f["candidates"] = fc;
  j["fused"] = f;
  json ver = {{"attempted", r.verification.attempted},
              {"reason", r.verification.reason},
              {"query_points", r.verification.query_points},
              {"poses_scored", r.verification.poses_scored}};
  json ve = json::array();
  for (const auto& e : r.verification.entries) {
    const reloc::SeedMatch& sm = e.match;
    json x = {{"selection_rank", e.selection_rank},
              {"anchor_keyframe", e.anchor_keyframe},
              {"seed_position", vec3(e.seed_position)},
              {"position", vec3(sm.T_map_robot.translation())},
              {"yaw_deg", yaw_deg(sm.T_map_robot)},
              {"score", sm.score},
              {"scan_score", sm.scan_score},
              {"map_score", sm.map_score},
              {"other_heading_score", sm.second_heading_score},
              {"flipped", sm.flipped},
              {"map_cells", sm.map_cells}};
    if (gt) x["error_m"] = err(sm.T_map_robot.translation());
    ve.push_back(x);
  }
  ver["entries"] = ve;
  j["verification"] = ver;
  json reg = json::object();
  json T = json::array();
  const Eigen::Matrix4d M = r.registration.T_map_robot.matrix();
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b) T.push_back(M(a, b));
  reg["T_map_robot"] = r.has_pose ? T : json(nullptr);
  reg["attempted"] = r.registration.attempted;
  reg["converged"] = r.registration.converged;
  reg["fitness"] = r.registration.fitness_m2;
  reg["iterations"] = r.registration.iterations;
  reg["anchor_keyframe"] = r.anchor_keyframe;
  reg["yaw_prior_deg"] = r.yaw_prior_rad * 180.0 / 3.14159265358979323846;
  reg["reason"] = r.registration.reason;
  if (gt && r.has_pose) {
    reg["translation_error_m"] = (r.registration.T_map_robot.translation() - gt->T_map_robot.translation()).norm();
    reg["yaw_error_deg"] = yaw_error_deg(gt->T_map_robot, r.registration.T_map_robot);
  }
  j["registration"] = reg;
  j["time_ms"] = r.time_ms.total;
  j["stage_time_ms"] = {{"descriptor", r.time_ms.descriptor},     {"lidar_search", r.time_ms.lidar_search},
                        {"wifi_search", r.time_ms.wifi_search},   {"selection", r.time_ms.selection},
                        {"verification", r.time_ms.verification}, {"registration", r.time_ms.registration}};
  return j;
}

}  // namespace

std::string eval_to_json(const EvalResult& r) {
  json j;
  j["store"] = r.store;
  j["queries_dir"] = r.queries_dir;
  j["num_queries"] = r.num_queries;
  const EvalConfig& c = r.config;
  j["config"] = {{"correct_radius_m", c.correct_radius_m},
                 {"max_rank", c.max_rank},
                 {"lidar_noise_var", c.lidar_noise_var},
                 {"noise_fraction", c.noise_fraction},
                 {"seed", c.seed},
                 {"query_stride", c.query_stride},
                 {"extractor", c.extractor},
                 {"extractor_params", c.extractor_params},
                 {"wifi_scorer", c.reloc.wifi.scorer},
                 {"lidar_k", c.reloc.selection.lidar_k},
                 {"wifi_k", c.reloc.selection.wifi_k},
                 {"agree_radius_m", c.reloc.selection.agree_radius_m},
                 {"noise_variance_threshold", c.reloc.noise.variance_threshold},
                 {"use_noise_test", c.reloc.use_noise_test},
                 {"use_weak_test", c.reloc.use_weak_test},
                 {"run_registration", c.reloc.run_registration},
                 {"run_verification", c.reloc.run_verification},
                 {"verify_k", c.reloc.verify_k},
                 {"verification",
                  {{"resolution_m", c.reloc.verification.resolution_m},
                   {"sigma_m", c.reloc.verification.sigma_m},
                   {"band_m", c.reloc.verification.band_m},
                   {"max_range_m", c.reloc.verification.max_range_m},
                   {"search_radius_m", c.reloc.verification.search_radius_m},
                   {"yaw_window_deg", c.reloc.verification.yaw_window_deg},
                   {"yaw_step_deg", c.reloc.verification.yaw_step_deg},
                   {"both_headings", c.reloc.verification.both_headings},
                   {"use_map_score", c.reloc.verification.use_map_score}}}};
  json modes = json::object();
  for (const auto& [name, s] : r.modes) {
    json re = json::array();
    for (const auto& e : s.rank_error)
      re.push_back(
          {{"rank", e.rank}, {"mean", e.mean}, {"std", e.std}, {"min", e.min}, {"max", e.max}, {"count", e.count}});
    modes[name] = {{"recall_at", s.recall_at},     {"rank_error", re},
                   {"top1_recall", s.top1_recall}, {"mean_error_m", s.mean_error_m},
                   {"std_error_m", s.std_error_m}, {"median_error_m", s.median_error_m}};
  }
  j["modes"] = modes;
  j["registration"] = {
      {"translation_error_m",
       {{"mean", r.translation_error_m.mean},
        {"median", r.translation_error_m.median},
        {"max", r.translation_error_m.max}}},
      {"yaw_error_deg",
       {{"mean", r.yaw_error_deg.mean}, {"median", r.yaw_error_deg.median}, {"max", r.yaw_error_deg.max}}},
      {"converged_fraction", r.converged_fraction}};
  j["timing_ms"] = {{"median", r.timing_median_ms},
                    {"max", r.timing_max_ms},
                    {"stages",
                     {{"descriptor", r.stage_median_ms.descriptor},
                      {"lidar_search", r.stage_median_ms.lidar_search},
                      {"wifi_search", r.stage_median_ms.wifi_search},
                      {"selection", r.stage_median_ms.selection},
                      {"verification", r.stage_median_ms.verification},
                      {"registration", r.stage_median_ms.registration}}}};
  json qs = json::array();
  for (const auto& q : r.queries) {
    QueryTruth gt;
    gt.index = q.index;
    gt.stamp = q.stamp;
    gt.scan_file = q.scan_file;
    gt.T_map_robot = q.T_map_robot_gt;
    gt.correct_radius_m = c.correct_radius_m;
    json e = query_json(q.result, &gt);
    e["degraded"] = q.degraded;
    qs.push_back(e);
  }
  j["queries"] = qs;
  return j.dump(1);
}

std::string query_to_json(const reloc::QueryResult& r, int indent) { return query_json(r, nullptr).dump(indent); }

}  // namespace radiomap::eval
