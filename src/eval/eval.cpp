// The evaluation protocol of method.md (Table I): queries with ground truth against a store.
#include "radiomap/eval/eval.hpp"
#include "radiomap/angles.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <sstream>

#include "radiomap/error.hpp"
#include "radiomap/eval/eval_json.hpp"
#include "radiomap/eval/store_binding.hpp"
#include "radiomap/interpolate.hpp"
#include "radiomap/io/atomic_file.hpp"
#include "radiomap/io/tum.hpp"
#include "radiomap/maps/store.hpp"
#include "radiomap/statistics.hpp"

namespace fs = std::filesystem;

namespace radiomap::eval {
namespace {

/// Standard normal from two uniforms (Box-Muller): fixed algorithm, identical on every standard library.
double normal(std::mt19937_64& rng) {
  const double u1 = (static_cast<double>(rng() >> 11) + 0.5) / 9007199254740992.0;
  const double u2 = (static_cast<double>(rng() >> 11) + 0.5) / 9007199254740992.0;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

/// [m] the nearest keyframe or fingerprint observed before `before` (+inf: none). A keyframe without a stamp (an
/// unstamped map) is always observed.
double nearest_place_m(const reloc::MapData& map, const Eigen::Vector3d& p, double before, bool horizontal) {
  double best = std::numeric_limits<double>::infinity();
  auto consider = [&](const Eigen::Vector3d& x) {
    best = std::min(best, horizontal ? (x - p).head<2>().norm() : (x - p).norm());
  };
  const bool stamped = map.keyframe_stamps.size() == map.keyframe_poses.size();
  for (std::size_t k = 0; k < map.keyframe_poses.size(); ++k)
    if (!stamped || map.keyframe_stamps[k] < before) consider(map.keyframe_poses[k].translation());
  for (const auto& f : map.fingerprints)
    if (f.stamp < before) consider(f.position_map);
  return best;
}

/// eval.json writes 0 for the median of an empty sample (a stage that never ran).
double median_of(const std::vector<double>& v) { return median(v, 0.0); }

/// The candidate positions of one mode for one query, in rank order.
std::vector<Eigen::Vector3d> positions(const EvalQuery& q, const std::string& mode) {
  std::vector<Eigen::Vector3d> p;
  if (mode == "lidar")
    for (const auto& c : q.result.lidar) p.push_back(c.position_map);
  else if (mode == "wifi") {
    for (const auto& c : q.result.wifi) p.push_back(c.position_map);
    // Rank 1 of the Wi-Fi row is the Wi-Fi position estimate (relocalizer.hpp), the others the fingerprints.
    if (!p.empty() && q.result.wifi_position.valid) p.front() = q.result.wifi_position.position;
  } else if (mode == "fused")
    for (const auto& c : q.result.selection.candidates) p.push_back(c.position_map);
  else if (mode == "fused_selection_only")
    for (const auto& c : q.selection_only.candidates) p.push_back(c.position_map);
  else
    for (const auto& c : q.without_noise_test.candidates) p.push_back(c.position_map);
  return p;
}

ModeStats mode_stats(const std::vector<EvalQuery>& queries, const std::string& mode, int max_rank, double radius,
                     bool horizontal) {
  ModeStats s;
  const std::size_t R = static_cast<std::size_t>(max_rank);
  s.recall_at.assign(R, 0.0);
  std::vector<std::vector<double>> err(R);
  std::size_t on_map = 0;
  double top1_all = 0.0;
  for (const auto& q : queries) {
    const auto p = positions(q, mode);
    const Eigen::Vector3d gt = q.T_map_robot_gt.translation();
    std::size_t first_correct = R;
    for (std::size_t i = 0; i < p.size() && i < R; ++i) {
      const double e = horizontal ? (p[i] - gt).head<2>().norm() : (p[i] - gt).norm();
      err[i].push_back(e);
      if (e <= radius && first_correct == R) first_correct = i;
    }
    if (first_correct == 0) top1_all += 1.0;
    if (!q.on_map) continue;  // no right answer: left out of recall (eval.hpp)
    ++on_map;
    for (std::size_t n = first_correct; n < R; ++n) s.recall_at[n] += 1.0;
  }
  for (auto& v : s.recall_at) v /= static_cast<double>(std::max<std::size_t>(1, on_map));
  s.top1_recall_all = top1_all / static_cast<double>(std::max<std::size_t>(1, queries.size()));
  for (std::size_t i = 0; i < R; ++i) {
    ModeStats::RankError re;
    re.rank = static_cast<int>(i + 1);
    re.count = err[i].size();
    if (!err[i].empty()) {
      double sum = 0, sq = 0;
      re.min = 1e300;
      re.max = 0;
      for (double e : err[i]) {
        sum += e;
        re.min = std::min(re.min, e);
        re.max = std::max(re.max, e);
      }
      re.mean = sum / static_cast<double>(err[i].size());
      for (double e : err[i]) sq += (e - re.mean) * (e - re.mean);
      re.std = std::sqrt(sq / static_cast<double>(err[i].size()));
    }
    s.rank_error.push_back(re);
  }
  s.top1_recall = s.recall_at.empty() ? 0.0 : s.recall_at[0];
  if (!s.rank_error.empty()) {
    s.mean_error_m = s.rank_error[0].mean;
    s.std_error_m = s.rank_error[0].std;
    s.median_error_m = median_of(err[0]);
  }
  return s;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

/// "LiDAR x %, Wi-Fi y %, fused z %": each reported mode's top-1 over every query, those off the map missed.
std::string top1_all_line(const EvalResult& r) {
  std::string o;
  for (const auto& [key, label] : {std::pair{"lidar", "LiDAR"}, {"wifi", "Wi-Fi"}, {"fused", "fused"}}) {
    const auto it = r.modes.find(key);
    if (it == r.modes.end()) continue;
    o += (o.empty() ? "" : ", ") + std::string(label) + " " + fmt("%.1f %%", 100 * it->second.top1_recall_all);
  }
  return o;
}

}  // namespace

double yaw_deg(const Eigen::Isometry3d& T) { return rad_to_deg(yaw_of(T)); }

double yaw_error_deg(const Eigen::Isometry3d& T_gt, const Eigen::Isometry3d& T_est) {
  double d = yaw_deg(T_est) - yaw_deg(T_gt);
  while (d > 180.0) d -= 360.0;
  while (d < -180.0) d += 360.0;
  return std::abs(d);
}

void summarize(EvalResult& r) {
  const EvalConfig& cfg = r.config;
  r.num_queries = r.queries.size();
  r.off_map_queries = 0;
  for (const auto& q : r.queries) r.off_map_queries += q.on_map ? 0 : 1;
  r.modes.clear();
  std::vector<const char*> modes;
  if (r.kind == RunKind::kLidarWifi) modes = {"lidar", "wifi", "fused", "fused_no_noise_test", "fused_selection_only"};
  if (r.kind == RunKind::kLidar) modes = {"lidar", "fused", "fused_no_noise_test", "fused_selection_only"};
  if (r.kind == RunKind::kWifi) modes = {"wifi", "fused"};
  for (const char* m : modes) r.modes[m] = mode_stats(r.queries, m, cfg.max_rank, cfg.correct_radius_m, cfg.horizontal);
  std::vector<double> te, ye, tt, sd, sl, sw, ss, sv, sr;
  std::size_t with_pose = 0, converged = 0;
  for (const auto& q : r.queries) {
    tt.push_back(q.result.time_ms.total);
    sd.push_back(q.result.time_ms.descriptor);
    sl.push_back(q.result.time_ms.lidar_search);
    sw.push_back(q.result.time_ms.wifi_search);
    ss.push_back(q.result.time_ms.selection);
    sv.push_back(q.result.time_ms.verification);
    sr.push_back(q.result.time_ms.registration);
    if (!q.result.has_pose) continue;
    ++with_pose;
    converged += q.result.registration.converged;
    const Eigen::Vector3d d = q.result.registration.T_map_robot.translation() - q.T_map_robot_gt.translation();
    te.push_back(cfg.horizontal ? d.head<2>().norm() : d.norm());
    ye.push_back(yaw_error_deg(q.T_map_robot_gt, q.result.registration.T_map_robot));
  }
  auto stat = [](const std::vector<double>& v) {
    EvalResult::Stat s;
    if (v.empty()) return s;
    double sum = 0;
    for (double x : v) {
      sum += x;
      s.max = std::max(s.max, x);
    }
    s.mean = sum / static_cast<double>(v.size());
    s.median = median_of(v);
    return s;
  };
  r.translation_error_m = stat(te);
  r.yaw_error_deg = stat(ye);
  r.converged_fraction = with_pose ? static_cast<double>(converged) / static_cast<double>(with_pose) : 0.0;
  r.timing_median_ms = median_of(tt);
  r.timing_max_ms = tt.empty() ? 0.0 : *std::max_element(tt.begin(), tt.end());
  r.stage_median_ms.descriptor = median_of(sd);
  r.stage_median_ms.lidar_search = median_of(sl);
  r.stage_median_ms.wifi_search = median_of(sw);
  r.stage_median_ms.selection = median_of(ss);
  r.stage_median_ms.verification = median_of(sv);
  r.stage_median_ms.registration = median_of(sr);
  r.stage_median_ms.total = r.timing_median_ms;
}

EvalResult evaluate_queries(const reloc::Relocalizer& engine, const std::vector<EvalInput>& inputs,
                            const EvalConfig& cfg, const ProgressFn& progress, RunKind kind) {
  if (cfg.max_rank < 1) throw UsageError("EvalConfig::max_rank must be >= 1");
  if (cfg.noise_fraction < 0 || cfg.noise_fraction > 1)
    throw UsageError("EvalConfig::noise_fraction must be in [0, 1]");
  if (cfg.lidar_noise_var < 0) throw UsageError("EvalConfig::lidar_noise_var must be >= 0");
  EvalResult r;
  r.config = cfg;
  r.kind = kind;
  std::mt19937_64 rng(cfg.seed);
  const LidarModel& model = engine.map().lidar_model;
  const double max_r = model.max_range_m, min_r = model.min_range_m;
  const double sigma = std::sqrt(cfg.lidar_noise_var);
  const reloc::MapData& map = engine.map();
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const EvalInput& in = inputs[i];
    EvalQuery q;
    q.index = in.index;
    q.stamp = in.stamp;
    q.scan_file = in.scan_file;
    q.T_map_robot_gt = in.T_map_robot_gt;
    q.nearest_place_m = nearest_place_m(map, in.T_map_robot_gt.translation(), in.map_before_stamp, cfg.horizontal);
    q.on_map = q.nearest_place_m <= cfg.correct_radius_m;
    // One draw per query, in order, whatever the fraction: the degraded set is a prefix-stable function of seed.
    const double u = static_cast<double>(rng() >> 11) / 9007199254740992.0;
    reloc::QueryOptions opt;
    opt.map_before_stamp = in.map_before_stamp;
    if (!in.has_lidar) {  // a Wi-Fi-only query: nothing to degrade, no LiDAR stage
      q.result = engine.query_wifi(in.wifi, opt);
      q.without_noise_test = q.result.selection;
      q.selection_only = q.result.selection;
      r.queries.push_back(std::move(q));
      report_progress(progress, "eval", i + 1, inputs.size());
      continue;
    }
    q.degraded = cfg.noise_fraction > 0 && sigma > 0 && u < cfg.noise_fraction;
    // Projected once: the query, the "no noise test" re-run and the degradation all use this image.
    const auto t_proj = std::chrono::steady_clock::now();
    RangeImage img = engine.extractor().project(in.scan);
    const double proj_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_proj).count();
    if (q.degraded) {
      for (float& v : img.range) {
        if (v < 0.0f) continue;
        const double n = v / max_r + sigma * normal(rng);
        v = static_cast<float>(std::clamp(n, min_r / max_r, 1.0) * max_r);
      }
      q.result = engine.query(img, reloc::range_image_points(img, model), in.wifi, opt);
    } else {
      q.result = engine.query(img, in.scan.points, in.wifi, opt);  // = query(scan, wifi), projection timed above
      q.result.time_ms.descriptor += proj_ms;
      q.result.time_ms.total += proj_ms;
    }
    const bool weak = engine.config().use_weak_test && q.result.weak.weak;
    const bool noisy = engine.config().use_noise_test && q.result.noise.noisy;
    q.without_noise_test = engine.reselect(q.result, img, in.wifi, false, weak);
    q.selection_only = engine.reselect(q.result, noisy, weak);
    r.queries.push_back(std::move(q));
    report_progress(progress, "eval", i + 1, inputs.size());
  }
  summarize(r);
  return r;
}

EvalResult evaluate(const maps::Store& store, const std::string& queries_dir, const EvalConfig& cfg,
                    const ProgressFn& progress) {
  EvalConfig c = cfg;
  c.reloc.report_k = std::max<std::size_t>(c.reloc.report_k, static_cast<std::size_t>(std::max(1, cfg.max_rank)));
  const QuerySet set = load_query_set(queries_dir, cfg.query_stride);
  // A self-query protocol matches each query against the map as it was before it: the map cloud is rebuilt from
  // the keyframe clouds with their stamps (store_binding.hpp).
  BindOptions bind;
  bind.stamped_map_cloud = !set.protocol.name.empty();
  const reloc::Relocalizer engine(map_data_from_store(store, c.extractor, c.extractor_params, bind), c.reloc);
  EvalResult r = evaluate_queries(engine, set.inputs, c, progress, set.kind);
  r.protocol = set.protocol;
  r.store = store.dir();
  r.queries_dir = queries_dir;
  return r;
}

std::string eval_table_markdown(const EvalResult& r) {
  std::ostringstream o;
  o << "| | top-1 recall | mean error | std error | median error | recall@5 | recall@10 |\n";
  o << "|---|---|---|---|---|---|---|\n";
  std::vector<std::pair<const char*, const char*>> rows = {{"lidar", "LiDAR-based"},
                                                           {"wifi", "Wi-Fi-based"},
                                                           {"fused", "LiDAR + Wi-Fi"},
                                                           {"fused_no_noise_test", "LiDAR + Wi-Fi, no noise test"},
                                                           {"fused_selection_only", "LiDAR + Wi-Fi, selection only"}};
  if (r.kind == RunKind::kLidar)
    rows = {{"lidar", "LiDAR descriptor (K_l)"},
            {"fused", "LiDAR, verified (the engine)"},
            {"fused_no_noise_test", "LiDAR, verified, no noise test"}};
  if (r.kind == RunKind::kWifi) rows = {{"wifi", "Wi-Fi-based"}};
  for (const auto& [key, label] : rows) {
    const auto it = r.modes.find(key);
    if (it == r.modes.end()) continue;
    const ModeStats& s = it->second;
    auto rec = [&](std::size_t n) { return n <= s.recall_at.size() ? fmt("%.1f %%", 100 * s.recall_at[n - 1]) : "-"; };
    o << "| " << label << " | " << fmt("%.1f %%", 100 * s.top1_recall) << " | " << fmt("%.2f m", s.mean_error_m)
      << " | " << fmt("%.2f m", s.std_error_m) << " | " << fmt("%.2f m", s.median_error_m) << " | " << rec(5) << " | "
      << rec(10) << " |\n";
  }
  o << "\n" << r.num_queries << " queries";
  if (r.kind != RunKind::kLidarWifi) o << " (" << run_kind_name(r.kind) << "-only run)";
  if (r.off_map_queries > 0)
    o << ", " << r.off_map_queries << " of them off the map (no map place within "
      << fmt("%.1f", r.config.correct_radius_m) << " m of the truth: left out of recall, counted in the errors; top-1 "
      << "over every query: " << top1_all_line(r) << ")";
  if (!r.protocol.name.empty())
    o << ", protocol " << r.protocol.name << " (each against the map before its last "
      << r.protocol.exclude_recent_frames << " frames)";
  o << ", correct within " << fmt("%.1f", r.config.correct_radius_m) << " m"
    << (r.config.horizontal ? " (horizontal)" : "");
  if (r.config.noise_fraction > 0)
    o << ", noise variance " << fmt("%g", r.config.lidar_noise_var) << " on "
      << fmt("%.0f", 100 * r.config.noise_fraction) << " % of the scans";
  if (r.kind != RunKind::kWifi)
    o << ". Registration: translation error median " << fmt("%.3f", r.translation_error_m.median)
      << " m, yaw error median " << fmt("%.2f", r.yaw_error_deg.median) << " deg, converged "
      << fmt("%.1f", 100 * r.converged_fraction) << " %";
  o << ". Query time median " << fmt("%.1f", r.timing_median_ms) << " ms.\n";
  return o.str();
}

EvalTrajectories eval_trajectories(const EvalResult& r) {
  EvalTrajectories t;
  for (const auto& q : r.queries) {
    if (!t.ground_truth.empty() && !(q.stamp > t.ground_truth.back().stamp)) {
      ++t.repeated_stamps;  // a second query on the same LiDAR frame: TUM stamps must increase
      continue;
    }
    t.ground_truth.push_back({q.stamp, q.T_map_robot_gt});
    if (q.result.has_pose) t.estimates.push_back({q.stamp, q.result.registration.T_map_robot});
  }
  return t;
}

std::string eval_queries_csv(const EvalResult& r) {
  std::ostringstream o;
  o << "index,stamp_s,branch,has_pose,correct,error_m,registration_error_m,yaw_error_deg,time_ms,degraded,on_map,"
       "scan_file\n";
  for (const auto& q : r.queries) {
    const Eigen::Vector3d gt = q.T_map_robot_gt.translation();
    const bool has_candidate = !q.result.selection.candidates.empty();
    const double err = has_candidate ? (q.result.selection.candidates.front().position_map - gt).norm() : 0.0;
    o << q.index << ',' << fmt("%.9f", q.stamp) << ',' << reloc::branch_name(q.result.selection.branch) << ','
      << (q.result.has_pose ? 1 : 0) << ',' << (has_candidate && err <= r.config.correct_radius_m ? 1 : 0) << ','
      << (has_candidate ? fmt("%.6f", err) : "") << ',';
    if (q.result.has_pose)
      o << fmt("%.6f", (q.result.registration.T_map_robot.translation() - gt).norm()) << ','
        << fmt("%.4f", yaw_error_deg(q.T_map_robot_gt, q.result.registration.T_map_robot));
    else
      o << ',';
    o << ',' << fmt("%.3f", q.result.time_ms.total) << ',' << (q.degraded ? 1 : 0) << ',' << (q.on_map ? 1 : 0) << ','
      << q.scan_file << '\n';
  }
  return o.str();
}

void write_eval_outputs(const EvalResult& r, const std::string& out_dir) {
  const fs::path dir(out_dir);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw IoError("cannot create " + out_dir + ": " + ec.message());
  std::ostringstream csv;
  csv << "mode,rank,recall_at,mean_error_m,std_error_m,min_error_m,max_error_m,count\n";
  for (const auto& [name, s] : r.modes)
    for (std::size_t i = 0; i < s.rank_error.size(); ++i) {
      const auto& e = s.rank_error[i];
      csv << name << ',' << e.rank << ',' << fmt("%.6f", s.recall_at[i]) << ',' << fmt("%.6f", e.mean) << ','
          << fmt("%.6f", e.std) << ',' << fmt("%.6f", e.min) << ',' << fmt("%.6f", e.max) << ',' << e.count << '\n';
    }
  // All three are rendered first, then published; a failure leaves no partial file under the final names.
  const std::string js = eval_to_json(r), md = eval_table_markdown(r), qcsv = eval_queries_csv(r);
  // TUM files for evo and other trajectory tools (`evo_ape tum ground_truth.tum estimates.tum`).
  const EvalTrajectories tr = eval_trajectories(r);
  const std::string what = "radiomap eval of " + r.queries_dir + " against " + r.store;
  io::publish_file((dir / "estimates.tum").string(), [&](const std::string& tmp) {
    io::write_tum(tmp, tr.estimates, what + ": the fused, registered pose of every query that has one");
  });
  io::publish_file((dir / "ground_truth.tum").string(), [&](const std::string& tmp) {
    io::write_tum(tmp, tr.ground_truth, what + ": the ground truth of every query, at the same stamps");
  });
  io::write_file_atomic((dir / "queries.csv").string(), qcsv);
  io::write_file_atomic((dir / "eval.csv").string(), csv.str());
  io::write_file_atomic((dir / "table.md").string(), md);
  io::write_file_atomic((dir / "eval.json").string(), js);
}

}  // namespace radiomap::eval
