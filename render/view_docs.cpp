// The engine's query / evaluation JSON documents, parsed with errors that name the field.
#include <cctype>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "radiomap/error.hpp"
#include "radiomap/io/text.hpp"
#include "radiomap/render/views.hpp"

namespace radiomap::render {
namespace {

using nlohmann::json;

[[noreturn]] void bad(const std::string& source, const std::string& field, const std::string& problem) {
  throw InputError(source, 0, field, problem);
}

double num(const json& j, const std::string& source, const std::string& field) {
  if (!j.is_number()) bad(source, field, "expected a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) bad(source, field, "not a finite number");
  return v;
}

Eigen::Vector3d vec3(const json& j, const std::string& source, const std::string& field) {
  if (!j.is_array() || (j.size() != 3 && j.size() != 2)) bad(source, field, "expected [x, y, z]");
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < j.size(); ++k) v[k] = num(j[k], source, field + "[" + std::to_string(k) + "]");
  return v;
}

std::vector<CandidateDoc> candidates(const json& q, const char* key, const char* index_key, const std::string& source,
                                     const std::string& prefix) {
  std::vector<CandidateDoc> out;
  if (!q.contains(key)) return out;
  const json& arr = q[key];
  const std::string f = prefix + key;
  if (!arr.is_array()) bad(source, f, "expected an array");
  for (std::size_t k = 0; k < arr.size(); ++k) {
    const std::string fk = f + "[" + std::to_string(k) + "]";
    const json& c = arr[k];
    if (!c.is_object()) bad(source, fk, "expected an object");
    CandidateDoc d;
    if (!c.contains("position")) bad(source, fk + ".position", "missing");
    d.position = vec3(c["position"], source, fk + ".position");
    if (c.contains(index_key)) d.index = static_cast<long>(num(c[index_key], source, fk + "." + index_key));
    if (c.contains("score")) d.score = num(c["score"], source, fk + ".score");
    out.push_back(d);
  }
  return out;
}

QueryDoc parse_query(const json& q, const std::string& source, const std::string& prefix) {
  if (!q.is_object()) bad(source, prefix.empty() ? "(document)" : prefix, "expected a JSON object");
  QueryDoc d;
  if (q.contains("gt_position") && !q["gt_position"].is_null())
    d.gt_position = vec3(q["gt_position"], source, prefix + "gt_position");
  d.lidar = candidates(q, "lidar_candidates", "keyframe", source, prefix);
  d.wifi = candidates(q, "wifi_candidates", "fingerprint", source, prefix);
  if (!q.contains("fused")) bad(source, prefix + "fused", "missing");
  const json& f = q["fused"];
  if (!f.is_object()) bad(source, prefix + "fused", "expected an object");
  if (f.contains("position") && !f["position"].is_null())
    d.fused_position = vec3(f["position"], source, prefix + "fused.position");
  if (f.contains("branch") && f["branch"].is_string()) d.fused_branch = f["branch"].get<std::string>();
  if (f.contains("reason") && f["reason"].is_string()) d.fused_reason = f["reason"].get<std::string>();
  if (f.contains("correct")) {
    if (!f["correct"].is_boolean()) bad(source, prefix + "fused.correct", "expected true or false");
    d.correct = f["correct"].get<bool>();
  }
  if (q.contains("registration") && q["registration"].is_object()) {
    const json& r = q["registration"];
    if (r.contains("T_map_robot") && !r["T_map_robot"].is_null()) {
      const json& t = r["T_map_robot"];
      if (!t.is_array() || t.size() != 16) bad(source, prefix + "registration.T_map_robot", "expected 16 numbers");
      Eigen::Matrix4d T;
      for (int k = 0; k < 16; ++k)
        T(k / 4, k % 4) = num(t[k], source, prefix + "registration.T_map_robot[" + std::to_string(k) + "]");
      d.T_map_robot = T;
    }
    if (r.contains("converged") && r["converged"].is_boolean()) d.registration_converged = r["converged"].get<bool>();
    if (r.contains("fitness") && r["fitness"].is_number()) d.registration_fitness = r["fitness"].get<double>();
  }
  if (q.contains("scan_file") && q["scan_file"].is_string()) d.scan_file = q["scan_file"].get<std::string>();
  return d;
}

json parse_text(const std::string& text, const std::string& source) {
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(source, "not valid JSON (" + std::string(e.what()) + ")");
  }
}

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

QueryDoc parse_query_doc(const std::string& json_text, const std::string& source) {
  return parse_query(parse_text(json_text, source), source, "");
}

EvalDoc parse_eval_doc(const std::string& json_text, const std::string& source) {
  const json j = parse_text(json_text, source);
  if (!j.is_object()) bad(source, "(document)", "expected a JSON object");
  EvalDoc d;
  if (!j.contains("modes") || !j["modes"].is_object()) bad(source, "modes", "missing or not an object");
  for (const char* name : {"lidar", "wifi", "fused"}) {
    if (!j["modes"].contains(name)) continue;
    const json& m = j["modes"][name];
    const std::string f = std::string("modes.") + name;
    ModeDoc md;
    if (m.contains("recall_at")) {
      if (!m["recall_at"].is_array()) bad(source, f + ".recall_at", "expected an array");
      for (std::size_t k = 0; k < m["recall_at"].size(); ++k)
        md.recall_at.push_back(num(m["recall_at"][k], source, f + ".recall_at[" + std::to_string(k) + "]"));
    }
    if (m.contains("rank_error")) {
      if (!m["rank_error"].is_array()) bad(source, f + ".rank_error", "expected an array");
      for (std::size_t k = 0; k < m["rank_error"].size(); ++k) {
        const json& r = m["rank_error"][k];
        const std::string fk = f + ".rank_error[" + std::to_string(k) + "]";
        if (!r.is_object()) bad(source, fk, "expected an object");
        ModeDoc::RankError e;
        e.rank = r.contains("rank") ? static_cast<int>(num(r["rank"], source, fk + ".rank")) : static_cast<int>(k + 1);
        for (auto [key, dst] :
             {std::pair<const char*, double*>{"mean", &e.mean}, {"std", &e.std}, {"min", &e.min}, {"max", &e.max}})
          if (r.contains(key) && !r[key].is_null()) *dst = num(r[key], source, fk + "." + key);
        md.rank_error.push_back(e);
      }
    }
    d.modes.emplace_back(name, md);
  }
  if (j.contains("queries")) {
    if (!j["queries"].is_array()) bad(source, "queries", "expected an array");
    for (std::size_t k = 0; k < j["queries"].size(); ++k)
      d.queries.push_back(parse_query(j["queries"][k], source, "queries[" + std::to_string(k) + "]."));
  }
  return d;
}

}  // namespace radiomap::render
