#pragma once
/// @file report.hpp
/// `radiomap report`: the survey report for a survey engineer, as HTML (self-contained) and PDF (same content).
///
/// Layers: summarize_survey() and build_report_document() are pure (plain data in, a Document out) and testable
/// without a store or a renderer; make_report() opens nothing itself, renders the figures of a store through the
/// renderer (radiomap/render/views.hpp), and publishes the folder all-or-nothing.
///
/// Output folder: index.html, report.pdf, images/figNN.png, report.json (the numbers of the report as JSON).
/// Thread safety: no shared state; make_report() renders through an off-screen GL context of the calling thread.
#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "radiomap/progress.hpp"
#include "radiomap/radio/requirements.hpp"
#include "radiomap/report/document.hpp"
#include "radiomap/types.hpp"

namespace radiomap::maps {
class Store;
struct ApInfo;
struct Keyframe;
}  // namespace radiomap::maps
namespace radiomap::eval {
struct EvalDocument;
}

namespace radiomap::report {

/// The survey summary of the report's first section.
struct SurveySummary {
  std::string store_dir;
  int store_version = 0;
  int schema_version = 0;
  double length_m = 0.0;    ///< [m] travelled distance along the trajectory (sum of segment lengths)
  double duration_s = 0.0;  ///< [s] last - first trajectory stamp
  std::size_t runs = 0;     ///< distinct survey sessions among keyframes and fingerprints
  std::size_t trajectory_poses = 0;
  std::size_t lidar_frames = 0;  ///< LiDAR keyframes kept in the store
  std::size_t wifi_scans = 0;    ///< fingerprints
  std::size_t aps = 0;
  Eigen::Vector3d extent_min = Eigen::Vector3d::Zero();  ///< [m] map frame: bounding box of the trajectory and
  Eigen::Vector3d extent_max = Eigen::Vector3d::Zero();  ///< [m] of the fingerprint positions
  std::string extractor;                                 ///< descriptor extractor name
  std::string lidar_model;                               ///< the survey scanner's model name (store's LiDAR model)
  /// The survey's calendar date (UTC) from its trajectory stamps when they are Unix times, else a note that the
  /// stamps are relative (the simulator's). From the data, so the same store gives the same text.
  std::string survey_date;
};

/// "YYYY-MM-DD HH:MM UTC .. HH:MM UTC" when `first_s` looks like a Unix time (after 2000-01-01), else
/// "relative stamps t = a .. b s (no calendar date in the data)".
std::string survey_date_text(double first_s, double last_s);
/// The report date: `option` ("YYYY-MM-DD", validated) when given, else SOURCE_DATE_EPOCH (a Unix time, as
/// reproducible-builds.org defines it) as a UTC date, else "" (the report says it was not given). Never the
/// clock: the same inputs give the same bytes. UsageError on a malformed date or SOURCE_DATE_EPOCH.
std::string report_date(const std::string& option);

/// Computes the summary from the store's small layers (no file access).
SurveySummary summarize_survey(const Trajectory& trajectory, const std::vector<maps::Keyframe>& keyframes,
                               const std::vector<Fingerprint>& fingerprints, std::size_t num_aps);

/// One coverage gap as the renderer lists it in its sidecar JSON.
struct CoverageGap {
  double area_m2 = 0.0;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();  ///< [m] map frame
  Eigen::Vector2d bbox_min = Eigen::Vector2d::Zero();  ///< [m]
  Eigen::Vector2d bbox_max = Eigen::Vector2d::Zero();  ///< [m]
  std::string reason;                                  ///< the main reason: "not measured", "measured weak", ...
  /// [m^2] of the gap by reason: no fingerprint within reach (survey again), measured but weak (fix the APs),
  /// measured, strong enough, but too few APs.
  double not_measured_m2 = 0.0, measured_weak_m2 = 0.0, few_aps_m2 = 0.0;
};

/// How the report lays a top-down map out on its PDF pages so that the text inside stays at
/// PdfConfig::min_figure_text_pt or more at any site size: the whole map on a portrait page when it keeps
/// portrait_px_per_m there, else on a landscape page at the scale that fits; and when that whole-map scale is
/// below min_px_per_m (a long or large site), the main maps also in details (tiles) at tile_px_per_m, each with
/// its own axes and legend, overlapping by overlap_m. The frame sizes are the renderer's (render::MapFrame).
struct MapPageConfig {
  double max_px_per_m = 16.0;       ///< [px/m] never finer than the views' own default
  double portrait_px_per_m = 10.0;  ///< [px/m] a 2.4 m corridor 24 px: ~5.5 mm on paper at 7 pt text
  double min_px_per_m = 4.0;        ///< [px/m] a 2.4 m corridor ~10 px: ~2 mm on paper; below: details too
  double tile_px_per_m = 8.0;       ///< [px/m] the details' scale
  double overlap_m = 5.0;           ///< [m] details overlap this much (at most a tenth of one)
  int frame_left_px = 80, frame_right_px = 270, frame_top_px = 56, frame_bottom_px = 64;  ///< [px]
  int header_px = 36;        ///< [px] header lines beyond the first (two 18 px lines)
  int text_cap_px = 9;       ///< [px] cap height of the smallest text (render::map_text_cap_px())
  double caption_pt = 40.0;  ///< [pt] room kept under a figure for its caption
};

struct MapPagePlan {
  struct Part {
    Eigen::Vector2d min = Eigen::Vector2d::Zero(), max = Eigen::Vector2d::Zero();  ///< [m] map frame
  };
  double px_per_m = 0.0;   ///< [px/m] the whole map's scale
  bool landscape = false;  ///< the whole map needs a landscape page
  double detail_px_per_m = 0.0;
  /// Details (empty: the whole map is enough): rows from the top (largest y), each left to right, covering the
  /// extent.
  std::vector<Part> details;
};

/// MapPageConfig's defaults with the renderer's frame and smallest text (render::MapFrame, map_text_cap_px()).
MapPageConfig renderer_map_page_config();

/// The page plan of the map extent [min, max] (metres). Pure; throws UsageError on an empty extent or a
/// configuration that leaves no room for a map.
MapPagePlan plan_map_pages(const Eigen::Vector2d& min, const Eigen::Vector2d& max, const PdfConfig& pdf,
                           const MapPageConfig& cfg);

/// The figures of the report (PNG paths) and the gap list, as produced by render_report_figures() or by a caller.
struct ReportFigures {
  std::vector<Figure> heatmaps;
  std::vector<Figure> coverage;
  std::vector<CoverageGap> gaps;
  bool gaps_listed = false;  ///< false: the renderer gave no gap list (the report says so)
  /// One page per AP (most heard first): its own heatmap, where and how often it was heard, its estimated position
  /// and uncertainty (in the caption).
  std::vector<Figure> ap_pages;
  std::size_t ap_pages_cut = 0;  ///< APs left without a page (beyond the cap); the report says so
  std::vector<Figure> views_3d;
  std::vector<Figure> relocalization;  ///< recall chart, error chart, trajectory correctness figure
  std::vector<std::string> notes;      ///< what could not be drawn and why: printed in the report, never silent
  /// The requirements profile checked over the mapped free space (ReportConfig::requirements), when given.
  std::optional<radio::RequirementsResult> requirements;
};

struct ReportConfig {
  std::string title = "radiomap survey report";
  std::size_t max_ap_rows = 500;  ///< AP inventory rows (strongest first); the report says when it cut
  std::size_t max_failed_query_rows = 40;
  std::vector<int> recall_ranks = {1, 2, 3, 5, 10, 15, 20, 25};  ///< N of the recall@N table
  std::string report_date;  ///< printed as the report date (report_date()); empty: "not given"
  /// A requirements profile (radio/requirements.hpp, `--requirements F.json`): checked over the mapped free space,
  /// reported with pass/fail and the failing areas.
  std::optional<radio::RequirementsProfile> requirements;
  std::size_t max_requirement_rows = 40;  ///< failing areas listed (largest first); the report says when it cut
};

/// Builds the report Document. `eval` is the eval.json document (eval::read_eval_json) or nullptr (no
/// relocalization section). Throws InputError naming the eval.json field when `eval` lacks what the section needs.
Document build_report_document(const SurveySummary& survey, const std::vector<maps::ApInfo>& aps,
                               const eval::EvalDocument* eval, const ReportFigures& figures, const ReportConfig& cfg,
                               const std::string& eval_source = "eval.json");

struct ReportResult {
  std::string out_dir;
  std::string html_path;
  std::string pdf_path;
  std::string json_path;
  int pdf_pages = 0;
  std::size_t figures = 0;
  std::vector<std::string> notes;  ///< copied from ReportFigures::notes
};

/// Writes index.html, report.pdf, report.json and images/ into `dir` (an existing folder).
ReportResult write_report_files(const Document& doc, const std::string& dir);

/// The report of a store: renders its figures with the renderer into the staging folder, builds the document,
/// writes HTML + PDF and publishes `out_dir` atomically. `eval_path` empty = no relocalization section.
/// Progress stages: "report: figures", "report: html", "report: pdf". Throws InputError / IoError.
ReportResult make_report(const maps::Store& store, const std::string& eval_path, const std::string& out_dir,
                         const ReportConfig& cfg = {}, const ProgressFn& progress = {});

/// Renders the report's figures of `store` (and of `eval`, may be nullptr) into `image_dir` through the
/// renderer.
ReportFigures render_report_figures(const maps::Store& store, const eval::EvalDocument* eval,
                                    const std::string& eval_path, const std::string& image_dir,
                                    const ProgressFn& progress,
                                    const radio::RequirementsProfile* requirements = nullptr);

}  // namespace radiomap::report

namespace radiomap::check {
struct CheckResult;
}

namespace radiomap::report {

/// The image artifacts of `radiomap check`: one overlay per query in `result.artifact_queries`
/// (`query_NNNN_fail.png` / `query_NNNN_worst.png`, with the renderer's sidecar; title and legend state the
/// check's verdict and reasons), the query trajectory coloured by the check's verdict (`trajectory.png`) and by the
/// error of the estimate (`trajectory_error.png`), written into `dir` (an existing folder). Returns the PNG paths
/// in order.
/// `eval_source` names the document in errors and, when it is a file, relative scan_file paths are also looked for
/// beside it (after the working directory); "" = an in-memory document ("(inline JSON)").
std::vector<std::string> render_check_artifacts(const maps::Store& store, const std::string& eval_json_text,
                                                const check::CheckResult& result, const std::string& dir,
                                                const ProgressFn& progress = {}, const std::string& eval_source = "");

/// `index.html` of a check's output folder `out_dir` (junit.xml, check.json, eval/, artifacts/ beside it): the
/// verdict and the rule that gates it, every threshold with measured value and limit, the trajectory figures and
/// every overlay with its query's verdict and reasons, links to the files that exist. Self-contained (inline
/// CSS, relative links only). `artifacts`: the PNG paths render_check_artifacts returned (may be empty).
/// Returns the page's path.
std::string write_check_index(const check::CheckResult& result, const std::string& out_dir,
                              const std::vector<std::string>& artifacts);

}  // namespace radiomap::report
