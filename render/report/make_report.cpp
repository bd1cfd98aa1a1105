// make_report(): the store-level entry of `radiomap report`. Renders the figures through the renderer's views,
// builds the Document and publishes the output folder all-or-nothing.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>

#include "radiomap/check/check.hpp"
#include "radiomap/check/output_dir.hpp"
#include "radiomap/error.hpp"
#include "radiomap/eval/eval_json.hpp"
#include "radiomap/io/text.hpp"
#include "radiomap/maps/store.hpp"
#include "radiomap/render/views.hpp"
#include "radiomap/report/report.hpp"

#include "format.hpp"

namespace fs = std::filesystem;

namespace radiomap::report {
namespace {

using nlohmann::json;

/// One figure to render: a caption and how to draw it into a PNG.
struct Job {
  std::vector<Figure>* into;
  std::string file;
  std::string caption;
  std::function<render::ViewResult(const std::string&)> draw;
};

/// The report's gap list from the renderer's gaps (the same numbers as its sidecar).
std::vector<CoverageGap> coverage_gaps(const std::vector<radio::Gap>& gaps) {
  std::vector<CoverageGap> out;
  for (const auto& g : gaps) {
    CoverageGap c;
    c.area_m2 = g.area_m2;
    c.centroid = g.centroid;
    c.bbox_min = g.min;
    c.bbox_max = g.max;
    c.reason = g.main_reason();
    c.not_measured_m2 = g.area_not_measured_m2;
    c.measured_weak_m2 = g.area_measured_weak_m2;
    c.few_aps_m2 = g.area_measured_few_aps_m2;
    out.push_back(c);
  }
  return out;
}

}  // namespace

ReportFigures render_report_figures(const maps::Store& store, const eval::EvalDocument* eval,
                                    const std::string& eval_path, const std::string& image_dir,
                                    const ProgressFn& progress, const radio::RequirementsProfile* requirements) {
  ReportFigures figs;
  report_progress(progress, "report: loading the map", 0, 1);
  const render::SiteData site = render::site_from_store(store, /*free_space=*/true, /*cloud=*/true);
  if (requirements)
    figs.requirements = radio::check_requirements(
        site.free_space, radio::RadioSamples::from_fingerprints(site.fingerprints), *requirements);
  report_progress(progress, "report: loading the map", 1, 1);

  // The most-heard AP gets its own heatmap (ties: the lower MAC, a fixed choice).
  const maps::ApInfo* most_heard = nullptr;
  for (const auto& a : store.aps())
    if (!most_heard || a.times_heard > most_heard->times_heard ||
        (a.times_heard == most_heard->times_heard && a.mac < most_heard->mac))
      most_heard = &a;

  auto heatmap = [&](render::HeatmapMode mode, double threshold, const std::string& ap) {
    render::HeatmapOptions o;
    o.layer.mode = mode;
    o.layer.threshold_dbm = threshold;
    o.layer.ap = ap;
    return [o, &site](const std::string& png) { return render::render_heatmap(site, o, png); };
  };
  std::vector<Job> jobs;
  jobs.push_back({&figs.heatmaps, "heatmap_strongest.png",
                  "Strongest RSSI at each place (inverse-distance weighting inside the mapped free space).",
                  heatmap(render::HeatmapMode::Strongest, -67.0, "")});
  jobs.push_back({&figs.heatmaps, "heatmap_second.png", "Second-strongest RSSI: where a robot can roam to another AP.",
                  heatmap(render::HeatmapMode::Second, -67.0, "")});
  jobs.push_back({&figs.heatmaps, "heatmap_count.png", "Number of APs heard at -75 dBm or stronger.",
                  heatmap(render::HeatmapMode::Count, -75.0, "")});
  jobs.push_back({&figs.heatmaps, "heatmap_cochannel.png",
                  "Co-channel overlap: APs heard at -82 dBm or stronger (802.11's 20 MHz clear-channel level) on a 2.4 "
                  "GHz channel overlapping that of the strongest 2.4 GHz AP there (0 = a clean channel).",
                  heatmap(render::HeatmapMode::CoChannel, -82.0, "")});
  jobs.push_back({&figs.heatmaps, "channels.png",
                  "Channel usage: APs per 2.4 GHz channel (shading: each AP's 22 MHz span) and per 5 GHz channel.",
                  [&site](const std::string& png) { return render::render_channel_chart(site, png); }});
  jobs.push_back({&figs.heatmaps, "heatmap_coverage67.png", "Coverage at -67 dBm (voice/real-time grade).",
                  heatmap(render::HeatmapMode::Coverage, -67.0, "")});
  jobs.push_back({&figs.heatmaps, "heatmap_coverage75.png", "Coverage at -75 dBm (data grade).",
                  heatmap(render::HeatmapMode::Coverage, -75.0, "")});
  if (most_heard) {
    const std::string label =
        (most_heard->ssid.empty() ? std::string("(hidden)") : most_heard->ssid) + " " + format_mac(most_heard->mac);
    jobs.push_back({&figs.heatmaps, "heatmap_ap.png", "RSSI of the most-heard AP, " + label + ".",
                    heatmap(render::HeatmapMode::Ap, -67.0, format_mac(most_heard->mac))});
  }
  // One page per AP, most heard first (ties: the lower MAC), at most kMaxApPages.
  constexpr std::size_t kMaxApPages = 100;
  std::vector<const maps::ApInfo*> by_heard;
  for (const auto& a : store.aps()) by_heard.push_back(&a);
  std::stable_sort(by_heard.begin(), by_heard.end(), [](const maps::ApInfo* x, const maps::ApInfo* y) {
    return x->times_heard != y->times_heard ? x->times_heard > y->times_heard : x->mac < y->mac;
  });
  if (by_heard.size() > kMaxApPages) {
    figs.ap_pages_cut = by_heard.size() - kMaxApPages;
    by_heard.resize(kMaxApPages);
  }
  for (const maps::ApInfo* a : by_heard) {
    std::string mac = format_mac(a->mac), file = "ap_" + mac + ".png";
    file.erase(std::remove(file.begin(), file.end(), ':'), file.end());
    const std::string where = a->position_valid ? "estimated position x " + detail::fixed(a->position_map.x(), 1) +
                                                      ", y " + detail::fixed(a->position_map.y(), 1) + ", z " +
                                                      detail::fixed(a->position_map.z(), 1) + " m, +- " +
                                                      detail::fixed(a->position_sigma_m, 1) + " m (1 sigma)"
                                                : "position not estimated (heard in too few places)";
    jobs.push_back({&figs.ap_pages, file,
                    (a->ssid.empty() ? std::string("(hidden)") : a->ssid) + " " + mac + ", channel " +
                        (a->channel > 0 ? std::to_string(a->channel) : std::string("unknown")) + ": heard in " +
                        std::to_string(a->times_heard) + " fingerprints (strongest " +
                        std::to_string(a->strongest_rssi_dbm) + " dBm); " + where + ".",
                    heatmap(render::HeatmapMode::Ap, -67.0, mac)});
  }
  jobs.push_back({&figs.coverage, "coverage_gaps.png",
                  "Coverage gaps: mapped free space not measured (no fingerprint within reach: survey it) or measured "
                  "below -75 dBm (numbered as in the table).",
                  [&](const std::string& png) {
                    const auto r = render::render_coverage_gaps(site, render::GapOptions{}, png);
                    figs.gaps = coverage_gaps(r.gaps);
                    figs.gaps_listed = true;
                    return r;
                  }});
  jobs.push_back({&figs.views_3d, "view3d_oblique.png",
                  "3D view (oblique): map coloured by height, trajectory "
                  "coloured by the strongest RSSI, APs as labelled markers.",
                  [&](const std::string& png) {
                    render::View3DOptions o;
                    o.width = 1280;
                    o.height = 720;
                    return render::render_3d_view(site, o, png);
                  }});
  jobs.push_back({&figs.views_3d, "view3d_top_rssi.png", "3D view from the top, map coloured by the strongest RSSI.",
                  [&](const std::string& png) {
                    render::View3DOptions o;
                    o.preset = render::CameraPreset::Top;
                    o.color = render::ColorBy::Rssi;
                    o.width = 1280;
                    o.height = 720;
                    return render::render_3d_view(site, o, png);
                  }});
  if (eval) {
    jobs.push_back({&figs.relocalization, "recall_chart.png",
                    "Recall@N for N = 1..25: LiDAR only, Wi-Fi only and fused (the paper's recall figure).",
                    [&](const std::string& png) { return render::render_recall_chart(eval_path, png); }});
    jobs.push_back({&figs.relocalization, "error_chart.png",
                    "Mean distance to the ground truth per candidate rank, with min/max (the paper's error figure).",
                    [&](const std::string& png) { return render::render_error_chart(eval_path, png); }});
    jobs.push_back({&figs.relocalization, "eval_trajectory.png",
                    "Trajectory correctness: each query green when its fused top-1 is correct, red when wrong.",
                    [&](const std::string& png) {
                      render::OverlayOptions o;
                      o.margin_m = 0.0;  // the whole site
                      return render::render_eval_trajectory(site, eval_path, png, o);
                    }});
  }
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    report_progress(progress, "report: figures", i, jobs.size());
    const std::string png = (fs::path(image_dir) / jobs[i].file).string();
    try {
      jobs[i].draw(png);
      jobs[i].into->push_back({png, jobs[i].caption});
    } catch (const UsageError& e) {
      // A view that has nothing to draw for this store (e.g. no AP above a level): said in the report.
      figs.notes.push_back(jobs[i].file + " was not drawn: " + e.what());
    }
  }
  report_progress(progress, "report: figures", jobs.size(), jobs.size());
  return figs;
}

ReportResult make_report(const maps::Store& store, const std::string& eval_path, const std::string& out_dir,
                         const ReportConfig& cfg, const ProgressFn& progress) {
  eval::EvalDocument eval;
  const bool have_eval = !eval_path.empty();
  if (have_eval) eval = eval::read_eval_json(io::read_file(eval_path), eval_path);
  check::StagedDir staged(out_dir);
  const std::string scratch = staged.path() + "/.figures";
  fs::create_directories(scratch);
  ReportFigures figs = render_report_figures(store, have_eval ? &eval : nullptr, eval_path, scratch, progress,
                                             cfg.requirements ? &*cfg.requirements : nullptr);

  SurveySummary survey =
      summarize_survey(store.trajectory(), store.keyframes(), store.fingerprints(), store.aps().size());
  survey.store_dir = store.dir();
  survey.store_version = store.store_version();
  survey.schema_version = store.schema_version();
  survey.extractor = store.extractor_name();
  survey.lidar_model = store.lidar_model().name;
  const Document doc = build_report_document(survey, store.aps(), have_eval ? &eval : nullptr, figs, cfg, eval_path);
  report_progress(progress, "report: html + pdf", 0, 1);
  ReportResult r = write_report_files(doc, staged.path());
  report_progress(progress, "report: html + pdf", 1, 1);
  fs::remove_all(scratch);
  staged.commit();
  r.notes = figs.notes;
  r.out_dir = staged.final_path();
  r.html_path = (fs::path(r.out_dir) / "index.html").string();
  r.pdf_path = (fs::path(r.out_dir) / "report.pdf").string();
  r.json_path = (fs::path(r.out_dir) / "report.json").string();
  return r;
}

}  // namespace radiomap::report

namespace radiomap::report {

std::vector<std::string> render_check_artifacts(const maps::Store& store, const std::string& eval_json_text,
                                                const check::CheckResult& result, const std::string& dir,
                                                const ProgressFn& progress, const std::string& eval_source) {
  // How the overlays name the document, and where they look for its relative scan files besides the working folder.
  const std::string source = eval_source.empty() ? std::string("(inline JSON)") : eval_source;
  const eval::EvalDocument eval = eval::read_eval_json(eval_json_text, source);
  const auto& queries = eval::require(eval.queries, source, "queries");
  const render::SiteData site = render::site_from_store(store, /*free_space=*/true, /*cloud=*/true);
  std::vector<std::string> out;
  const std::size_t total = result.artifact_queries.size() + 2;
  auto verdict_of = [](const check::QueryOutcome& q) {
    render::QueryVerdict v;
    v.passed = q.passed;
    v.reasons = q.reasons;
    return v;
  };
  for (std::size_t k = 0; k < result.artifact_queries.size(); ++k) {
    report_progress(progress, "check: artifacts", k, total);
    const std::size_t i = result.artifact_queries[k];
    const auto& q = result.queries.at(i);
    char name[64];
    std::snprintf(name, sizeof name, "query_%04zu_%s.png", q.index, q.passed ? "worst" : "fail");
    const std::string png = (fs::path(dir) / name).string();
    render::OverlayOptions oo;
    oo.verdict = verdict_of(q);
    char label[64];
    std::snprintf(label, sizeof label, "query %04zu", q.index);
    oo.query_label = label;
    render::render_query_overlay(site, queries.at(i), source, png, oo);
    out.push_back(png);
  }
  report_progress(progress, "check: artifacts", total - 2, total);
  // The query trajectory twice: by the check's verdict, and by the error of the estimate (as evo_ape).
  render::OverlayOptions whole;
  whole.margin_m = 0.0;
  whole.colour_by = render::TrajectoryColour::Verdict;
  for (const auto& q : result.queries) whole.query_verdicts.push_back(verdict_of(q));
  const std::string traj = (fs::path(dir) / "trajectory.png").string();
  render::render_eval_trajectory(site, eval, source, traj, whole);
  out.push_back(traj);
  report_progress(progress, "check: artifacts", total - 1, total);
  whole.colour_by = render::TrajectoryColour::Error;
  const std::string traj_err = (fs::path(dir) / "trajectory_error.png").string();
  render::render_eval_trajectory(site, eval, source, traj_err, whole);
  out.push_back(traj_err);
  report_progress(progress, "check: artifacts", total, total);
  return out;
}

}  // namespace radiomap::report
