// The evaluation's JSON documents as types: eval.json and one query's answer. The fields of every record are
// listed once (fields() below); the reader and the writer both walk that list, so they cannot drift apart.
#include "radiomap/eval/eval_json.hpp"
#include "radiomap/angles.hpp"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <type_traits>

#include "radiomap/error.hpp"
#include "radiomap/io/json_reader.hpp"

namespace radiomap::eval {
namespace {

using nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// A field's rule: kOptional, left out when empty (std::nullopt); kNullable, written as null when empty;
/// kRequired, a document without it is refused.
enum class Rule { kOptional, kNullable, kRequired };

// ---- the fields of each record, once -----------------------------------------------------------------------------

template <class Io>
void fields(Io& io, LidarCandidateRecord& c) {
  io("keyframe", c.keyframe);
  io("position", c.position, Rule::kRequired);
  io("score", c.score);
  io("error_m", c.error_m);
}
template <class Io>
void fields(Io& io, WifiCandidateRecord& c) {
  io("fingerprint", c.fingerprint);
  io("position", c.position, Rule::kRequired);
  io("score", c.score);
  io("shared_aps", c.shared_aps);
  io("error_m", c.error_m);
}
template <class Io>
void fields(Io& io, FusedCandidateRecord& c) {
  io("position", c.position, Rule::kRequired);
  io("lidar_rank", c.lidar_rank);
  io("wifi_rank", c.wifi_rank);
  io("verify_score", c.verify_score);
  io("error_m", c.error_m);
}
template <class Io>
void fields(Io& io, FusedRecord& f) {
  io("position", f.position, Rule::kNullable);
  io("error_m", f.error_m);
  io("correct", f.correct);
  io("branch", f.branch);
  io("reason", f.reason);
  io("noise_variance", f.noise_variance);
  io("lidar_noisy", f.lidar_noisy);
  io("wifi_weak", f.wifi_weak);
  io("wifi_weak_reason", f.wifi_weak_reason);
  io("candidates", f.candidates);
}
template <class Io>
void fields(Io& io, VerificationEntryRecord& e) {
  io("selection_rank", e.selection_rank);
  io("anchor_keyframe", e.anchor_keyframe);
  io("seed_position", e.seed_position);
  io("position", e.position);
  io("yaw_deg", e.yaw_deg);
  io("score", e.score);
  io("scan_score", e.scan_score);
  io("map_score", e.map_score);
  io("other_heading_score", e.other_heading_score);
  io("flipped", e.flipped);
  io("other_heading", e.other_heading);
  io("map_cells", e.map_cells);
  io("error_m", e.error_m);
  io("extra", e.extra);
  io("cover", e.cover);
  io("wifi_support", e.wifi_support);
  io("local_radio_db", e.local_radio_db);
  io("local_radio_factor", e.local_radio_factor);
}
template <class Io>
void fields(Io& io, VerificationRecord& v) {
  io("attempted", v.attempted);
  io("reason", v.reason);
  io("query_points", v.query_points);
  io("poses_scored", v.poses_scored);
  io("entries", v.entries);
  io("wifi_support_max", v.wifi_support_max);
  io("local_radio_db_min", v.local_radio_db_min);
  io("wifi_floor", v.wifi_floor);
}
template <class Io>
void fields(Io& io, ProfileCheckEntryRecord& e) {
  io("input_rank", e.input_rank);
  io("seed_position", e.seed_position);
  io("position", e.position);
  io("yaw_deg", e.yaw_deg);
  io("log_likelihood", e.log_likelihood);
  io("log_prior", e.log_prior);
  io("error_m", e.error_m);
}
template <class Io>
void fields(Io& io, ProfileCheckRecord& p) {
  io("attempted", p.attempted);
  io("reason", p.reason);
  io("sigma_m", p.sigma_m);
  io("scan_sigma_m", p.scan_sigma_m);
  io("returns", p.returns);
  io("bins", p.bins);
  io("poses_scored", p.poses_scored);
  io("clamped_cells", p.clamped_cells);
  io("chi2_per_bin", p.chi2_per_bin);
  io("entries", p.entries);
}
template <class Io>
void fields(Io& io, RunnerUpRecord& r) {
  io("converged", r.converged);
  io("fitness", r.fitness);
  io("overlap", r.overlap);
  io("reason", r.reason);
  io("position", r.position);
  io("translation_error_m", r.translation_error_m);
}
template <class Io>
void fields(Io& io, RegistrationRecord& r) {
  io("T_map_robot", r.T_map_robot, Rule::kNullable);
  io("attempted", r.attempted);
  io("converged", r.converged);
  io("fitness", r.fitness);
  io("iterations", r.iterations);
  io("anchor_keyframe", r.anchor_keyframe);
  io("yaw_prior_deg", r.yaw_prior_deg);
  io("reason", r.reason);
  io("translation_error_m", r.translation_error_m);
  io("yaw_error_deg", r.yaw_error_deg);
  io("overlap", r.overlap);
  io("optimizer_converged", r.optimizer_converged);
  io("attempts", r.attempts);
  io("moved_m", r.moved_m);
  io("turned_deg", r.turned_deg);
  io("runner_up", r.runner_up);
}
template <class Io>
void fields(Io& io, StageTimesRecord& s) {
  io("descriptor", s.descriptor);
  io("lidar_search", s.lidar_search);
  io("wifi_search", s.wifi_search);
  io("selection", s.selection);
  io("verification", s.verification);
  io("registration", s.registration);
}
template <class Io>
void fields(Io& io, QueryRecord& q) {
  io("index", q.index);
  io("stamp", q.stamp);
  io("scan_file", q.scan_file);
  io("gt_position", q.gt_position);
  io("gt_yaw_deg", q.gt_yaw_deg);
  io("lidar_candidates", q.lidar_candidates);
  io("wifi_candidates", q.wifi_candidates);
  io("wifi_position", q.wifi_position);
  io("wifi_position_error_m", q.wifi_position_error_m);
  io("fused", q.fused);
  io("verification", q.verification);
  io("profile_check", q.profile_check);
  io("registration", q.registration);
  io("time_ms", q.time_ms);
  io("stage_time_ms", q.stage_time_ms);
  io("degraded", q.degraded);
  io("nearest_place_m", q.nearest_place_m);
  io("on_map", q.on_map);
  io("map_before_stamp", q.map_before_stamp);
}
template <class Io>
void fields(Io& io, RankErrorRecord& e) {
  io("rank", e.rank);
  io("mean", e.mean);
  io("std", e.std);
  io("min", e.min);
  io("max", e.max);
  io("count", e.count);
}
template <class Io>
void fields(Io& io, ModeRecord& m) {
  io("recall_at", m.recall_at);
  io("rank_error", m.rank_error);
  io("top1_recall", m.top1_recall);
  io("top1_recall_all", m.top1_recall_all);
  io("mean_error_m", m.mean_error_m);
  io("std_error_m", m.std_error_m);
  io("median_error_m", m.median_error_m);
}
template <class Io>
void fields(Io& io, StatRecord& s) {
  io("mean", s.mean);
  io("median", s.median);
  io("max", s.max);
}
template <class Io>
void fields(Io& io, RegistrationSummaryRecord& r) {
  io("translation_error_m", r.translation_error_m);
  io("yaw_error_deg", r.yaw_error_deg);
  io("converged_fraction", r.converged_fraction);
}
template <class Io>
void fields(Io& io, TimingRecord& t) {
  io("median", t.median);
  io("max", t.max);
  io("stages", t.stages);
}
template <class Io>
void fields(Io& io, EvalConfigRecord::Verification& v) {
  io("resolution_m", v.resolution_m);
  io("sigma_m", v.sigma_m);
  io("band_m", v.band_m);
  io("max_range_m", v.max_range_m);
  io("search_radius_m", v.search_radius_m);
  io("yaw_window_deg", v.yaw_window_deg);
  io("yaw_step_deg", v.yaw_step_deg);
  io("both_headings", v.both_headings);
  io("use_map_score", v.use_map_score);
  io("other_headings_weight", v.other_headings_weight);
  io("other_headings_step_deg", v.other_headings_step_deg);
  io("levels", v.levels);
  io("displacement_weight_per_m", v.displacement_weight_per_m);
  io("displacement_prior_fused_only", v.displacement_prior_fused_only);
}
template <class Io>
void fields(Io& io, EvalConfigRecord::ProfileCheck& p) {
  io("k", p.k);
  io("max_elevation_deg", p.max_elevation_deg);
  io("azimuths", p.azimuths);
  io("range_m", p.range_m);
  io("search_radius_m", p.search_radius_m);
  io("search_step_m", p.search_step_m);
  io("spread_m", p.spread_m);
  io("off_horizon_max_deg", p.off_horizon_max_deg);
  io("candidates", p.candidates);
  io("lidar_k", p.lidar_k);
  io("model", p.model);
  io("fit_sigma", p.fit_sigma);
  io("rank_prior", p.rank_prior);
}
template <class Io>
void fields(Io& io, EvalConfigRecord& c) {
  io("correct_radius_m", c.correct_radius_m);
  io("max_rank", c.max_rank);
  io("lidar_noise_var", c.lidar_noise_var);
  io("noise_fraction", c.noise_fraction);
  io("seed", c.seed);
  io("query_stride", c.query_stride);
  io("extractor", c.extractor);
  io("extractor_params", c.extractor_params);
  io("wifi_scorer", c.wifi_scorer);
  io("lidar_k", c.lidar_k);
  io("wifi_k", c.wifi_k);
  io("wifi_position", c.wifi_position);
  io("wifi_position_k", c.wifi_position_k);
  io("wifi_kernel_width", c.wifi_kernel_width);
  io("ap_grouping", c.ap_grouping);
  io("agree_radius_m", c.agree_radius_m);
  io("noise_variance_threshold", c.noise_variance_threshold);
  io("use_noise_test", c.use_noise_test);
  io("use_weak_test", c.use_weak_test);
  io("run_registration", c.run_registration);
  io("run_verification", c.run_verification);
  io("verify_k", c.verify_k);
  io("verify_k_lidar_only", c.verify_k_lidar_only);
  io("verify_k_no_radio", c.verify_k_no_radio);
  io("verify_extra_k", c.verify_extra_k);
  io("verify_cover_no_radio_m", c.verify_cover_no_radio_m);
  io("planar_cover_no_radio_m", c.planar_cover_no_radio_m);
  io("verify_cover_max_seeds", c.verify_cover_max_seeds);
  io("verify_wifi_floor", c.verify_wifi_floor);
  io("verify_wifi_sigma", c.verify_wifi_sigma);
  io("verify_wifi_weak_weight", c.verify_wifi_weak_weight);
  io("verify_local_radio_floor", c.verify_local_radio_floor);
  io("verify_local_radio_radius_m", c.verify_local_radio_radius_m);
  io("verify_local_radio_scale_db", c.verify_local_radio_scale_db);
  io("verify_local_radio_tolerance_db", c.verify_local_radio_tolerance_db);
  io("verify_local_radio_cap_db", c.verify_local_radio_cap_db);
  io("planar_yaw_window_deg", c.planar_yaw_window_deg);
  io("planar_yaw_step_deg", c.planar_yaw_step_deg);
  io("radio_answer", c.radio_answer);
  io("radio_answer_refine_radius_m", c.radio_answer_refine_radius_m);
  io("horizontal", c.horizontal);
  io("queries_kind", c.queries_kind);
  io("protocol", c.protocol);
  io("exclude_recent_frames", c.exclude_recent_frames);
  io("verification", c.verification);
  io("run_profile_check", c.run_profile_check);
  io("profile_check", c.profile_check);
}
template <class Io>
void fields(Io& io, EvalDocument& d) {
  io("store", d.store);
  io("queries_dir", d.queries_dir);
  io("num_queries", d.num_queries);
  io("off_map_queries", d.off_map_queries);
  io("config", d.config);
  io("modes", d.modes);
  io("registration", d.registration);
  io("timing_ms", d.timing_ms);
  io("queries", d.queries);
}

/// The record types (those with fields()).
template <class T>
struct IsRecord : std::false_type {};
#define RADIOMAP_EVAL_RECORD(T) \
  template <>                   \
  struct IsRecord<T> : std::true_type {};
RADIOMAP_EVAL_RECORD(LidarCandidateRecord)
RADIOMAP_EVAL_RECORD(WifiCandidateRecord)
RADIOMAP_EVAL_RECORD(FusedCandidateRecord)
RADIOMAP_EVAL_RECORD(FusedRecord)
RADIOMAP_EVAL_RECORD(VerificationEntryRecord)
RADIOMAP_EVAL_RECORD(VerificationRecord)
RADIOMAP_EVAL_RECORD(ProfileCheckEntryRecord)
RADIOMAP_EVAL_RECORD(ProfileCheckRecord)
RADIOMAP_EVAL_RECORD(RunnerUpRecord)
RADIOMAP_EVAL_RECORD(RegistrationRecord)
RADIOMAP_EVAL_RECORD(StageTimesRecord)
RADIOMAP_EVAL_RECORD(QueryRecord)
RADIOMAP_EVAL_RECORD(RankErrorRecord)
RADIOMAP_EVAL_RECORD(ModeRecord)
RADIOMAP_EVAL_RECORD(StatRecord)
RADIOMAP_EVAL_RECORD(RegistrationSummaryRecord)
RADIOMAP_EVAL_RECORD(TimingRecord)
RADIOMAP_EVAL_RECORD(EvalConfigRecord::Verification)
RADIOMAP_EVAL_RECORD(EvalConfigRecord::ProfileCheck)
RADIOMAP_EVAL_RECORD(EvalConfigRecord)
RADIOMAP_EVAL_RECORD(EvalDocument)
#undef RADIOMAP_EVAL_RECORD

// ---- writing -----------------------------------------------------------------------------------------------------

json to_json(double v) { return v; }  // NaN is written as null
json to_json(bool v) { return v; }
json to_json(const std::string& v) { return v; }
json to_json(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }
json to_json(const Eigen::Matrix4d& M) {
  json T = json::array();
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b) T.push_back(M(a, b));
  return T;
}
template <class T>
std::enable_if_t<std::is_integral_v<T> && !std::is_same_v<T, bool>, json> to_json(T v) {
  return v;
}
template <class T>
json to_json(const std::vector<T>& v);
template <class T>
std::enable_if_t<IsRecord<T>::value, json> to_json(const T& r);
json to_json(const std::map<std::string, ModeRecord>& m);

class Writer {
 public:
  json out = json::object();
  template <class T>
  void operator()(const char* key, const T& v, Rule = Rule::kOptional) {
    out[key] = to_json(v);
  }
  template <class T>
  void operator()(const char* key, const std::optional<T>& v, Rule rule = Rule::kOptional) {
    if (v)
      out[key] = to_json(*v);
    else if (rule == Rule::kNullable)
      out[key] = nullptr;
  }
};

template <class T>
json to_json(const std::vector<T>& v) {
  json a = json::array();
  for (const auto& x : v) a.push_back(to_json(x));
  return a;
}
template <class T>
std::enable_if_t<IsRecord<T>::value, json> to_json(const T& r) {
  Writer w;
  fields(w, const_cast<T&>(r));  // the writer only reads the fields
  return std::move(w.out);
}
json to_json(const std::map<std::string, ModeRecord>& m) {
  json o = json::object();
  for (const auto& [name, mode] : m) o[name] = to_json(mode);
  return o;
}

// ---- reading -----------------------------------------------------------------------------------------------------

/// Reads records through the one validating JSON reader (radiomap/io/json_reader.hpp); null numbers are NaN.
class Reader {
 public:
  Reader(const json& object, const io::JsonReader& r, std::string path)
      : object_(object), r_(r), path_(std::move(path)) {}

  template <class T>
  void operator()(const char* key, T& v, Rule rule = Rule::kOptional) {
    const auto it = object_.find(key);
    if (it != object_.end())
      read(*it, v, io::JsonReader::join(path_, key));
    else if (rule == Rule::kRequired)
      r_.fail(io::JsonReader::join(path_, key), "missing");
  }

  void read(const json& j, double& v, const std::string& p) const { v = j.is_null() ? kNaN : r_.number(j, p); }
  void read(const json& j, bool& v, const std::string& p) const { v = r_.boolean(j, p); }
  void read(const json& j, std::string& v, const std::string& p) const { v = r_.string(j, p); }
  template <class T>
  std::enable_if_t<std::is_integral_v<T> && !std::is_same_v<T, bool>> read(const json& j, T& v,
                                                                           const std::string& p) const {
    if constexpr (std::is_unsigned_v<T>)
      v = static_cast<T>(r_.unsigned_integer(j, p, std::numeric_limits<T>::max()));
    else
      v = static_cast<T>(r_.integer(j, p, std::numeric_limits<T>::min(), std::numeric_limits<T>::max()));
  }
  void read(const json& j, Eigen::Vector3d& v, const std::string& p) const { v = r_.point3(j, p, true); }
  /// 16 finite numbers, row-major.
  void read(const json& j, Eigen::Matrix4d& M, const std::string& p) const {
    if (!j.is_array() || j.size() != 16) r_.fail(p, "expected 16 numbers (a 4 x 4 matrix, row-major)");
    for (std::size_t k = 0; k < 16; ++k) M(k / 4, k % 4) = r_.number(j[k], io::JsonReader::index(p, k));
  }
  /// Null is "not measured" for a number (NaN), "none" for anything else.
  template <class T>
  void read(const json& j, std::optional<T>& v, const std::string& p) const {
    if (j.is_null()) {
      if constexpr (std::is_same_v<T, double>)
        v = kNaN;
      else
        v.reset();
      return;
    }
    T x{};
    read(j, x, p);
    v = std::move(x);
  }
  template <class T>
  void read(const json& j, std::vector<T>& v, const std::string& p) const {
    r_.array(j, p);
    v.assign(j.size(), T{});
    for (std::size_t k = 0; k < j.size(); ++k) read(j[k], v[k], io::JsonReader::index(p, k));
  }
  void read(const json& j, std::map<std::string, ModeRecord>& m, const std::string& p) const {
    r_.object(j, p);
    for (auto it = j.begin(); it != j.end(); ++it) read(it.value(), m[it.key()], io::JsonReader::join(p, it.key()));
  }
  template <class T>
  std::enable_if_t<IsRecord<T>::value> read(const json& j, T& rec, const std::string& p) const {
    r_.object(j, p);
    Reader sub(j, r_, p);
    fields(sub, rec);
  }

 private:
  const json& object_;
  const io::JsonReader& r_;
  std::string path_;
};

}  // namespace

void missing_field(const std::string& source, const std::string& path) { throw InputError(source, 0, path, "missing"); }

// ---- from the engine's results -----------------------------------------------------------------------------------

QueryRecord to_record(const reloc::QueryResult& r, const QueryTruth* gt) {
  QueryRecord q;
  if (gt) {
    q.index = gt->index;
    q.stamp = gt->stamp;
    q.scan_file = gt->scan_file;
    q.gt_position = gt->T_map_robot.translation();
    q.gt_yaw_deg = yaw_deg(gt->T_map_robot);
  }
  auto err = [&](const Eigen::Vector3d& p) -> std::optional<double> {
    if (!gt) return std::nullopt;
    const Eigen::Vector3d d = p - gt->T_map_robot.translation();
    return gt->horizontal ? d.head<2>().norm() : d.norm();
  };
  for (const auto& c : r.lidar)
    q.lidar_candidates.push_back({c.keyframe, c.position_map, -c.distance, err(c.position_map)});
  for (const auto& c : r.wifi)
    q.wifi_candidates.push_back({c.fingerprint, c.position_map, c.score, c.shared_aps, err(c.position_map)});
  if (r.wifi_position.valid) {
    q.wifi_position = r.wifi_position.position;
    q.wifi_position_error_m = err(r.wifi_position.position);
  }
  FusedRecord& f = q.fused.emplace();
  if (!r.selection.candidates.empty()) {
    const Eigen::Vector3d p = r.selection.candidates.front().position_map;
    f.position = p;
    if (gt) {
      f.error_m = err(p);
      f.correct = *err(p) <= gt->correct_radius_m;
    }
  } else if (gt) {
    f.error_m = kNaN;  // written as null: no candidate to measure
    f.correct = false;
  }
  f.branch = reloc::branch_name(r.selection.branch);
  f.reason = r.selection.reason;
  f.noise_variance = r.noise.variance;
  f.lidar_noisy = r.noise.noisy;
  f.wifi_weak = r.weak.weak;
  f.wifi_weak_reason = r.weak.reason;
  for (const auto& c : r.selection.candidates)
    f.candidates.push_back({c.position_map, c.lidar_rank, c.wifi_rank, c.verify_score, err(c.position_map)});
  q.verification.attempted = r.verification.attempted;
  q.verification.reason = r.verification.reason;
  q.verification.query_points = r.verification.query_points;
  q.verification.poses_scored = r.verification.poses_scored;
  if (r.verification.attempted) {
    q.verification.wifi_support_max = r.verification.wifi_support_max;
    q.verification.local_radio_db_min = r.verification.local_radio_db_min;
    q.verification.wifi_floor = r.verification.wifi_floor;
  }
  for (const auto& e : r.verification.entries) {
    const reloc::SeedMatch& sm = e.match;
    VerificationEntryRecord x;
    x.selection_rank = e.selection_rank;
    x.anchor_keyframe = e.anchor_keyframe;
    x.seed_position = e.seed_position;
    x.position = sm.T_map_robot.translation();
    x.yaw_deg = yaw_deg(sm.T_map_robot);
    x.score = sm.score;
    x.scan_score = sm.scan_score;
    x.map_score = sm.map_score;
    x.other_heading_score = sm.second_heading_score;
    x.flipped = sm.flipped;
    x.other_heading = sm.other_heading;
    x.map_cells = sm.map_cells;
    x.error_m = err(sm.T_map_robot.translation());
    x.extra = e.extra;
    if (e.cover) x.cover = true;
    x.wifi_support = e.wifi_support;
    x.local_radio_db = e.local_radio_db;
    x.local_radio_factor = e.local_radio_factor;
    q.verification.entries.push_back(x);
  }
  if (r.profile_check.attempted || !r.profile_check.reason.empty()) {
    ProfileCheckRecord& pc = q.profile_check.emplace();
    pc.attempted = r.profile_check.attempted;
    pc.reason = r.profile_check.reason;
    pc.sigma_m = r.profile_check.sigma_m;
    pc.returns = r.profile_check.returns;
    pc.bins = r.profile_check.bins;
    pc.poses_scored = r.profile_check.poses_scored;
    if (r.profile_check.attempted) {
      pc.chi2_per_bin = r.profile_check.chi2_per_bin;
      pc.clamped_cells = r.profile_check.clamped_cells;
      pc.scan_sigma_m = r.profile_check.scan_sigma_m;
    }
    for (const auto& e : r.profile_check.entries)
      pc.entries.push_back({e.input_rank, e.seed_position, e.position, rad_to_deg(e.yaw_rad), e.log_likelihood,
                            err(e.position), e.log_prior});
  }
  RegistrationRecord& reg = q.registration.emplace();
  if (r.has_pose) reg.T_map_robot = r.registration.T_map_robot.matrix();
  reg.attempted = r.registration.attempted;
  reg.converged = r.registration.converged;
  reg.fitness = r.registration.fitness_m2;
  reg.iterations = r.registration.iterations;
  reg.anchor_keyframe = r.anchor_keyframe;
  reg.yaw_prior_deg = rad_to_deg(r.yaw_prior_rad);
  reg.reason = r.registration.reason;
  if (gt && r.has_pose) {
    reg.translation_error_m = err(r.registration.T_map_robot.translation());
    reg.yaw_error_deg = yaw_error_deg(gt->T_map_robot, r.registration.T_map_robot);
  }
  if (r.registration.attempted) {
    reg.overlap = r.registration.overlap;
    reg.optimizer_converged = r.registration.optimizer_converged;
    reg.attempts = r.registration.attempts;
    reg.moved_m = r.registration.moved_m;
    reg.turned_deg = r.registration.turned_deg;
  }
  if (r.runner_up_registration.attempted) {
    const reloc::RegistrationResult& a = r.runner_up_registration;
    RunnerUpRecord& ru = reg.runner_up.emplace();
    ru.converged = a.converged;
    ru.fitness = a.fitness_m2;
    ru.overlap = a.overlap;
    ru.reason = a.reason;
    ru.position = a.T_map_robot.translation();
    if (gt) ru.translation_error_m = (a.T_map_robot.translation() - gt->T_map_robot.translation()).norm();
  }
  q.time_ms = r.time_ms.total;
  q.stage_time_ms = {r.time_ms.descriptor, r.time_ms.lidar_search, r.time_ms.wifi_search,
                     r.time_ms.selection,  r.time_ms.verification, r.time_ms.registration};
  return q;
}

EvalDocument to_document(const EvalResult& r) {
  EvalDocument d;
  d.store = r.store;
  d.queries_dir = r.queries_dir;
  d.num_queries = r.num_queries;
  d.off_map_queries = r.off_map_queries;
  const EvalConfig& c = r.config;
  EvalConfigRecord& k = d.config.emplace();
  k.correct_radius_m = c.correct_radius_m;
  k.max_rank = c.max_rank;
  k.lidar_noise_var = c.lidar_noise_var;
  k.noise_fraction = c.noise_fraction;
  k.seed = c.seed;
  k.query_stride = c.query_stride;
  k.extractor = c.extractor;
  k.extractor_params = c.extractor_params;
  k.wifi_scorer = c.reloc.wifi.scorer;
  k.lidar_k = c.reloc.selection.lidar_k;
  k.wifi_k = c.reloc.selection.wifi_k;
  k.wifi_position = reloc::to_string(c.reloc.wifi_position.method);
  k.wifi_position_k = reloc::wifi_position_matches_needed(c.reloc.wifi_position);
  k.wifi_kernel_width = c.reloc.wifi_position.kernel_width;
  k.ap_grouping = c.reloc.wifi.grouping.enabled;
  k.agree_radius_m = c.reloc.selection.agree_radius_m;
  k.noise_variance_threshold = c.reloc.noise.variance_threshold;
  k.use_noise_test = c.reloc.use_noise_test;
  k.use_weak_test = c.reloc.use_weak_test;
  k.run_registration = c.reloc.run_registration;
  k.run_verification = c.reloc.run_verification;
  k.verify_k = c.reloc.verify_k;
  k.verify_k_lidar_only = c.reloc.verify_k_lidar_only;
  k.verify_k_no_radio = c.reloc.verify_k_no_radio;
  k.verify_extra_k = c.reloc.verify_extra_k;
  k.verify_cover_no_radio_m = c.reloc.verify_cover_no_radio_m;
  k.planar_cover_no_radio_m = c.reloc.planar_cover_no_radio_m;
  k.verify_cover_max_seeds = c.reloc.verify_cover_max_seeds;
  k.verify_wifi_floor = c.reloc.verify_wifi_floor;
  k.verify_wifi_sigma = c.reloc.verify_wifi_sigma_factor;
  k.verify_wifi_weak_weight = c.reloc.verify_wifi_weak_weight;
  k.verify_local_radio_floor = c.reloc.verify_local_radio_floor;
  k.verify_local_radio_radius_m = c.reloc.verify_local_radio_radius_m;
  k.verify_local_radio_scale_db = c.reloc.verify_local_radio_scale_db;
  k.verify_local_radio_tolerance_db = c.reloc.verify_local_radio_tolerance_db;
  k.verify_local_radio_cap_db = c.reloc.verify_local_radio_cap_db;
  k.planar_yaw_window_deg = c.reloc.planar_yaw_window_deg;
  k.planar_yaw_step_deg = c.reloc.planar_yaw_step_deg;
  k.radio_answer = c.reloc.radio_answer_at_wifi_position ? "wifi_position" : "best_match";
  if (c.reloc.radio_answer_at_wifi_position && c.reloc.radio_answer_refine)
    k.radio_answer_refine_radius_m = c.reloc.radio_answer_refine_radius_m;
  if (c.horizontal) k.horizontal = true;
  if (r.kind != RunKind::kLidarWifi) k.queries_kind = run_kind_name(r.kind);
  if (!r.protocol.name.empty()) {
    k.protocol = r.protocol.name;
    k.exclude_recent_frames = r.protocol.exclude_recent_frames;
  }
  const auto& v = c.reloc.verification;
  k.verification = EvalConfigRecord::Verification{v.resolution_m,
                                                  v.sigma_m,
                                                  v.band_m,
                                                  v.max_range_m,
                                                  v.search_radius_m,
                                                  v.yaw_window_deg,
                                                  v.yaw_step_deg,
                                                  v.both_headings,
                                                  v.use_map_score,
                                                  {},
                                                  {},
                                                  v.levels,
                                                  {},
                                                  {}};
  if (v.displacement_weight_per_m > 0) {
    k.verification->displacement_weight_per_m = v.displacement_weight_per_m;
    k.verification->displacement_prior_fused_only = c.reloc.verify_displacement_prior_fused_only;
  }
  if (v.other_headings_weight > 0) {
    k.verification->other_headings_weight = v.other_headings_weight;
    k.verification->other_headings_step_deg = v.other_headings_step_deg;
  }
  k.run_profile_check = c.reloc.run_profile_check;
  const auto& pc = c.reloc.profile_check;
  k.profile_check =
      EvalConfigRecord::ProfileCheck{pc.k,
                                     pc.max_elevation_deg,
                                     pc.range_m,
                                     pc.search_radius_m,
                                     pc.search_step_m,
                                     pc.azimuths,
                                     c.reloc.profile_check_spread_m,
                                     pc.off_horizon_max_deg,
                                     std::string(c.reloc.profile_check_wifi_candidates ? "wifi" : "selection"),
                                     c.reloc.profile_check_lidar_k,
                                     reloc::model_name(pc.model),
                                     pc.fit_sigma,
                                     pc.rank_prior};
  auto& modes = d.modes.emplace();
  for (const auto& [name, s] : r.modes) {
    ModeRecord& m = modes[name];
    m.recall_at = s.recall_at;
    auto& re = m.rank_error.emplace();
    for (const auto& e : s.rank_error) re.push_back({e.rank, e.mean, e.std, e.min, e.max, e.count});
    m.top1_recall = s.top1_recall;
    m.top1_recall_all = s.top1_recall_all;
    m.mean_error_m = s.mean_error_m;
    m.std_error_m = s.std_error_m;
    m.median_error_m = s.median_error_m;
  }
  auto stat = [](const EvalResult::Stat& s) { return StatRecord{s.mean, s.median, s.max}; };
  d.registration = RegistrationSummaryRecord{stat(r.translation_error_m), stat(r.yaw_error_deg), r.converged_fraction};
  const reloc::StageTimes& st = r.stage_median_ms;
  d.timing_ms = TimingRecord{
      r.timing_median_ms, r.timing_max_ms,
      StageTimesRecord{st.descriptor, st.lidar_search, st.wifi_search, st.selection, st.verification, st.registration}};
  auto& qs = d.queries.emplace();
  for (const auto& q : r.queries) {
    const QueryTruth gt{q.index, q.stamp, q.scan_file, q.T_map_robot_gt, c.correct_radius_m, c.horizontal};
    QueryRecord rec = to_record(q.result, &gt);
    rec.degraded = q.degraded;
    if (std::isfinite(q.nearest_place_m)) rec.nearest_place_m = q.nearest_place_m;
    rec.on_map = q.on_map;
    if (q.result.map_before_stamp < std::numeric_limits<double>::infinity())
      rec.map_before_stamp = q.result.map_before_stamp;
    qs.push_back(std::move(rec));
  }
  return d;
}

// ---- text ----------------------------------------------------------------------------------------------------------

std::string write_eval_json(const EvalDocument& doc) { return to_json(doc).dump(1); }
std::string write_query_json(const QueryRecord& q, int indent) { return to_json(q).dump(indent); }
std::string eval_to_json(const EvalResult& r) { return write_eval_json(to_document(r)); }
std::string query_to_json(const reloc::QueryResult& r, int indent) { return write_query_json(to_record(r), indent); }

EvalDocument read_eval_json(const json& j, const std::string& source) {
  if (!j.is_object()) throw InputError(source, "expected a JSON object (the eval.json document)");
  const io::JsonReader r(source);
  EvalDocument d;
  Reader(j, r, "").read(j, d, "");
  return d;
}
EvalDocument read_eval_json(const std::string& text, const std::string& source) {
  return read_eval_json(io::parse_json(text, source), source);
}
QueryRecord read_query_json(const std::string& text, const std::string& source) {
  const json j = io::parse_json_object(text, source, " (one query's answer)");
  const io::JsonReader r(source);
  QueryRecord q;
  Reader(j, r, "").read(j, q, "");
  return q;
}

}  // namespace radiomap::eval
