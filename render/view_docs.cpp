// The engine's query and evaluation documents (read by radiomap_eval's one reader, eval_json.hpp) as the views
// draw them: a query must have its fused answer, numbers drawn must be finite.
#include "view_docs.hpp"

#include <cctype>
#include <cmath>

#include "radiomap/error.hpp"
#include "radiomap/io/text.hpp"

namespace radiomap::render {
namespace {

CandidateDoc candidate(const Eigen::Vector3d& position, const std::optional<std::size_t>& id,
                       const std::optional<double>& score) {
  CandidateDoc d;
  d.position = position;
  if (id) d.index = static_cast<long>(*id);
  if (score && std::isfinite(*score)) d.score = *score;
  return d;
}

double finite_or_zero(const std::optional<double>& v) { return v && std::isfinite(*v) ? *v : 0.0; }

}  // namespace

std::string json_argument_text(const std::string& arg, std::string* source_name) {
  for (char c : arg) {
    if (std::isspace(static_cast<unsigned char>(c))) continue;
    if (c == '{') {
      if (source_name) *source_name = "(inline JSON)";
      return arg;
    }
    break;
  }
  if (source_name) *source_name = arg;
  return io::read_file(arg);
}

QueryDoc query_doc(const eval::QueryRecord& q, const std::string& source, const std::string& prefix) {
  const eval::FusedRecord& f = eval::require(q.fused, source, prefix + "fused");
  QueryDoc d;
  d.gt_position = q.gt_position;
  for (const auto& c : q.lidar_candidates) d.lidar.push_back(candidate(c.position, c.keyframe, c.score));
  for (const auto& c : q.wifi_candidates) d.wifi.push_back(candidate(c.position, c.fingerprint, c.score));
  d.fused_position = f.position;
  d.fused_branch = f.branch;
  d.fused_reason = f.reason;
  d.correct = f.correct;
  if (q.registration) {
    d.T_map_robot = q.registration->T_map_robot;
    d.registration_converged = q.registration->converged.value_or(false);
    d.registration_fitness = std::isfinite(q.registration->fitness) ? q.registration->fitness : 0.0;
    d.registration_reason = q.registration->reason;
    if (q.registration->T_map_robot && q.registration->translation_error_m &&
        std::isfinite(*q.registration->translation_error_m))
      d.registration_error_m = q.registration->translation_error_m;
    if (q.registration->yaw_error_deg && std::isfinite(*q.registration->yaw_error_deg))
      d.registration_yaw_deg = q.registration->yaw_error_deg;
  }
  if (f.error_m && std::isfinite(*f.error_m)) d.fused_error_m = f.error_m;
  d.index = q.index;
  d.scan_file = q.scan_file.value_or("");
  return d;
}

EvalDoc eval_doc(const eval::EvalDocument& e, const std::string& source) {
  const auto& modes = eval::require(e.modes, source, "modes");
  EvalDoc d;
  for (const char* name : {"lidar", "wifi", "fused"}) {
    const auto it = modes.find(name);
    if (it == modes.end()) continue;
    const eval::ModeRecord& m = it->second;
    const std::string f = std::string("modes.") + name;
    ModeDoc md;
    if (m.recall_at)
      for (std::size_t k = 0; k < m.recall_at->size(); ++k) {
        const double v = (*m.recall_at)[k];
        if (!std::isfinite(v)) throw InputError(source, 0, f + ".recall_at[" + std::to_string(k) + "]", "not a number");
        md.recall_at.push_back(v);
      }
    if (m.rank_error)
      for (std::size_t k = 0; k < m.rank_error->size(); ++k) {
        const eval::RankErrorRecord& r = (*m.rank_error)[k];
        ModeDoc::RankError re;
        re.rank = r.rank.value_or(static_cast<int>(k + 1));
        re.mean = finite_or_zero(r.mean);  // null: no query had a candidate at this rank
        re.std = finite_or_zero(r.std);
        re.min = finite_or_zero(r.min);
        re.max = finite_or_zero(r.max);
        md.rank_error.push_back(re);
      }
    d.modes.emplace_back(name, md);
  }
  if (e.config && e.config->correct_radius_m && *e.config->correct_radius_m > 0)
    d.correct_radius_m = *e.config->correct_radius_m;
  if (e.queries)
    for (std::size_t k = 0; k < e.queries->size(); ++k)
      d.queries.push_back(query_doc((*e.queries)[k], source, "queries[" + std::to_string(k) + "]."));
  return d;
}

}  // namespace radiomap::render
