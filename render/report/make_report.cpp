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

MapPageConfig renderer_map_page_config() {
  MapPageConfig c;
  c.frame_left_px = render::MapFrame::kLeft;
  c.frame_right_px = render::MapFrame::kRight;
  c.frame_top_px = render::MapFrame::kTop;
  c.frame_bottom_px = render::MapFrame::kBottom;
  c.header_px = 2 * render::MapFrame::kHeaderLinePx;
  c.text_cap_px = render::map_text_cap_px();
  return c;
}

MapPagePlan plan_map_pages(const Eigen::Vector2d& min, const Eigen::Vector2d& max, const PdfConfig& pdf,
                           const MapPageConfig& cfg) {
  const double w_m = max.x() - min.x(), h_m = max.y() - min.y();
  if (!(w_m > 0) || !(h_m > 0)) throw UsageError("report: the map's extent is empty");
  if (!(cfg.text_cap_px > 0) || !(cfg.tile_px_per_m > 0) || !(cfg.min_px_per_m > 0))
    throw UsageError("report: the map page configuration needs text_cap_px, tile_px_per_m and min_px_per_m > 0");
  // [pt/px] the smallest scale at which the figure's text is min_figure_text_pt, with 3 % to spare (the frame's
  // text may wrap a line more than planned; a reader's tool rounds the image's ppi).
  const double need = 1.03 * min_figure_scale(pdf, cfg.text_cap_px);
  const double content_w = pdf.page_width_pt - 2 * pdf.margin_pt,
               content_h = pdf.page_height_pt - 2 * pdf.margin_pt - 12;
  const int frame_w = cfg.frame_left_px + cfg.frame_right_px;
  const int frame_h = cfg.frame_top_px + cfg.frame_bottom_px + cfg.header_px;
  // The panel [px] a page holds at that scale: portrait (62 % of the height, as the writer's usual size), landscape.
  const double port_w = content_w / need - frame_w - 2, port_h = 0.62 * content_h / need - frame_h - 2;
  const double land_w = (pdf.page_height_pt - 2 * pdf.margin_pt) / need - frame_w - 2;
  const double land_h = (pdf.page_width_pt - 2 * pdf.margin_pt - 12 - cfg.caption_pt) / need - frame_h - 2;
  if (!(land_w > 50) || !(land_h > 50)) throw UsageError("report: the page leaves no room for a map at that text size");
  const double ppm_port = std::min({cfg.max_px_per_m, port_w / w_m, port_h / h_m});
  const double ppm_land = std::min({cfg.max_px_per_m, land_w / w_m, land_h / h_m});
  MapPagePlan plan;
  plan.landscape = !(ppm_port >= cfg.portrait_px_per_m || ppm_port >= ppm_land - 1e-9);
  plan.px_per_m = plan.landscape ? ppm_land : ppm_port;
  if (plan.px_per_m >= cfg.min_px_per_m) return plan;
  // Details at tile_px_per_m: as few as cover the map with the overlap, all of one size.
  const double tw = land_w / cfg.tile_px_per_m, th = land_h / cfg.tile_px_per_m;  // [m] the most a part spans
  auto split = [&](double span, double most, int& n, double& size, double& overlap) {
    overlap = std::min(cfg.overlap_m, 0.1 * most);
    n = span <= most ? 1 : static_cast<int>(std::ceil((span - overlap) / (most - overlap)));
    size = n == 1 ? span : (span + (n - 1) * overlap) / n;
  };
  int nx = 1, ny = 1;
  double sx = w_m, sy = h_m, ox = 0, oy = 0;
  split(w_m, tw, nx, sx, ox);
  split(h_m, th, ny, sy, oy);
  plan.detail_px_per_m = std::min({cfg.max_px_per_m, land_w / sx, land_h / sy});
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      MapPagePlan::Part p;
      p.min.x() = min.x() + i * (sx - ox);
      p.max.x() = i + 1 == nx ? max.x() : p.min.x() + sx;
      p.max.y() = max.y() - j * (sy - oy);
      p.min.y() = j + 1 == ny ? min.y() : p.max.y() - sy;
      plan.details.push_back(p);
    }
  return plan;
}

// The 3-D views at a size whose smallest text (9 px capitals) stays >= 7 pt across a landscape page.
constexpr int kView3dWidth = 1120, kView3dHeight = 630;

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

  // The 2-D maps are drawn for the PDF's pages: text >= 7 pt there, long sites in parts (plan_map_pages).
  MapPagePlan plan;  // empty (px_per_m 0): no grid to plan on, the views' own automatic scale
  const radio::FreeSpaceGrid& grid = site.free_space;
  if (!grid.cells.empty()) {
    const auto& g = grid.geometry;
    plan = plan_map_pages({g.origin_x, g.origin_y}, {g.max_x(), g.max_y()}, PdfConfig{}, renderer_map_page_config());
    // Details with no mapped free space in them show nothing: left out.
    std::vector<MapPagePlan::Part> kept;
    for (const auto& part : plan.details) {
      bool any = false;
      for (int j = std::max(0, g.row_of(part.min.y())); !any && j <= std::min(g.height - 1, g.row_of(part.max.y()));
           ++j)
        for (int i = std::max(0, g.col_of(part.min.x())); !any && i <= std::min(g.width - 1, g.col_of(part.max.x()));
             ++i)
          any = grid.is_free(i, j);
      if (any) kept.push_back(part);
    }
    plan.details = kept;
  }
  using MapDraw = std::function<render::ViewResult(const std::string&, const render::MapStyle&)>;
  std::vector<Job> jobs;
  // The whole map under `file`; with `details`, also the plan's details (file_detailK.png).
  auto map_jobs = [&](std::vector<Figure>* into, const std::string& file, const std::string& caption, MapDraw draw,
                      bool details = false) {
    render::MapStyle whole;
    whole.px_per_m = plan.px_per_m;
    // A whole map drawn small (it has details) would be covered by the fingerprint rings: the details show them.
    whole.draw_fingerprints = plan.details.empty();
    jobs.push_back({into, file, caption, [draw, whole](const std::string& png) { return draw(png, whole); }});
    if (!details) return;
    const std::size_t n = plan.details.size();
    for (std::size_t k = 0; k < n; ++k) {
      const auto& part = plan.details[k];
      render::MapStyle st;
      st.px_per_m = plan.detail_px_per_m;
      st.crop = true;
      st.crop_min = part.min;
      st.crop_max = part.max;
      st.part_label = "detail " + std::to_string(k + 1) + " of " + std::to_string(n);
      const std::string name = file.substr(0, file.size() - 4) + "_detail" + std::to_string(k + 1) + ".png";
      const std::string cap = caption + " Detail " + std::to_string(k + 1) + " of " + std::to_string(n) + ": x " +
                              detail::fixed(part.min.x(), 0) + " .. " + detail::fixed(part.max.x(), 0) + " m, y " +
                              detail::fixed(part.min.y(), 0) + " .. " + detail::fixed(part.max.y(), 0) + " m.";
      jobs.push_back({into, name, cap, [draw, st](const std::string& png) { return draw(png, st); }});
    }
  };
  auto heatmap = [&](render::HeatmapMode mode, double threshold, const std::string& ap) -> MapDraw {
    render::HeatmapOptions o;
    o.layer.mode = mode;
    o.layer.threshold_dbm = threshold;
    o.layer.ap = ap;
    return [o, &site](const std::string& png, const render::MapStyle& st) {
      render::HeatmapOptions oo = o;
      oo.style = st;
      return render::render_heatmap(site, oo, png);
    };
  };
  map_jobs(&figs.heatmaps, "heatmap_strongest.png",
           "Strongest RSSI at each place (inverse-distance weighting inside the mapped free space).",
           heatmap(render::HeatmapMode::Strongest, -67.0, ""), /*details=*/true);
  map_jobs(&figs.heatmaps, "heatmap_second.png", "Second-strongest RSSI: where a robot can roam to another AP.",
           heatmap(render::HeatmapMode::Second, -67.0, ""));
  map_jobs(&figs.heatmaps, "heatmap_count.png", "Number of APs heard at -75 dBm or stronger.",
           heatmap(render::HeatmapMode::Count, -75.0, ""));
  map_jobs(&figs.heatmaps, "heatmap_cochannel.png",
           "Co-channel overlap: APs heard at -82 dBm or stronger (802.11's 20 MHz clear-channel level) on a 2.4 "
           "GHz channel overlapping that of the strongest 2.4 GHz AP there (0 = a clean channel).",
           heatmap(render::HeatmapMode::CoChannel, -82.0, ""));
  jobs.push_back({&figs.heatmaps, "channels.png",
                  "Channel usage: APs per 2.4 GHz channel (shading: each AP's 22 MHz span) and per 5 GHz channel.",
                  [&site](const std::string& png) { return render::render_channel_chart(site, png); }});
  map_jobs(&figs.heatmaps, "heatmap_coverage67.png", "Coverage at -67 dBm (voice/real-time grade).",
           heatmap(render::HeatmapMode::Coverage, -67.0, ""));
  map_jobs(&figs.heatmaps, "heatmap_coverage75.png", "Coverage at -75 dBm (data grade).",
           heatmap(render::HeatmapMode::Coverage, -75.0, ""));
  if (most_heard) {
    const std::string label =
        (most_heard->ssid.empty() ? std::string("(hidden)") : most_heard->ssid) + " " + format_mac(most_heard->mac);
    map_jobs(&figs.heatmaps, "heatmap_ap.png", "RSSI of the most-heard AP, " + label + ".",
             heatmap(render::HeatmapMode::Ap, -67.0, format_mac(most_heard->mac)));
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
    map_jobs(&figs.ap_pages, file,
             (a->ssid.empty() ? std::string("(hidden)") : a->ssid) + " " + mac + ", channel " +
                 (a->channel > 0 ? std::to_string(a->channel) : std::string("unknown")) + ": heard in " +
                 std::to_string(a->times_heard) + " fingerprints (strongest " + std::to_string(a->strongest_rssi_dbm) +
                 " dBm); " + where + ".",
             heatmap(render::HeatmapMode::Ap, -67.0, mac));
  }
  map_jobs(
      &figs.coverage, "coverage_gaps.png",
      "Coverage gaps: mapped free space not measured (no fingerprint within reach: survey it) or measured "
      "below -75 dBm (numbered as in the table).",
      [&](const std::string& png, const render::MapStyle& st) {
        render::GapOptions o;
        o.style = st;
        const auto r = render::render_coverage_gaps(site, o, png);
        figs.gaps = coverage_gaps(r.gaps);  // of the whole map, the same for every part
        figs.gaps_listed = true;
        return r;
      },
      /*details=*/true);
  jobs.push_back({&figs.views_3d, "view3d_oblique.png",
                  "3D view (oblique): map coloured by height, trajectory "
                  "coloured by the strongest RSSI, APs as labelled markers.",
                  [&](const std::string& png) {
                    render::View3DOptions o;
                    o.width = kView3dWidth;
                    o.height = kView3dHeight;
                    return render::render_3d_view(site, o, png);
                  }});
  jobs.push_back({&figs.views_3d, "view3d_top_rssi.png", "3D view from the top, map coloured by the strongest RSSI.",
                  [&](const std::string& png) {
                    render::View3DOptions o;
                    o.preset = render::CameraPreset::Top;
                    o.color = render::ColorBy::Rssi;
                    o.width = kView3dWidth;
                    o.height = kView3dHeight;
                    return render::render_3d_view(site, o, png);
                  }});
  if (eval) {
    jobs.push_back({&figs.relocalization, "recall_chart.png",
                    "Recall@N for N = 1..25: LiDAR only, Wi-Fi only and fused (the paper's recall figure).",
                    [&](const std::string& png) { return render::render_recall_chart(eval_path, png); }});
    jobs.push_back({&figs.relocalization, "error_chart.png",
                    "Mean distance to the ground truth per candidate rank, with min/max (the paper's error figure).",
                    [&](const std::string& png) { return render::render_error_chart(eval_path, png); }});
    map_jobs(&figs.relocalization, "eval_trajectory.png",
             "Trajectory correctness: each query green when its fused top-1 is correct, red when wrong.",
             [&](const std::string& png, const render::MapStyle& st) {
               render::OverlayOptions o;
               o.margin_m = 0.0;  // the whole site
               o.style = st;
               return render::render_eval_trajectory(site, eval_path, png, o);
             });
  }
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    report_progress(progress, "report: figures", i, jobs.size());
    const std::string png = (fs::path(image_dir) / jobs[i].file).string();
    try {
      const render::ViewResult r = jobs[i].draw(png);
      jobs[i].into->push_back({png, jobs[i].caption, r.min_text_cap_px});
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
