// Top-down views drawn with OpenCV: radio heatmaps, coverage gaps, relocalization overlays, evaluation trajectory.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <opencv2/imgproc.hpp>

#include "canvas.hpp"
#include "radiomap/error.hpp"
#include "radiomap/io/cloud.hpp"
#include "radiomap/render/views.hpp"
#include "view_docs.hpp"

namespace radiomap::render {
namespace {

using detail::MapCanvas;
using detail::short_ap_label;
using nlohmann::json;

const cv::Scalar kBlack(0, 0, 0), kWhite(255, 255, 255);

// The site's grid, or one carved from its map cloud into `carved` (no copy of a grid the site has: 38 MB at 0.05 m
// on the mine).
const FreeSpaceGrid& site_free_space(const SiteData& site, const FreeSpaceConfig& config, FreeSpaceGrid& carved) {
  if (!site.free_space.cells.empty()) return site.free_space;
  if (site.trajectory.empty())
    throw UsageError("map view: the site has no free-space grid and no trajectory to carve one from");
  carved = free_space_from_cloud(site.map_cloud, site.trajectory, config);
  return carved;
}

std::string site_title(const SiteData& site) { return site.name.empty() ? std::string("site") : site.name; }

json common_sidecar(const SiteData& site, const FreeSpaceGrid& grid, const MapCanvas& canvas) {
  json j;
  j["site"] = site.name;
  j["free_space"] = {{"source", grid.source},
                     {"grid", detail::to_json(grid.geometry)},
                     {"free_cells", grid.free_count()},
                     {"cloud_obstacle_cells", grid.cloud_obstacle_cells},
                     {"unreachable_cells_dropped", grid.unreachable_cells}};
  j["extent_m"] = {{"min", {canvas.min().x(), canvas.min().y()}}, {"max", {canvas.max().x(), canvas.max().y()}}};
  // u = panel_px[0] + (x - min.x) * px_per_m ; v = panel_px[1] + (max.y - y) * px_per_m  (image pixels)
  j["pixel_transform"] = {{"panel_px", {canvas.panel().x, canvas.panel().y}},
                          {"panel_size_px", {canvas.panel().width, canvas.panel().height}},
                          {"px_per_m", canvas.px_per_m()}};
  j["drawn"] = json::array();
  return j;
}

std::vector<Eigen::Vector2d> fingerprint_xy(const SiteData& site) {
  std::vector<Eigen::Vector2d> out;
  for (const auto& f : site.fingerprints) out.emplace_back(f.position_map.x(), f.position_map.y());
  return out;
}

// Trajectory as a thin white-cased black line, fingerprints as small hollow rings (so that the heatmap stays
// visible under them).
void draw_survey(MapCanvas& c, const SiteData& site, const MapStyle& style, json& sidecar,
                 std::vector<MapCanvas::LegendItem>& legend) {
  if (style.draw_cloud && !site.map_cloud.empty()) {
    c.draw_cloud(site.map_cloud, cv::Scalar(40, 40, 40));
    sidecar["drawn"].push_back("map cloud points (" + std::to_string(site.map_cloud.size()) + ")");
  }
  if (style.draw_trajectory && site.trajectory.size() > 1) {
    c.draw_trajectory(site.trajectory, kBlack, 1);  // one thin line: the map stays readable under it
    sidecar["drawn"].push_back("survey trajectory (" + std::to_string(site.trajectory.size()) + " poses)");
    legend.push_back({kBlack, "survey trajectory", 'l'});
  }
  if (style.draw_fingerprints && !site.fingerprints.empty()) {
    for (const auto& p : fingerprint_xy(site)) {
      const cv::Point q = c.to_pxi(p.x(), p.y());
      if (c.panel().contains(q)) cv::circle(c.image(), q, 2, kBlack, 1, cv::LINE_AA);
    }
    sidecar["drawn"].push_back("fingerprints (" + std::to_string(site.fingerprints.size()) + ")");
    legend.push_back({kBlack, "fingerprint (Wi-Fi scan)", 'r'});
  }
}

/// AP icons at their estimated positions (fixed: filled diamond; temporary: hollow dashed diamond), labels placed
/// without overlap (after `labels`' earlier ones). Records them in the sidecar under "aps".
void draw_aps(MapCanvas& c, const SiteData& site, const MapStyle& style, json& sidecar,
              std::vector<MapCanvas::LegendItem>& legend, detail::LabelPlacer& labels) {
  sidecar["aps"] = json::array();
  if (!style.draw_aps || site.aps.empty()) return;
  const cv::Scalar fill(255, 255, 255);
  std::size_t fixed = 0, temporary = 0, outside = 0;
  std::vector<std::pair<cv::Point, const ApMarker*>> shown;
  for (const auto& a : site.aps) {
    const cv::Point p = c.to_pxi(a.position_map.x(), a.position_map.y());
    if (!c.panel().contains(p)) {
      ++outside;
      continue;
    }
    detail::marker(c.image(), p, a.temporary ? 'D' : 'd', 7, fill);
    labels.block({p.x - 8, p.y - 8, 17, 17});
    shown.emplace_back(p, &a);
    (a.temporary ? temporary : fixed)++;
  }
  json list = json::array();
  for (const auto& [p, a] : shown) {
    const std::string text = short_ap_label(*a);
    const bool placed = labels.place(c.image(), p, text, kBlack, 0.4);
    list.push_back({{"mac", format_mac(a->mac)},
                    {"label", text},
                    {"position_m", {a->position_map.x(), a->position_map.y()}},
                    {"sigma_m", a->sigma_m},
                    {"temporary", a->temporary},
                    {"sessions_heard", a->sessions_heard},
                    {"label_drawn", placed}});
  }
  sidecar["aps"] = list;
  sidecar["drawn"].push_back("APs at their estimated positions (" + std::to_string(shown.size()) + ")");
  if (fixed) legend.push_back({fill, "AP, fixed (" + std::to_string(fixed) + ")", 'd'});
  if (temporary)
    legend.push_back({fill, "AP, temporary: not heard in every session (" + std::to_string(temporary) + ")", 'D'});
  if (outside) legend.push_back({kBlack, std::to_string(outside) + " APs outside the view", ' '});
}

void background_legend(std::vector<MapCanvas::LegendItem>& legend, bool interpolated_note) {
  legend.push_back({detail::bgr(MapColours::kOccupied), "occupied (wall)", 's'});
  legend.push_back({detail::bgr(MapColours::kFree),
                    interpolated_note ? "free, not measured (no fingerprint in reach)" : "free", 's'});
  legend.push_back({detail::bgr(MapColours::kUnknown), "unmapped", 's'});
}

std::string interp_label(const InterpolationConfig& c) {
  if (c.method == InterpolationMethod::Idw)
    return "IDW p=" + detail::fmt(c.idw_power, 1) + ", geodesic reach " + detail::fmt(c.max_distance_m, 1) + " m";
  return "GP (SE x Wendland, l=" + detail::fmt(c.gp_length_scale_m, 1) +
         " m, sf=" + detail::fmt(c.gp_signal_sigma_db, 0) + " dB, sn=" + detail::fmt(c.gp_noise_sigma_db, 1) +
         " dB), geodesic reach " + detail::fmt(c.max_distance_m, 1) + " m";
}

// Bounding box of points grown by margin and clipped to the grid; the whole grid when margin <= 0 or no point.
void items_extent(const std::vector<Eigen::Vector2d>& pts, double margin, const GridGeometry& g, Eigen::Vector2d& mn,
                  Eigen::Vector2d& mx) {
  mn = {g.origin_x, g.origin_y};
  mx = {g.max_x(), g.max_y()};
  if (margin <= 0 || pts.empty()) return;
  Eigen::Vector2d a = pts.front(), b = pts.front();
  for (const auto& p : pts) {
    a = a.cwiseMin(p);
    b = b.cwiseMax(p);
  }
  a.array() -= margin;
  b.array() += margin;
  mn = a.cwiseMax(mn);
  mx = b.cwiseMin(mx);
  if (!(mx.x() > mn.x()) || !(mx.y() > mn.y())) {
    mn = a;
    mx = b;
  }
}

}  // namespace

ViewResult render_heatmap(const SiteData& site, const HeatmapOptions& o, const std::string& png_path) {
  FreeSpaceGrid carved;
  const FreeSpaceGrid& grid = site_free_space(site, o.free_space_config, carved);
  const RadioSamples samples = RadioSamples::from_fingerprints(site.fingerprints);
  if (samples.positions.empty()) throw UsageError("heatmap: the site has no fingerprint");
  const RadioLayerResult layer = compute_radio_layer(grid, samples, o.layer);
  const auto& g = grid.geometry;
  MapCanvas c({g.origin_x, g.origin_y}, {g.max_x(), g.max_y()}, g.resolution, o.style);
  c.draw_free_space(grid);
  json side = common_sidecar(site, grid, c);

  const double lo = o.color_min_dbm, hi = o.color_max_dbm;
  if (!(hi > lo)) throw UsageError("heatmap: colour scale max must be above min");
  const HeatmapMode mode = o.layer.mode;
  const bool rssi_layer = mode == HeatmapMode::Ap || mode == HeatmapMode::Strongest || mode == HeatmapMode::Second;
  const bool requirement = rssi_layer && o.scale == RssiScale::Requirement;
  if (requirement && !(o.good_dbm > o.fair_dbm))
    throw UsageError("heatmap: the requirement scale needs good > fair (got " + detail::fmt(o.good_dbm, 1) + " and " +
                     detail::fmt(o.fair_dbm, 1) + " dBm)");
  // Okabe-Ito: bluish green / orange / vermillion, also apart in lightness.
  const Rgb kGood = {0, 158, 115}, kFair = {230, 159, 0}, kPoor = {213, 94, 0};
  const double max_count = std::max(1.0, std::isnan(layer.value_max) ? 1.0 : double(layer.value_max));
  const bool count_layer = mode == HeatmapMode::Count || mode == HeatmapMode::CoChannel;
  if (count_layer)
    c.draw_raster(layer.raster, grid, [&](float v) { return viridis(v / max_count); });
  else if (mode == HeatmapMode::Coverage)
    c.draw_raster(layer.raster, grid,
                  [&](float v) { return v > 0.5f ? MapColours::kCovered : MapColours::kNotCovered; });
  else if (requirement)
    c.draw_raster(layer.raster, grid,
                  [&](float v) { return v >= o.good_dbm ? kGood : (v >= o.fair_dbm ? kFair : kPoor); });
  else
    c.draw_raster(layer.raster, grid, [&](float v) { return viridis((v - lo) / (hi - lo)); });
  side["drawn"].push_back("free-space background (" + grid.source + ")");
  side["drawn"].push_back("heatmap: " + to_string(mode));

  std::vector<MapCanvas::LegendItem> legend;
  draw_survey(c, site, o.style, side, legend);
  detail::LabelPlacer labels(c.panel());
  draw_aps(c, site, o.style, side, legend, labels);

  std::string what, bar_label;
  const std::string thr = detail::fmt(o.layer.threshold_dbm, 0);
  switch (mode) {
    case HeatmapMode::Ap:
      what = "RSSI of " + layer.ap_label;
      bar_label = "RSSI [dBm]";
      break;
    case HeatmapMode::Strongest:
      what = "strongest AP RSSI";
      bar_label = "RSSI [dBm]";
      break;
    case HeatmapMode::Second:
      what = "second-strongest AP RSSI (roaming)";
      bar_label = "RSSI [dBm]";
      break;
    case HeatmapMode::Count:
      what = "APs at or above " + thr + " dBm";
      bar_label = "APs [count]";
      break;
    case HeatmapMode::Coverage:
      what = "coverage at " + thr + " dBm";
      break;
    case HeatmapMode::CoChannel:
      what = "APs sharing the strongest 2.4 GHz AP's channel (overlapping channels, >= " + thr + " dBm)";
      bar_label = "co-channel APs";
      break;
  }
  const std::string title = o.style.title.empty() ? site_title(site) + ": " + what : o.style.title;
  const std::string sub = interp_label(o.layer.interpolation) + "; " + detail::fmt(g.resolution, 2) +
                          " m cells; interpolated only inside free space";
  c.draw_frame(title, sub);
  int y = c.panel().y + 14;
  if (mode == HeatmapMode::Coverage) {
    y = c.draw_legend({{detail::bgr(MapColours::kCovered), ">= " + thr + " dBm", 's'},
                       {detail::bgr(MapColours::kNotCovered), "< " + thr + " dBm", 's'}},
                      y);
  } else if (requirement) {
    // The share of the interpolated free space in each class (what a survey engineer signs off on).
    std::size_t n_good = 0, n_fair = 0, n_poor = 0;
    for (std::size_t k = 0; k < layer.raster.values.size(); ++k) {
      const float v = layer.raster.values[k];
      if (v != v || grid.cells[k] != CellState::Free) continue;
      (v >= o.good_dbm ? n_good : (v >= o.fair_dbm ? n_fair : n_poor))++;
    }
    const double n = std::max<std::size_t>(1, n_good + n_fair + n_poor);
    const std::string good = detail::fmt(o.good_dbm, 0), fair = detail::fmt(o.fair_dbm, 0);
    y = c.draw_legend(
        {{kBlack, bar_label, ' '},
         {detail::bgr(kGood), ">= " + good + " dBm: good (" + detail::fmt(100.0 * n_good / n, 1) + " %)", 's'},
         {detail::bgr(kFair), fair + " .. " + good + " dBm: fair (" + detail::fmt(100.0 * n_fair / n, 1) + " %)", 's'},
         {detail::bgr(kPoor), "< " + fair + " dBm: poor (" + detail::fmt(100.0 * n_poor / n, 1) + " %)", 's'}},
        y);
    side["requirement"] = {{"good_dbm", o.good_dbm},
                           {"fair_dbm", o.fair_dbm},
                           {"cells_good", n_good},
                           {"cells_fair", n_fair},
                           {"cells_poor", n_poor}};
  } else {
    const double blo = count_layer ? 0 : lo, bhi = count_layer ? max_count : hi;
    std::vector<std::pair<double, std::string>> marks;
    if (rssi_layer) marks = {{o.good_dbm, detail::fmt(o.good_dbm, 0)}, {o.fair_dbm, detail::fmt(o.fair_dbm, 0)}};
    c.draw_colorbar(bar_label, blo, bhi, y, marks);
    y += std::min(260, std::max(120, c.image().rows - y - 160)) + 40;
  }
  background_legend(legend, true);
  c.draw_legend(legend, y);
  side["labels"] = labels.to_json();

  side["layer"] = {{"mode", to_string(mode)},
                   {"quantity", layer.quantity},
                   {"unit", layer.unit},
                   {"threshold_dbm", o.layer.threshold_dbm},
                   {"min_times_heard", o.layer.min_times_heard},
                   {"cells_free", layer.cells_free},
                   {"cells_interpolated", layer.cells_interpolated},
                   {"value_min", std::isnan(layer.value_min) ? json(nullptr) : json(layer.value_min)},
                   {"value_max", std::isnan(layer.value_max) ? json(nullptr) : json(layer.value_max)}};
  if (mode == HeatmapMode::Ap) side["layer"]["ap"] = layer.ap_label;
  json aps = json::array();
  for (Mac m : layer.aps_used) aps.push_back(format_mac(m));
  side["layer"]["aps_used"] = aps;
  side["interpolation"] = detail::to_json(o.layer.interpolation);
  side["interpolation"]["samples_used"] = layer.interpolation.samples_used;
  side["interpolation"]["samples_dropped"] = layer.interpolation.samples_dropped;
  side["interpolation"]["gp_jitter"] = layer.interpolation.gp_jitter;
  if (mode == HeatmapMode::Coverage)
    side["colour_scale"] = {
        {"type", "binary"}, {"covered_rgb", MapColours::kCovered}, {"not_covered_rgb", MapColours::kNotCovered}};
  else if (count_layer)
    side["colour_scale"] = {{"type", "viridis"}, {"min", 0}, {"max", max_count}, {"unit", "APs"}};
  else if (requirement)
    side["colour_scale"] = {{"type", "requirement"},
                            {"good_dbm", o.good_dbm},
                            {"fair_dbm", o.fair_dbm},
                            {"good_rgb", kGood},
                            {"fair_rgb", kFair},
                            {"poor_rgb", kPoor},
                            {"not_measured_rgb", MapColours::kFree},
                            {"unit", "dBm"}};
  else
    side["colour_scale"] = {{"type", "viridis"}, {"min", lo},       {"max", hi},
                            {"unit", "dBm"},     {"clamped", true}, {"marked_dbm", {o.good_dbm, o.fair_dbm}}};
  side["background_rgb"] = {{"unknown", MapColours::kUnknown},
                            {"free_not_interpolated", MapColours::kFree},
                            {"occupied", MapColours::kOccupied}};
  ViewResult r = detail::publish(c.image(), side, png_path, "heatmap");
  r.extent_min = c.min();
  r.extent_max = c.max();
  return r;
}

ViewResult render_coverage_gaps(const SiteData& site, const GapOptions& o, const std::string& png_path) {
  FreeSpaceGrid carved;
  const FreeSpaceGrid& grid = site_free_space(site, o.free_space_config, carved);
  const RadioSamples samples = RadioSamples::from_fingerprints(site.fingerprints);
  const GapResult gaps = find_coverage_gaps(grid, samples, o.gaps);
  const auto& g = grid.geometry;
  MapCanvas c({g.origin_x, g.origin_y}, {g.max_x(), g.max_y()}, g.resolution, o.style);
  c.draw_free_space(grid);
  json side = common_sidecar(site, grid, c);
  // Covered free space in pale green, gaps in red.
  Raster mask;
  mask.geometry = g;
  mask.values.resize(g.size());
  for (std::size_t k = 0; k < g.size(); ++k) mask.values[k] = gaps.reason[k];
  // Colour-blind safe: covered pale blue-green; not measured light grey-violet with a hatch; measured weak
  // vermillion; too few APs orange (Okabe-Ito hues).
  const Rgb covered = {190, 225, 210}, not_measured = {200, 185, 215}, weak = {213, 94, 0}, few = {230, 159, 0};
  c.draw_raster(mask, grid, [&](float v) {
    const int k = static_cast<int>(v);
    return k == 1 ? not_measured : (k == 2 ? weak : (k == 3 ? few : covered));
  });
  // Hatch the not-measured cells (every 6th diagonal pixel) so that they read apart from a weak gap in grey print.
  for (int v = c.panel().y; v < c.panel().y + c.panel().height; ++v)
    for (int u = c.panel().x; u < c.panel().x + c.panel().width; ++u) {
      if ((u + v) % 6) continue;
      const Eigen::Vector2d p = c.to_map(u, v);
      const int i = g.col_of(p.x()), j = g.row_of(p.y());
      if (g.contains(i, j) && grid.is_free(i, j) && gaps.reason[g.index(i, j)] == 1)
        c.image().at<cv::Vec3b>(v, u) = cv::Vec3b(120, 90, 110);
    }
  side["drawn"].push_back(
      "free space: covered (pale green), gaps not measured (hatched violet), measured weak (vermillion), too few APs "
      "(orange)");
  std::vector<MapCanvas::LegendItem> legend;
  draw_survey(c, site, o.style, side, legend);
  detail::LabelPlacer labels(c.panel());
  // Label the listed gaps.
  json list = json::array();
  for (std::size_t k = 0; k < gaps.gaps.size(); ++k) {
    const Gap& gp = gaps.gaps[k];
    const cv::Point a = c.to_pxi(gp.min.x(), gp.max.y()), b = c.to_pxi(gp.max.x(), gp.min.y());
    cv::rectangle(c.image(), a, b, cv::Scalar(0, 0, 150), 1);
    const cv::Point ctr = c.to_pxi(gp.centroid.x(), gp.centroid.y());
    const std::string s = "#" + std::to_string(k + 1);
    labels.place(c.image(), ctr, s, kBlack, 0.45);
    list.push_back({{"id", k + 1},
                    {"area_m2", gp.area_m2},
                    {"centroid_m", {gp.centroid.x(), gp.centroid.y()}},
                    {"bbox_m", {{"min", {gp.min.x(), gp.min.y()}}, {"max", {gp.max.x(), gp.max.y()}}}},
                    {"cells", gp.cells},
                    {"cells_far_from_fingerprints", gp.cells_far},
                    {"cells_below_rssi", gp.cells_weak},
                    {"cells_few_aps", gp.cells_few_aps},
                    {"reason", gp.main_reason()},
                    {"area_by_reason_m2",
                     {{"not_measured", gp.area_not_measured_m2},
                      {"measured_weak", gp.area_measured_weak_m2},
                      {"measured_few_aps", gp.area_measured_few_aps_m2}}}});
  }
  draw_aps(c, site, o.style, side, legend, labels);
  side["labels"] = labels.to_json();
  std::string crit;
  if (o.gaps.max_fingerprint_distance_m > 0)
    crit += "> " + detail::fmt(o.gaps.max_fingerprint_distance_m, 1) + " m from a fingerprint";
  if (!std::isnan(o.gaps.min_rssi_dbm))
    crit += std::string(crit.empty() ? "" : " or ") + "strongest < " + detail::fmt(o.gaps.min_rssi_dbm, 0) + " dBm";
  if (o.gaps.min_aps > 0)
    crit += std::string(crit.empty() ? "" : " or ") + "< " + std::to_string(o.gaps.min_aps) +
            " APs >= " + detail::fmt(o.gaps.count_rssi_dbm, 0) + " dBm";
  const std::string title = o.style.title.empty()
                                ? site_title(site) + ": coverage gaps (" + std::to_string(gaps.gaps.size()) + ", " +
                                      detail::fmt(gaps.gap_area_m2, 1) + " m2)"
                                : o.style.title;
  c.draw_frame(title, "gap = free space " + crit + "; " + interp_label(o.gaps.radio.interpolation));
  legend.insert(legend.begin(),
                {detail::bgr(not_measured),
                 "gap, not measured: " + detail::fmt(gaps.not_measured_area_m2, 1) + " m2 (survey)", 's'});
  legend.insert(legend.begin() + 1,
                {detail::bgr(weak), "gap, measured weak: " + detail::fmt(gaps.measured_weak_area_m2, 1) + " m2", 's'});
  std::size_t at = 2;
  if (o.gaps.min_aps > 0)
    legend.insert(
        legend.begin() + at++,
        {detail::bgr(few), "gap, too few APs: " + detail::fmt(gaps.measured_few_aps_area_m2, 1) + " m2", 's'});
  legend.insert(legend.begin() + at, {detail::bgr(covered), "covered free space (#id = gap)", 's'});
  background_legend(legend, false);
  c.draw_legend(legend, c.panel().y + 14);

  side["criteria"] = {{"max_fingerprint_distance_m", o.gaps.max_fingerprint_distance_m},
                      {"min_rssi_dbm", std::isnan(o.gaps.min_rssi_dbm) ? json(nullptr) : json(o.gaps.min_rssi_dbm)},
                      {"min_aps", o.gaps.min_aps},
                      {"count_rssi_dbm", o.gaps.count_rssi_dbm},
                      {"min_area_m2", o.gaps.min_area_m2},
                      {"distance", "geodesic over free space"}};
  side["interpolation"] = detail::to_json(o.gaps.radio.interpolation);
  side["gaps"] = list;
  side["free_area_m2"] = gaps.free_area_m2;
  side["gap_area_m2"] = gaps.gap_area_m2;
  side["gap_area_by_reason_m2"] = {{"not_measured", gaps.not_measured_area_m2},
                                   {"measured_weak", gaps.measured_weak_area_m2},
                                   {"measured_few_aps", gaps.measured_few_aps_area_m2}};
  side["unlisted_small_gaps"] = gaps.unlisted_small;
  side["colour_scale"] = {{"type", "categorical"},
                          {"not_measured_rgb", not_measured},
                          {"not_measured_hatch_rgb", {110, 90, 120}},
                          {"measured_weak_rgb", weak},
                          {"few_aps_rgb", few},
                          {"covered_rgb", covered}};
  ViewResult r = detail::publish(c.image(), side, png_path, "gaps");
  r.gaps = gaps.gaps;
  r.extent_min = c.min();
  r.extent_max = c.max();
  return r;
}

namespace {

std::vector<Eigen::Vector3f> load_query_scan(const QueryDoc& q, const std::string& source) {
  if (q.scan_file.empty()) return {};
  namespace fs = std::filesystem;
  fs::path p(q.scan_file);
  if (p.is_relative() && !fs::exists(p) && source != "(inline JSON)") {
    const fs::path beside = fs::path(source).parent_path() / p;
    if (fs::exists(beside)) p = beside;
  }
  if (!fs::exists(p))
    throw InputError(source, 0, "scan_file",
                     "'" + q.scan_file + "' not found (looked in the working directory" +
                         (source != "(inline JSON)" && p.is_relative() ? " and beside " + source : std::string()) +
                         ")");
  return io::read_scan(p.string()).points;
}

// Okabe-Ito colours (colour-blind safe), with distinct shapes so that nothing is told apart by colour alone.
const cv::Scalar kPassColour = detail::bgr(0, 158, 115), kFailColour = detail::bgr(213, 94, 0);

/// Candidates of one branch whose markers fall within `px` of each other share one label ("W2,3,5").
struct LabelGroup {
  cv::Point anchor;
  std::string text;
};
std::vector<LabelGroup> group_labels(const std::vector<cv::Point>& pts, const std::string& prefix, int px) {
  std::vector<LabelGroup> out;
  std::vector<bool> used(pts.size(), false);
  for (std::size_t a = 0; a < pts.size(); ++a) {
    if (used[a]) continue;
    std::string t = prefix + std::to_string(a + 1);
    for (std::size_t b = a + 1; b < pts.size(); ++b)
      if (!used[b] && std::abs(pts[b].x - pts[a].x) <= px && std::abs(pts[b].y - pts[a].y) <= px) {
        used[b] = true;
        t += "," + std::to_string(b + 1);
      }
    out.push_back({pts[a], t});
  }
  return out;
}

cv::Rect around(cv::Point p, int r) { return {p.x - r, p.y - r, 2 * r + 1, 2 * r + 1}; }

/// The line of text that states a query's verdict, and the verdict word.
std::string verdict_line(const QueryDoc& q, const std::optional<QueryVerdict>& v, bool* failed) {
  const std::string err = q.fused_error_m ? detail::fmt(*q.fused_error_m, 2) + " m" : std::string("n/a");
  if (v) {
    *failed = !v->passed;
    if (v->passed) {
      std::string s = "PASS: place correct, fused top-1 " + err + " from the truth";
      if (q.registration_error_m) s += ", registration error " + detail::fmt(*q.registration_error_m, 2) + " m";
      return s;
    }
    std::string s = "FAIL: ";
    for (std::size_t i = 0; i < v->reasons.size(); ++i) s += (i ? "; " : "") + v->reasons[i];
    if (v->reasons.empty()) s += "(no reason given)";
    return s;
  }
  *failed = q.correct && !*q.correct;
  if (!q.correct) return "no verdict (the document has no ground truth)";
  return *q.correct ? "place correct: fused top-1 " + err + " from the truth (<= 3 m)"
                    : "place WRONG: fused top-1 " + err + " from the truth (> 3 m)";
}

}  // namespace

ViewResult render_query_overlay(const SiteData& site, const std::string& query_json, const std::string& png_path,
                                const OverlayOptions& o) {
  std::string source;
  const std::string text = json_argument_text(query_json, &source);
  return render_query_overlay(site, eval::read_query_json(text, source), source, png_path, o);
}

RssiScale rssi_scale_from_string(const std::string& s) {
  if (s == "continuous") return RssiScale::Continuous;
  if (s == "requirement") return RssiScale::Requirement;
  throw UsageError("unknown colour scale '" + s + "' (valid: continuous, requirement)");
}

TrajectoryColour trajectory_colour_from_string(const std::string& s) {
  if (s == "correct") return TrajectoryColour::Correctness;
  if (s == "verdict") return TrajectoryColour::Verdict;
  if (s == "error") return TrajectoryColour::Error;
  throw UsageError("unknown trajectory colouring '" + s + "' (valid: correct, verdict, error)");
}

ViewResult render_query_overlay(const SiteData& site, const eval::QueryRecord& query, const std::string& source,
                                const std::string& png_path, const OverlayOptions& o) {
  QueryDoc q = query_doc(query, source, "");
  if (!q.fused_error_m && q.gt_position && q.fused_position)  // a document without the error: measure it here
    q.fused_error_m = (*q.fused_position - *q.gt_position).norm();
  FreeSpaceGrid carved;
  const FreeSpaceGrid& grid = site_free_space(site, FreeSpaceConfig{}, carved);
  const std::vector<Eigen::Vector3f> scan = load_query_scan(q, source);
  std::vector<Eigen::Vector3f> scan_map;
  if (q.T_map_robot) {
    const Eigen::Matrix3d R = q.T_map_robot->block<3, 3>(0, 0);
    const Eigen::Vector3d t = q.T_map_robot->block<3, 1>(0, 3);
    scan_map.reserve(scan.size());
    for (const auto& p : scan) scan_map.push_back((R * p.cast<double>() + t).cast<float>());
  }
  std::vector<Eigen::Vector2d> items;
  if (q.gt_position) items.push_back(q.gt_position->head<2>());
  if (q.fused_position) items.push_back(q.fused_position->head<2>());
  const int k_max = std::max(0, o.top_k);
  const int n_lidar = std::min<int>(k_max, q.lidar.size()), n_wifi = std::min<int>(k_max, q.wifi.size());
  for (int k = 0; k < n_lidar; ++k) items.push_back(q.lidar[k].position.head<2>());
  for (int k = 0; k < n_wifi; ++k) items.push_back(q.wifi[k].position.head<2>());
  if (q.T_map_robot) items.push_back(q.T_map_robot->block<2, 1>(0, 3));
  Eigen::Vector2d mn, mx;
  items_extent(items, o.margin_m, grid.geometry, mn, mx);

  bool failed = false;
  const std::string verdict = verdict_line(q, o.verdict, &failed);
  std::string sub = "branch: " + (q.fused_branch.empty() ? std::string("?") : q.fused_branch);
  if (!q.fused_reason.empty()) sub += " (" + q.fused_reason + ")";
  if (q.T_map_robot)
    sub += "; registration " + std::string(q.registration_converged ? "converged" : "NOT converged") + ", fitness " +
           detail::fmt(q.registration_fitness, 3);
  if (!q.registration_converged && !q.registration_reason.empty()) sub += " (" + q.registration_reason + ")";
  // Header: the subtitle, then the verdict (wrapped; up to 3 lines).
  MapCanvas probe(mn, mx, grid.geometry.resolution, o.style);
  const int verdict_lines =
      std::min<int>(3, std::max<std::size_t>(1, detail::wrap_text(verdict, probe.image().cols - 20).size()));
  const int sub_lines =
      std::min<int>(2, std::max<std::size_t>(1, detail::wrap_text(sub, probe.image().cols - 20).size()));
  MapCanvas c(mn, mx, grid.geometry.resolution, o.style, sub_lines + verdict_lines);
  c.draw_free_space(grid);
  json side = common_sidecar(site, grid, c);
  std::vector<MapCanvas::LegendItem> legend;
  const cv::Scalar verdict_colour = failed ? kFailColour : kPassColour;
  legend.push_back(
      {verdict_colour, std::string("verdict: ") + (failed ? "FAIL" : (q.correct || o.verdict ? "PASS" : "?")), 's'});
  if (failed) legend.push_back({cv::Scalar(0, 0, 0), verdict.substr(verdict.find(':') + 2), ' '});
  if (o.style.draw_trajectory && site.trajectory.size() > 1) {
    c.draw_trajectory(site.trajectory, cv::Scalar(150, 150, 150), 2);
    legend.push_back({cv::Scalar(150, 150, 150), "survey trajectory", 'l'});
    side["drawn"].push_back("survey trajectory");
  }
  const cv::Scalar scan_col = detail::bgr(204, 121, 167), blue = detail::bgr(0, 114, 178),
                   orange = detail::bgr(230, 159, 0), fused_col = detail::bgr(0, 158, 115);
  if (!scan_map.empty()) {
    for (const auto& p : scan_map) {
      const cv::Point px = c.to_pxi(p.x(), p.y());
      if (c.panel().contains(px)) cv::circle(c.image(), px, 1, scan_col, cv::FILLED);
    }
    legend.push_back({scan_col, "query scan, registered", '.'});
    side["drawn"].push_back("query scan registered by T_map_robot (" + std::to_string(scan_map.size()) + " points)");
  }
  detail::LabelPlacer labels(c.panel());
  std::vector<cv::Point> lidar_px, wifi_px;
  for (int k = 0; k < n_lidar; ++k) lidar_px.push_back(c.to_pxi(q.lidar[k].position.x(), q.lidar[k].position.y()));
  for (int k = 0; k < n_wifi; ++k) wifi_px.push_back(c.to_pxi(q.wifi[k].position.x(), q.wifi[k].position.y()));
  for (int k = n_lidar - 1; k >= 0; --k) detail::marker(c.image(), lidar_px[k], 'o', 8, blue);
  for (int k = n_wifi - 1; k >= 0; --k) detail::marker(c.image(), wifi_px[k], '^', 6, orange);
  for (const auto& p : lidar_px) labels.block(around(p, 9));
  for (const auto& p : wifi_px) labels.block(around(p, 7));
  if (n_lidar) legend.push_back({blue, "LiDAR top-" + std::to_string(n_lidar) + " (L1 = best)", 'o'});
  if (n_wifi) legend.push_back({orange, "Wi-Fi top-" + std::to_string(n_wifi) + " (W1 = best)", '^'});
  cv::Point gt_px, fused_px;
  if (q.gt_position) {
    gt_px = c.to_pxi(q.gt_position->x(), q.gt_position->y());
    cv::circle(c.image(), gt_px, std::max(3, static_cast<int>(std::lround(3.0 * c.px_per_m()))), kBlack, 1,
               cv::LINE_AA);
    detail::marker(c.image(), gt_px, 'x', 7, kBlack);
    labels.block(around(gt_px, 8));
    legend.push_back({kBlack, "ground truth, 3 m circle", 'x'});
    side["drawn"].push_back("ground truth with the 3 m correctness circle");
  }
  cv::Point reg_px;
  if (q.T_map_robot) {
    const Eigen::Vector3d t = q.T_map_robot->block<3, 1>(0, 3);
    const Eigen::Vector3d fwd = q.T_map_robot->block<3, 1>(0, 0);
    reg_px = c.to_pxi(t.x(), t.y());
    const cv::Point b = c.to_pxi(t.x() + 2.0 * fwd.x(), t.y() + 2.0 * fwd.y());
    cv::arrowedLine(c.image(), reg_px, b, scan_col, 2, cv::LINE_AA, 0, 0.3);
    labels.block(cv::boundingRect(std::vector<cv::Point>{reg_px, b}));
    legend.push_back({scan_col, "registered pose + heading", 'l'});
  }
  if (q.fused_position) fused_px = c.to_pxi(q.fused_position->x(), q.fused_position->y());
  // Truth -> estimate: a line with the measured error (the fused top-1's, and the registered pose's).
  json error_lines = json::array();
  if (q.gt_position && q.fused_position && q.fused_error_m) {
    cv::line(c.image(), gt_px, fused_px, kBlack, 1, cv::LINE_AA);
    error_lines.push_back({{"to", "fused"}, {"error_m", *q.fused_error_m}});
  }
  if (q.gt_position && q.T_map_robot && q.registration_error_m) {
    cv::line(c.image(), gt_px, reg_px, scan_col, 1, cv::LINE_AA);
    error_lines.push_back({{"to", "registered pose"}, {"error_m", *q.registration_error_m}});
  }
  if (q.fused_position) {
    detail::marker(c.image(), fused_px, '*', 12, fused_col);
    labels.block(around(fused_px, 12));
    legend.push_back({fused_col, "fused choice", '*'});
  }
  if (!error_lines.empty()) legend.push_back({kBlack, "truth -> estimate, error [m]", 'l'});
  // Labels last (they avoid every marker and each other): errors first, then the candidates' ranks.
  if (q.gt_position && q.fused_position && q.fused_error_m)
    labels.place(c.image(), (gt_px + fused_px) / 2, detail::fmt(*q.fused_error_m, 2) + " m", kBlack, 0.45, 90, false);
  if (q.gt_position && q.T_map_robot && q.registration_error_m)
    labels.place(c.image(), (gt_px + reg_px) / 2, "reg " + detail::fmt(*q.registration_error_m, 2) + " m", scan_col,
                 0.42, 90, false);
  for (const auto& g : group_labels(lidar_px, "L", 10)) labels.place(c.image(), g.anchor, g.text, blue);
  for (const auto& g : group_labels(wifi_px, "W", 10)) labels.place(c.image(), g.anchor, g.text, orange);
  draw_aps(c, site, o.style, side, legend, labels);

  const std::string who =
      o.query_label.empty() ? (q.index ? "query " + std::to_string(*q.index) : std::string("query")) : o.query_label;
  const std::string word = o.verdict ? (failed ? "FAIL" : "PASS")
                                     : (!q.correct ? "no verdict"
                                        : failed   ? "WRONG"
                                                   : "correct");
  const std::string title =
      o.style.title.empty() ? site_title(site) + ": relocalization of " + who + " (" + word + ")" : o.style.title;
  c.draw_frame(title, sub + "\n" + verdict, failed ? detail::bgr(170, 60, 0) : kBlack);
  background_legend(legend, false);
  const int legend_end = c.draw_legend(legend, c.panel().y + 14);
  (void)legend_end;
  auto pos = [](const Eigen::Vector3d& p) { return json{p.x(), p.y(), p.z()}; };
  auto opt = [](const std::optional<double>& v) { return v ? json(*v) : json(nullptr); };
  side["query"] = {{"source", source},
                   {"gt_position", q.gt_position ? pos(*q.gt_position) : json(nullptr)},
                   {"fused_position", q.fused_position ? pos(*q.fused_position) : json(nullptr)},
                   {"branch", q.fused_branch},
                   {"reason", q.fused_reason},
                   {"correct", q.correct ? json(*q.correct) : json(nullptr)},
                   {"fused_error_m", opt(q.fused_error_m)},
                   {"registration_error_m", opt(q.registration_error_m)},
                   {"lidar_drawn", n_lidar},
                   {"wifi_drawn", n_wifi},
                   {"scan_file", q.scan_file},
                   {"scan_points", scan_map.size()}};
  side["verdict"] = {
      {"failed", failed}, {"from", o.verdict ? "check" : "place correctness"}, {"line", verdict}, {"title", title}};
  side["error_lines"] = error_lines;
  side["labels"] = labels.to_json();
  side["colour_scale"] = {{"type", "categorical"}, {"palette", "Okabe-Ito"}};
  ViewResult r = detail::publish(c.image(), side, png_path, "overlay");
  r.extent_min = c.min();
  r.extent_max = c.max();
  return r;
}

ViewResult render_eval_trajectory(const SiteData& site, const std::string& eval_json, const std::string& png_path,
                                  const OverlayOptions& o) {
  std::string source;
  const std::string text = json_argument_text(eval_json, &source);
  return render_eval_trajectory(site, eval::read_eval_json(text, source), source, png_path, o);
}

ViewResult render_eval_trajectory(const SiteData& site, const eval::EvalDocument& eval, const std::string& source,
                                  const std::string& png_path, const OverlayOptions& o) {
  const EvalDoc e = eval_doc(eval, source);
  if (o.colour_by == TrajectoryColour::Verdict && o.query_verdicts.size() != e.queries.size())
    throw UsageError("trajectory: coloured by verdict needs one verdict per query (" +
                     std::to_string(o.query_verdicts.size()) + " for " + std::to_string(e.queries.size()) + ")");
  FreeSpaceGrid carved;
  const FreeSpaceGrid& grid = site_free_space(site, FreeSpaceConfig{}, carved);
  const auto& g = grid.geometry;
  MapCanvas c({g.origin_x, g.origin_y}, {g.max_x(), g.max_y()}, g.resolution, o.style);
  c.draw_free_space(grid);
  json side = common_sidecar(site, grid, c);
  std::vector<MapCanvas::LegendItem> legend;
  if (o.style.draw_trajectory && site.trajectory.size() > 1) {
    c.draw_trajectory(site.trajectory, cv::Scalar(150, 150, 150), 2);
    legend.push_back({cv::Scalar(150, 150, 150), "survey trajectory", 'l'});
    side["drawn"].push_back("survey trajectory");
  }
  const cv::Scalar grey(120, 120, 120);
  const double radius = e.correct_radius_m;
  const double scale_max = o.error_scale_max_m > 0 ? o.error_scale_max_m : radius;
  std::size_t n_ok = 0, n_bad = 0, n_unknown = 0, n_nopos = 0;
  auto where = [](const QueryDoc& q) -> const Eigen::Vector3d* {
    return q.gt_position ? &*q.gt_position : (q.fused_position ? &*q.fused_position : nullptr);
  };
  // Error view: the query trajectory as segments coloured by the error of the estimate (as evo_ape).
  if (o.colour_by == TrajectoryColour::Error) {
    const Eigen::Vector3d* prev = nullptr;
    for (const auto& q : e.queries) {
      const Eigen::Vector3d* p = where(q);
      if (!p) continue;
      const auto err = q.estimate_error_m();
      if (prev && err) {
        const Rgb col = viridis(std::min(1.0, *err / scale_max));
        cv::line(c.image(), c.to_pxi(prev->x(), prev->y()), c.to_pxi(p->x(), p->y()), detail::bgr(col), 3, cv::LINE_AA);
      }
      prev = p;
    }
  }
  std::string title_what;
  for (int pass = 0; pass < 2; ++pass)  // failures on top
    for (std::size_t k = 0; k < e.queries.size(); ++k) {
      const QueryDoc& q = e.queries[k];
      const Eigen::Vector3d* p = where(q);
      bool bad = false, known = true;
      if (o.colour_by == TrajectoryColour::Verdict) {
        bad = !o.query_verdicts[k].passed;
      } else if (o.colour_by == TrajectoryColour::Error) {
        const auto err = q.estimate_error_m();
        known = err.has_value();
        bad = err && *err > scale_max;
      } else {
        known = q.correct.has_value();
        bad = q.correct && !*q.correct;
      }
      if (bad != (pass == 1)) continue;
      if (!p) {
        ++n_nopos;
        continue;
      }
      const cv::Point px = c.to_pxi(p->x(), p->y());
      if (!known) {
        ++n_unknown;
        cv::circle(c.image(), px, 4, grey, cv::FILLED, cv::LINE_AA);
        continue;
      }
      (bad ? n_bad : n_ok)++;
      if (o.colour_by == TrajectoryColour::Error) {
        const double err = *q.estimate_error_m();
        const cv::Scalar col = detail::bgr(viridis(std::min(1.0, err / scale_max)));
        if (bad) {
          detail::marker(c.image(), px, 'x', 5, kBlack);
          detail::marker(c.image(), px, 'x', 4, col);
        } else {
          cv::circle(c.image(), px, 4, col, cv::FILLED, cv::LINE_AA);
          cv::circle(c.image(), px, 4, kBlack, 1, cv::LINE_AA);
        }
      } else if (bad) {  // fail: a vermillion X (shape and colour)
        detail::marker(c.image(), px, 'x', 5, kBlack);
        detail::marker(c.image(), px, 'x', 4, kFailColour);
      } else {
        cv::circle(c.image(), px, 4, kPassColour, cv::FILLED, cv::LINE_AA);
        cv::circle(c.image(), px, 4, kBlack, 1, cv::LINE_AA);
      }
    }
  detail::LabelPlacer labels(c.panel());
  draw_aps(c, site, o.style, side, legend, labels);
  side["labels"] = labels.to_json();
  const std::size_t n = n_ok + n_bad;
  const std::string pct = n ? detail::fmt(100.0 * n_ok / n, 1) : std::string("-");
  std::string sub;
  int legend_y = c.panel().y + 14, colorbar_y = -1;
  if (o.colour_by == TrajectoryColour::Verdict) {
    title_what = "the check's verdict per query (" + std::to_string(n_bad) + " of " + std::to_string(n) + " fail)";
    legend.push_back({kPassColour, "query passes (" + std::to_string(n_ok) + ")", 'o'});
    legend.push_back({kFailColour, "query fails (" + std::to_string(n_bad) + ")", 'x'});
    // The failing reasons, by kind (the first words of each reason), most frequent first.
    std::map<std::string, std::size_t> kinds;
    for (const auto& v : o.query_verdicts)
      for (const auto& r : v.reasons) {
        std::string k = r.substr(0, r.find_first_of("0123456789"));
        while (!k.empty() && (k.back() == ' ' || k.back() == '(')) k.pop_back();
        ++kinds[k];
      }
    std::vector<std::pair<std::string, std::size_t>> sorted(kinds.begin(), kinds.end());
    std::stable_sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
    for (const auto& [k, cnt] : sorted) legend.push_back({kBlack, std::to_string(cnt) + " x " + k, ' '});
    sub =
        "queries at their ground-truth position; the verdicts of radiomap check (failing queries are informational); " +
        source;
    side["drawn"].push_back("queries at ground truth: pass = green circle, fail = vermillion X");
    json reasons = json::object();
    for (const auto& [k, cnt] : sorted) reasons[k] = cnt;
    side["fail_reasons"] = reasons;
  } else if (o.colour_by == TrajectoryColour::Error) {
    title_what = "error of the estimate along the query trajectory";
    sub = "error of the registered pose (else the fused top-1) to the ground truth; X = beyond " +
          detail::fmt(scale_max, 1) + " m; " + source;
    colorbar_y = legend_y;
    legend_y += std::min(260, std::max(120, c.image().rows - legend_y - 160)) + 40;
    legend.push_back({kBlack, "beyond " + detail::fmt(scale_max, 1) + " m (" + std::to_string(n_bad) + ")", 'x'});
    side["drawn"].push_back("query trajectory coloured by the estimate's error (viridis)");
  } else {
    title_what = "fused top-1 along the query trajectory (" + pct + " % correct)";
    legend.push_back({kPassColour, "top-1 correct (" + std::to_string(n_ok) + ")", 'o'});
    legend.push_back({kFailColour, "top-1 wrong (" + std::to_string(n_bad) + ")", 'x'});
    sub = "queries drawn at their ground-truth position; correct = within " + detail::fmt(radius, 1) + " m; " + source;
    side["drawn"].push_back("queries at ground truth: green circle = fused top-1 correct, vermillion X = wrong");
  }
  if (n_unknown) legend.push_back({grey, "no verdict (" + std::to_string(n_unknown) + ")", 'o'});
  const std::string title = o.style.title.empty() ? site_title(site) + ": " + title_what : o.style.title;
  c.draw_frame(title, sub);
  if (colorbar_y >= 0) c.draw_colorbar("error [m]", 0.0, scale_max, colorbar_y);
  background_legend(legend, false);
  c.draw_legend(legend, legend_y);
  side["queries"] = {{"source", source},
                     {"coloured_by", o.colour_by == TrajectoryColour::Verdict ? "verdict"
                                     : o.colour_by == TrajectoryColour::Error ? "error"
                                                                              : "correct"},
                     {"good", n_ok},
                     {"bad", n_bad},
                     {"no_verdict", n_unknown},
                     {"no_position", n_nopos}};
  if (o.colour_by == TrajectoryColour::Error)
    side["colour_scale"] = {{"type", "viridis"}, {"min", 0.0}, {"max", scale_max}, {"unit", "m"}, {"clamped", true}};
  else
    side["colour_scale"] = {
        {"type", "categorical"}, {"palette", "Okabe-Ito"}, {"good_rgb", {0, 158, 115}}, {"bad_rgb", {213, 94, 0}}};
  ViewResult r = detail::publish(c.image(), side, png_path, "trajectory");
  r.extent_min = c.min();
  r.extent_max = c.max();
  return r;
}

}  // namespace radiomap::render
