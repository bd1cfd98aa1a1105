// The survey report's content: the summary, the AP inventory, the radio figures, coverage gaps, 3D views and the
// relocalization section (Table I of the paper), as a Document; and the writer of the whole output folder.
#include "radiomap/report/report.hpp"

#include "format.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "radiomap/check/output_dir.hpp"
#include "radiomap/error.hpp"
#include "radiomap/eval/eval_json.hpp"
#include "radiomap/maps/store.hpp"

namespace radiomap::report {
namespace {

using nlohmann::json;

using detail::fixed;

/// "lo .. hi m", or "v m" when the two print the same (a flat extent).
std::string range_text(double lo, double hi, int prec) {
  const std::string a = fixed(lo, prec), b = fixed(hi, prec);
  return a == b ? a + " m" : a + " .. " + b + " m";
}
std::string percent(double fraction) { return std::isfinite(fraction) ? fixed(100.0 * fraction, 1) + " %" : "n/a"; }

std::string duration_text(double s) {
  const long total = std::lround(s);
  const long h = total / 3600, m = (total % 3600) / 60, sec = total % 60;
  std::string out;
  if (h) out += std::to_string(h) + " h ";
  if (h || m) out += std::to_string(m) + " min ";
  out += std::to_string(sec) + " s (" + fixed(s, 1) + " s)";
  return out;
}

/// "2.4 GHz (channels 1, 6, 11; 12 APs), 5 GHz (channels 36, 44; 3 APs)" from the APs' channels.
std::string wifi_bands(const std::vector<maps::ApInfo>& aps) {
  std::map<std::string, std::pair<std::set<int>, std::size_t>> bands;
  std::size_t unknown = 0;
  for (const auto& a : aps) {
    if (a.channel <= 0) {
      ++unknown;
      continue;
    }
    auto& b = bands[a.channel <= 14 ? "2.4 GHz" : "5 GHz"];
    b.first.insert(a.channel);
    ++b.second;
  }
  std::string out;
  for (const auto& [name, b] : bands) {
    std::string ch;
    for (int c : b.first) ch += (ch.empty() ? "" : ", ") + std::to_string(c);
    out += (out.empty() ? "" : "; ") + name + " (channels " + ch + "; " + std::to_string(b.second) + " APs)";
  }
  if (unknown)
    out += (out.empty() ? "" : "; ") + std::to_string(unknown) +
           " transmitters on channel 0 (Bluetooth LE advertisers, or an unknown channel)";
  return out.empty() ? "n/a" : out;
}

const char* const kModeKeys[] = {"lidar", "wifi", "fused"};
const char* const kModeNames[] = {"LiDAR-based", "Wi-Fi-based", "LiDAR + Wi-Fi"};

Section relocalization_section(const eval::EvalDocument& eval, const std::vector<Figure>& figures,
                               const ReportConfig& cfg, const std::string& source) {
  auto need = [&](const auto& field, const std::string& path) -> const auto& {
    return eval::require(field, source, path);
  };
  // A number the report prints: present (NaN when null, printed "n/a").
  auto num = [&](const std::optional<double>& field, const std::string& path) { return need(field, path); };
  const auto& queries = need(eval.queries, "queries");
  Section s{"relocalization", "Relocalization", {}};
  std::string intro = "Evaluation of " + std::to_string(queries.size()) + " queries";
  if (eval.queries_dir) intro += " from " + *eval.queries_dir;
  intro += ". A candidate is correct when it lies within ";
  const std::optional<eval::EvalConfigRecord>& config = eval.config;
  const double radius = config && config->correct_radius_m ? *config->correct_radius_m : NAN;
  intro += (std::isfinite(radius) ? fixed(radius, 1) : std::string("the configured radius")) +
           " m of the query's ground-truth position (the paper's protocol).";
  if (config && config->noise_fraction && *config->noise_fraction > 0) {
    intro += " Degradation test: range-image noise of variance ";
    if (config->lidar_noise_var && !std::isnan(*config->lidar_noise_var)) intro += fixed(*config->lidar_noise_var, 4);
    intro += " on " + percent(*config->noise_fraction) + " of the query scans.";
  }
  s.blocks.push_back(Block::paragraph(intro));

  const auto& modes = need(eval.modes, "modes");
  // Table I: top-1 recall, mean and std of the top-1 error per mode.
  Table t1;
  t1.caption = "Table I. Top-1 relocalization: recall, mean / std / median distance to the ground truth";
  t1.header = {"Method", "Top-1 recall", "Mean error [m]", "Std error [m]", "Median error [m]"};
  t1.numeric = {false, true, true, true, true};
  Table tn;
  tn.caption = "Recall@N: fraction of the queries on the map with a correct candidate among the first N";
  tn.header = {"Method"};
  tn.numeric = {false};
  for (int n : cfg.recall_ranks) {
    tn.header.push_back("N=" + std::to_string(n));
    tn.numeric.push_back(true);
  }
  for (int m = 0; m < 3; ++m) {
    const auto it = modes.find(kModeKeys[m]);
    if (it == modes.end()) continue;
    const eval::ModeRecord& mode = it->second;
    const std::string path = std::string("modes.") + kModeKeys[m];
    const std::vector<double>* at = mode.recall_at ? &*mode.recall_at : nullptr;
    double recall = NAN;
    if (mode.top1_recall && !std::isnan(*mode.top1_recall))
      recall = *mode.top1_recall;
    else if (at && !at->empty() && !std::isnan((*at)[0]))
      recall = (*at)[0];
    t1.rows.push_back({kModeNames[m], percent(recall), fixed(num(mode.mean_error_m, path + ".mean_error_m"), 2),
                       fixed(num(mode.std_error_m, path + ".std_error_m"), 2),
                       fixed(num(mode.median_error_m, path + ".median_error_m"), 2)});
    std::vector<std::string> row = {kModeNames[m]};
    for (int n : cfg.recall_ranks) {
      const bool have = at && static_cast<int>(at->size()) >= n && !std::isnan((*at)[n - 1]);
      row.push_back(have ? percent((*at)[n - 1]) : "n/a");
    }
    tn.rows.push_back(std::move(row));
  }
  s.blocks.push_back(Block::table_of(std::move(t1)));
  s.blocks.push_back(Block::table_of(std::move(tn)));

  std::vector<std::pair<std::string, std::string>> kv;
  if (eval.off_map_queries && *eval.off_map_queries > 0) {
    std::string v = std::to_string(*eval.off_map_queries) + " of " + std::to_string(queries.size()) +
                    " (no map place within the correct radius of the truth: left out of recall, in the errors)";
    const auto it = modes.find("fused");
    if (it != modes.end() && it->second.top1_recall_all && !std::isnan(*it->second.top1_recall_all))
      v += "; fused top-1 over every query " + percent(*it->second.top1_recall_all);
    kv.push_back({"Queries off the map", v});
  }
  if (eval.registration) {
    const eval::RegistrationSummaryRecord& reg = *eval.registration;
    auto stat = [&](const std::optional<eval::StatRecord>& o, const char* key, const char* unit, int prec) {
      if (!o) return std::string("n/a");
      const std::string p = std::string("registration.") + key;
      return "mean " + fixed(num(o->mean, p + ".mean"), prec) + " " + unit + ", median " +
             fixed(num(o->median, p + ".median"), prec) + " " + unit + ", max " + fixed(num(o->max, p + ".max"), prec) +
             " " + unit;
    };
    kv.push_back({"Registration translation error", stat(reg.translation_error_m, "translation_error_m", "m", 3)});
    kv.push_back({"Registration yaw error", stat(reg.yaw_error_deg, "yaw_error_deg", "deg", 2)});
    if (reg.converged_fraction && !std::isnan(*reg.converged_fraction))
      kv.push_back({"Registrations converged", percent(*reg.converged_fraction)});
  }
  if (eval.timing_ms) {
    kv.push_back({"Time per query (timing)", "median " + fixed(num(eval.timing_ms->median, "timing_ms.median"), 1) +
                                                 " ms, max " + fixed(num(eval.timing_ms->max, "timing_ms.max"), 1) +
                                                 " ms"});
  }
  if (!kv.empty()) s.blocks.push_back(Block::key_values(std::move(kv)));

  for (const auto& f : figures) s.blocks.push_back(Block::figure_of(f.image_path, f.caption, f.text_cap_px));

  // The queries whose fused top-1 is wrong.
  Table wrong;
  wrong.header = {"Query", "Scan", "Fused error [m]", "Branch", "Reason"};
  wrong.numeric = {true, false, true, false, false};
  std::size_t n_wrong = 0;
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const eval::QueryRecord& q = queries[i];
    const eval::FusedRecord* fused = q.fused ? &*q.fused : nullptr;
    if (fused && fused->correct && *fused->correct) continue;
    ++n_wrong;
    if (wrong.rows.size() >= cfg.max_failed_query_rows) continue;
    const bool has_error = fused && fused->error_m && !std::isnan(*fused->error_m);
    wrong.rows.push_back({q.index ? std::to_string(*q.index) : std::to_string(i), q.scan_file.value_or(""),
                          has_error ? fixed(*fused->error_m, 2) : "n/a", fused ? fused->branch : std::string(),
                          fused ? fused->reason : "no fused candidate"});
  }
  wrong.caption = "Queries whose fused top-1 is wrong: " + std::to_string(n_wrong) + " of " +
                  std::to_string(queries.size()) +
                  (n_wrong > wrong.rows.size() ? " (first " + std::to_string(wrong.rows.size()) + " listed)" : "");
  if (n_wrong > 0)
    s.blocks.push_back(Block::table_of(std::move(wrong)));
  else
    s.blocks.push_back(Block::paragraph("Every query's fused top-1 is correct."));
  return s;
}

}  // namespace

SurveySummary summarize_survey(const Trajectory& trajectory, const std::vector<maps::Keyframe>& keyframes,
                               const std::vector<Fingerprint>& fingerprints, std::size_t num_aps) {
  SurveySummary s;
  s.trajectory_poses = trajectory.size();
  s.lidar_frames = keyframes.size();
  s.wifi_scans = fingerprints.size();
  s.aps = num_aps;
  bool any = false;
  auto grow = [&](const Eigen::Vector3d& p) {
    if (!any) {
      s.extent_min = s.extent_max = p;
      any = true;
    }
    s.extent_min = s.extent_min.cwiseMin(p);
    s.extent_max = s.extent_max.cwiseMax(p);
  };
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    grow(trajectory[i].T_map_robot.translation());
    if (i > 0)
      s.length_m += (trajectory[i].T_map_robot.translation() - trajectory[i - 1].T_map_robot.translation()).norm();
  }
  if (trajectory.size() >= 2) s.duration_s = trajectory.back().stamp - trajectory.front().stamp;
  for (const auto& f : fingerprints) grow(f.position_map);
  std::set<std::uint32_t> sessions;
  for (const auto& k : keyframes) sessions.insert(k.session);
  for (const auto& f : fingerprints) sessions.insert(f.session);
  s.runs = sessions.size();
  if (!trajectory.empty()) s.survey_date = survey_date_text(trajectory.front().stamp, trajectory.back().stamp);
  return s;
}

namespace {
std::string utc(std::time_t t, const char* format) {
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, format, &tm);
  return buf;
}
}  // namespace

std::string survey_date_text(double first_s, double last_s) {
  if (!(first_s >= 946684800.0 && last_s < 32503680000.0))  // 2000-01-01 .. 3000-01-01: Unix times
    return "relative stamps t = " + fixed(first_s, 1) + " .. " + fixed(last_s, 1) + " s (no calendar date in the data)";
  const auto a = static_cast<std::time_t>(std::floor(first_s)), b = static_cast<std::time_t>(std::floor(last_s));
  return utc(a, "%Y-%m-%d %H:%M") + " .. " +
         (utc(a, "%Y-%m-%d") == utc(b, "%Y-%m-%d") ? utc(b, "%H:%M") : utc(b, "%Y-%m-%d %H:%M")) + " UTC";
}

std::string report_date(const std::string& option) {
  if (!option.empty()) {
    int y = 0, m = 0, d = 0;
    char tail = 0;
    if (std::sscanf(option.c_str(), "%4d-%2d-%2d%c", &y, &m, &d, &tail) != 3 || option.size() != 10 || m < 1 ||
        m > 12 || d < 1 || d > 31)
      throw UsageError("--date '" + option + "': expected YYYY-MM-DD");
    return option;
  }
  const char* env = std::getenv("SOURCE_DATE_EPOCH");
  if (!env || !*env) return "";
  char* end = nullptr;
  const long long t = std::strtoll(env, &end, 10);
  if (*end != '\0' || t < 0) throw UsageError(std::string("SOURCE_DATE_EPOCH '") + env + "': expected a Unix time");
  return utc(static_cast<std::time_t>(t), "%Y-%m-%d") + " (SOURCE_DATE_EPOCH)";
}

Document build_report_document(const SurveySummary& survey, const std::vector<maps::ApInfo>& aps_in,
                               const eval::EvalDocument* eval, const ReportFigures& figures, const ReportConfig& cfg,
                               const std::string& eval_source) {
  Document doc;
  doc.title = cfg.title;
  doc.subtitle = "Store " + survey.store_dir + " (version " + std::to_string(survey.store_version) + ")";

  // 1. Site and survey summary.
  Section sum{"summary", "Site and survey summary", {}};
  const Eigen::Vector3d size = survey.extent_max - survey.extent_min;
  sum.blocks.push_back(Block::key_values({
      {"Store", survey.store_dir},
      {"Store version",
       std::to_string(survey.store_version) + " (schema " + std::to_string(survey.schema_version) + ")"},
      {"Survey length", fixed(survey.length_m, 1) + " m"},
      {"Survey duration", duration_text(survey.duration_s)},
      {"Runs (survey sessions)", std::to_string(survey.runs)},
      {"Trajectory poses", std::to_string(survey.trajectory_poses)},
      {"LiDAR frames (keyframes)", std::to_string(survey.lidar_frames)},
      {"Wi-Fi scans (fingerprints)", std::to_string(survey.wifi_scans)},
      {"Access points", std::to_string(survey.aps)},
      {"Map extent (map frame)",
       "x " + range_text(survey.extent_min.x(), survey.extent_max.x(), 1) + ", y " +
           range_text(survey.extent_min.y(), survey.extent_max.y(), 1) + ", z " +
           range_text(survey.extent_min.z(), survey.extent_max.z(), 1) +
           (fixed(size.z(), 1) == "0.0"
                ? " (" + fixed(size.x(), 1) + " x " + fixed(size.y(), 1) + " m, one level)"
                : " (" + fixed(size.x(), 1) + " x " + fixed(size.y(), 1) + " x " + fixed(size.z(), 1) + " m)")},
      {"LiDAR descriptor", survey.extractor.empty() ? "n/a" : survey.extractor},
      {"LiDAR scanner", survey.lidar_model.empty() ? "n/a" : survey.lidar_model},
      {"Wi-Fi bands", wifi_bands(aps_in)},
      {"Survey date", survey.survey_date.empty() ? "n/a" : survey.survey_date},
      {"Report date",
       cfg.report_date.empty() ? "not given (radiomap report --date, or SOURCE_DATE_EPOCH)" : cfg.report_date},
  }));
  for (const auto& n : figures.notes) sum.blocks.push_back(Block::paragraph("Note: " + n));
  doc.sections.push_back(std::move(sum));

  // 2. AP inventory, strongest first (ties by MAC: a fixed order).
  std::vector<maps::ApInfo> aps = aps_in;
  std::sort(aps.begin(), aps.end(), [](const maps::ApInfo& a, const maps::ApInfo& b) {
    return a.strongest_rssi_dbm != b.strongest_rssi_dbm ? a.strongest_rssi_dbm > b.strongest_rssi_dbm : a.mac < b.mac;
  });
  Section inv{"aps", "Access point inventory", {}};
  Table t;
  t.header = {"MAC",        "SSID", "Channel", "Times heard", "Strongest RSSI [dBm]", "Estimated position x, y, z [m]",
              "1-sigma [m]"};
  t.numeric = {false, false, true, true, true, false, true};
  for (std::size_t i = 0; i < aps.size() && i < cfg.max_ap_rows; ++i) {
    const auto& a = aps[i];
    const auto& p = a.position_map;
    t.rows.push_back({format_mac(a.mac), a.ssid.empty() ? "(hidden)" : a.ssid,
                      a.channel > 0 ? std::to_string(a.channel) : "?", std::to_string(a.times_heard),
                      std::to_string(a.strongest_rssi_dbm),
                      a.position_valid ? fixed(p.x(), 1) + ", " + fixed(p.y(), 1) + ", " + fixed(p.z(), 1)
                                       : "not estimated (too few scans)",
                      a.position_valid ? fixed(a.position_sigma_m, 1) : "-"});
  }
  t.caption = std::to_string(aps.size()) + " access points" +
              (aps.size() > t.rows.size() ? " (the " + std::to_string(t.rows.size()) + " strongest listed)" : "");
  inv.blocks.push_back(Block::table_of(std::move(t)));
  doc.sections.push_back(std::move(inv));

  // 3. Heatmaps.
  Section heat{"heatmaps", "Radio heatmaps", {}};
  heat.blocks.push_back(Block::paragraph(
      "RSSI interpolated inside the mapped free space only (never through walls nor into unsurveyed space), over the "
      "map's top-down view with the survey trajectory."));
  for (const auto& f : figures.heatmaps)
    heat.blocks.push_back(Block::figure_of(f.image_path, f.caption, f.text_cap_px));
  if (figures.heatmaps.empty()) heat.blocks.push_back(Block::paragraph("No heatmap was rendered."));
  doc.sections.push_back(std::move(heat));

  // 3b. One page per AP.
  if (!figures.ap_pages.empty()) {
    Section pages{"ap_pages", "Access points one by one", {}};
    pages.blocks.push_back(Block::paragraph(
        "Each AP's own RSSI heatmap (inside the mapped free space, where its fingerprints reach), how often it was "
        "heard, and its estimated position with its uncertainty; most heard first." +
        (figures.ap_pages_cut ? " " + std::to_string(figures.ap_pages_cut) + " less-heard APs have no page here."
                              : "")));
    for (const auto& f : figures.ap_pages)
      pages.blocks.push_back(Block::figure_of(f.image_path, f.caption, f.text_cap_px));
    doc.sections.push_back(std::move(pages));
  }

  // 4. Coverage gaps.
  Section gaps{"coverage", "Coverage gaps", {}};
  for (const auto& f : figures.coverage)
    gaps.blocks.push_back(Block::figure_of(f.image_path, f.caption, f.text_cap_px));
  if (figures.gaps_listed) {
    double total = 0.0;
    Table g;
    double not_measured = 0.0, weak = 0.0, few = 0.0;
    g.header = {"Gap",
                "Area [m2]",
                "Not measured [m2]",
                "Measured weak [m2]",
                "Too few APs [m2]",
                "Centroid x, y [m]",
                "Bounding box [m]",
                "Main reason"};
    g.numeric = {true, true, true, true, true, false, false, false};
    for (std::size_t i = 0; i < figures.gaps.size(); ++i) {
      const auto& gp = figures.gaps[i];
      total += gp.area_m2;
      not_measured += gp.not_measured_m2;
      weak += gp.measured_weak_m2;
      few += gp.few_aps_m2;
      g.rows.push_back({std::to_string(i + 1), fixed(gp.area_m2, 1), fixed(gp.not_measured_m2, 1),
                        fixed(gp.measured_weak_m2, 1), fixed(gp.few_aps_m2, 1),
                        fixed(gp.centroid.x(), 1) + ", " + fixed(gp.centroid.y(), 1),
                        "x " + fixed(gp.bbox_min.x(), 1) + " .. " + fixed(gp.bbox_max.x(), 1) + ", y " +
                            fixed(gp.bbox_min.y(), 1) + " .. " + fixed(gp.bbox_max.y(), 1),
                        gp.reason});
    }
    g.caption = std::to_string(figures.gaps.size()) + " coverage gaps, " + fixed(total, 1) +
                " m2 in total: " + fixed(not_measured, 1) +
                " m2 not measured (no fingerprint within reach: survey there again), " + fixed(weak, 1) +
                " m2 measured weak (below the level: move or add an AP), " + fixed(few, 1) + " m2 with too few APs";
    if (figures.gaps.empty())
      gaps.blocks.push_back(Block::paragraph("No coverage gap: every part of the mapped free space is covered."));
    else
      gaps.blocks.push_back(Block::table_of(std::move(g)));
  } else {
    gaps.blocks.push_back(Block::paragraph("The renderer gave no list of coverage gaps for this store."));
  }
  doc.sections.push_back(std::move(gaps));

  // 4b. Requirements profile.
  if (figures.requirements) {
    const radio::RequirementsResult& q = *figures.requirements;
    const radio::RequirementsProfile& p = q.profile;
    Section req{"requirements", "Requirements: " + p.name + " (" + (q.passed ? "PASS" : "FAIL") + ")", {}};
    std::string crit;
    const auto add = [&](const std::string& c) { crit += (crit.empty() ? "" : "; ") + c; };
    if (!std::isnan(p.min_rssi_dbm)) add("strongest AP >= " + fixed(p.min_rssi_dbm, 0) + " dBm");
    if (!std::isnan(p.min_second_rssi_dbm)) add("second AP >= " + fixed(p.min_second_rssi_dbm, 0) + " dBm");
    if (p.min_aps > 0) add(std::to_string(p.min_aps) + " APs >= " + fixed(p.aps_rssi_dbm, 0) + " dBm");
    req.blocks.push_back(Block::paragraph(
        (p.description.empty() ? std::string() : p.description + " ") + "Criteria: " + crit + ". " +
        (q.passed ? "PASS" : "FAIL") + ": " + fixed(100.0 * q.passing_share(), 1) + " % of the measured free space (" +
        fixed(q.measured_m2, 1) + " m2) meets every criterion; required " + fixed(100.0 * p.min_area_share, 1) +
        " %. Not measured (no fingerprint within reach; neither passes nor fails): " + fixed(q.not_measured_m2, 1) +
        " m2."));
    Table share;
    share.header = {"Criterion", "Met [m2]", "Met [%]"};
    share.numeric = {false, true, true};
    const auto row = [&](const std::string& name, double ok) {
      if (std::isnan(ok)) return;
      share.rows.push_back({name, fixed(ok, 1), fixed(q.measured_m2 > 0 ? 100.0 * ok / q.measured_m2 : 0.0, 1)});
    };
    row("strongest AP", q.rssi_ok_m2);
    row("second AP", q.second_ok_m2);
    row("AP count", q.aps_ok_m2);
    row("all criteria", q.passing_m2);
    share.caption = "The measured free space meeting each criterion.";
    req.blocks.push_back(Block::table_of(std::move(share)));
    if (q.failing.empty()) {
      req.blocks.push_back(Block::paragraph("No failing area: every measured place meets the profile."));
    } else {
      Table areas;
      areas.header = {"Area",
                      "Area [m2]",
                      "Weak [m2]",
                      "No second AP [m2]",
                      "Too few APs [m2]",
                      "Centroid x, y [m]",
                      "Bounding box [m]",
                      "Verdict"};
      areas.numeric = {true, true, true, true, true, false, false, false};
      const std::size_t n = std::min(q.failing.size(), cfg.max_requirement_rows);
      for (std::size_t i = 0; i < n; ++i) {
        const auto& a = q.failing[i];
        areas.rows.push_back({std::to_string(i + 1), fixed(a.area_m2, 1), fixed(a.weak_m2, 1), fixed(a.no_second_m2, 1),
                              fixed(a.few_aps_m2, 1), fixed(a.centroid.x(), 1) + ", " + fixed(a.centroid.y(), 1),
                              "x " + fixed(a.bbox_min.x(), 1) + " .. " + fixed(a.bbox_max.x(), 1) + ", y " +
                                  fixed(a.bbox_min.y(), 1) + " .. " + fixed(a.bbox_max.y(), 1),
                              "FAIL"});
      }
      areas.caption = std::to_string(q.failing.size()) +
                      " failing areas (connected measured places that miss a criterion)" +
                      (n < q.failing.size() ? ", the " + std::to_string(n) + " largest listed" : "") + ".";
      req.blocks.push_back(Block::table_of(std::move(areas)));
    }
    doc.sections.push_back(std::move(req));
  }

  // 5. 3D views.
  Section views{"views", "3D views", {}};
  for (const auto& f : figures.views_3d)
    views.blocks.push_back(Block::figure_of(f.image_path, f.caption, f.text_cap_px));
  if (figures.views_3d.empty()) views.blocks.push_back(Block::paragraph("No 3D view was rendered."));
  doc.sections.push_back(std::move(views));

  // 6. Relocalization, when an evaluation is given.
  if (eval) doc.sections.push_back(relocalization_section(*eval, figures.relocalization, cfg, eval_source));
  return doc;
}

ReportResult write_report_files(const Document& doc, const std::string& dir) {
  ReportResult r;
  r.out_dir = dir;
  const auto html = write_html(doc, dir, "index.html", "report.pdf");
  r.html_path = html.html_path;
  r.figures = html.images.size();
  const auto pdf = write_pdf(doc, dir + "/report.pdf");
  r.pdf_path = pdf.pdf_path;
  r.pdf_pages = pdf.pages;
  // report.json: the document's text content for machines (tables and key-values; figures by file name).
  nlohmann::ordered_json j;
  j["title"] = doc.title;
  j["subtitle"] = doc.subtitle;
  j["pdf_pages"] = r.pdf_pages;
  j["pdf_figures_below_min_text"] = pdf.figures_below_min_text;
  auto& secs = j["sections"] = nlohmann::ordered_json::array();
  std::size_t fig = 0;
  for (const auto& s : doc.sections) {
    nlohmann::ordered_json o;
    o["id"] = s.id;
    o["title"] = s.title;
    auto& blocks = o["blocks"] = nlohmann::ordered_json::array();
    for (const auto& b : s.blocks) {
      nlohmann::ordered_json bj;
      switch (b.kind) {
        case Block::Kind::kParagraph:
          bj["paragraph"] = b.text;
          break;
        case Block::Kind::kKeyValues:
          bj["key_values"] = nlohmann::ordered_json::object();
          for (const auto& [k, v] : b.items) bj["key_values"][k] = v;
          break;
        case Block::Kind::kTable:
          bj["table"] = {{"caption", b.table.caption}, {"header", b.table.header}, {"rows", b.table.rows}};
          break;
        case Block::Kind::kFigure:
          bj["figure"] = {{"file", html.images.at(fig)}, {"caption", b.figure.caption}};
          if (fig < pdf.figures.size()) {
            const PdfFigure& p = pdf.figures[fig];
            bj["figure"]["pdf"] = {{"page", p.page},
                                   {"landscape", p.landscape},
                                   {"scale_pt_per_px", p.scale_pt_per_px},
                                   {"text_cap_px", b.figure.text_cap_px},
                                   {"text_pt", p.text_pt}};
          }
          ++fig;
          break;
      }
      blocks.push_back(std::move(bj));
    }
    secs.push_back(std::move(o));
  }
  r.json_path = dir + "/report.json";
  check::write_file_atomic(r.json_path, j.dump(2) + "\n");
  return r;
}

}  // namespace radiomap::report
