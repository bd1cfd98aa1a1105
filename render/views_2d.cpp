// Top-down views drawn with OpenCV: radio heatmaps, coverage gaps, relocalization overlays, evaluation trajectory.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "canvas.hpp"
#include "radiomap/error.hpp"
#include "radiomap/io/cloud.hpp"
#include "radiomap/render/views.hpp"
#include "view_docs.hpp"

namespace radiomap::render {
namespace {

using detail::MapCanvas;
using nlohmann::json;

const cv::Scalar kBlack(0, 0, 0), kWhite(255, 255, 255);

FreeSpaceGrid site_free_space(const SiteData& site, const FreeSpaceConfig& config) {
  if (!site.free_space.cells.empty()) return site.free_space;
  if (site.trajectory.empty())
    throw UsageError("map view: the site has no free-space grid and no trajectory to carve one from");
  return free_space_from_cloud(site.map_cloud, site.trajectory, config);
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

// Trajectory as a white-cased black line, fingerprints as small black dots.
void draw_survey(MapCanvas& c, const SiteData& site, const MapStyle& style, json& sidecar,
                 std::vector<MapCanvas::LegendItem>& legend) {
  if (style.draw_cloud && !site.map_cloud.empty()) {
    c.draw_cloud(site.map_cloud, cv::Scalar(40, 40, 40));
    sidecar["drawn"].push_back("map cloud points (" + std::to_string(site.map_cloud.size()) + ")");
  }
  if (style.draw_trajectory && site.trajectory.size() > 1) {
    c.draw_trajectory(site.trajectory, kWhite, 4);
    c.draw_trajectory(site.trajectory, kBlack, 1);
    sidecar["drawn"].push_back("survey trajectory (" + std::to_string(site.trajectory.size()) + " poses)");
    legend.push_back({kBlack, "survey trajectory", 'l'});
  }
  if (style.draw_fingerprints && !site.fingerprints.empty()) {
    const auto xy = fingerprint_xy(site);
    c.draw_points(xy, kWhite, 3);
    c.draw_points(xy, kBlack, 2);
    sidecar["drawn"].push_back("fingerprints (" + std::to_string(xy.size()) + ")");
    legend.push_back({kBlack, "fingerprint", '.'});
  }
}

void background_legend(std::vector<MapCanvas::LegendItem>& legend, bool interpolated_note) {
  legend.push_back({detail::bgr(MapColours::kOccupied), "occupied (wall)", 's'});
  legend.push_back({detail::bgr(MapColours::kFree), interpolated_note ? "free, not interpolated" : "free", 's'});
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
  const FreeSpaceGrid grid = site_free_space(site, o.free_space_config);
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
  const double max_count = std::max(1.0, std::isnan(layer.value_max) ? 1.0 : double(layer.value_max));
  if (mode == HeatmapMode::Count)
    c.draw_raster(layer.raster, grid, [&](float v) { return viridis(v / max_count); });
  else if (mode == HeatmapMode::Coverage)
    c.draw_raster(layer.raster, grid,
                  [&](float v) { return v > 0.5f ? MapColours::kCovered : MapColours::kNotCovered; });
  else
    c.draw_raster(layer.raster, grid, [&](float v) { return viridis((v - lo) / (hi - lo)); });
  side["drawn"].push_back("free-space background (" + grid.source + ")");
  side["drawn"].push_back("heatmap: " + to_string(mode));

  std::vector<MapCanvas::LegendItem> legend;
  draw_survey(c, site, o.style, side, legend);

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
  }
  const std::string title = o.style.title.empty() ? site_title(site) + ": " + what : o.style.title;
  const std::string sub = interp_label(o.layer.interpolation) + "; " + detail::fmt(g.resolution, 2) +
                          " m cells; interpolated only inside free space";
  c.draw_frame(title, sub);
  int y = MapCanvas::kTop + 14;
  if (mode == HeatmapMode::Coverage) {
    y = c.draw_legend({{detail::bgr(MapColours::kCovered), ">= " + thr + " dBm", 's'},
                       {detail::bgr(MapColours::kNotCovered), "< " + thr + " dBm", 's'}},
                      y);
  } else {
    const double blo = mode == HeatmapMode::Count ? 0 : lo, bhi = mode == HeatmapMode::Count ? max_count : hi;
    c.draw_colorbar(bar_label, blo, bhi, y);
    y += std::min(260, std::max(120, c.image().rows - y - 160)) + 40;
  }
  background_legend(legend, true);
  c.draw_legend(legend, y);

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
  else if (mode == HeatmapMode::Count)
    side["colour_scale"] = {{"type", "viridis"}, {"min", 0}, {"max", max_count}, {"unit", "APs"}};
  else
    side["colour_scale"] = {{"type", "viridis"}, {"min", lo}, {"max", hi}, {"unit", "dBm"}, {"clamped", true}};
  side["background_rgb"] = {{"unknown", MapColours::kUnknown},
                            {"free_not_interpolated", MapColours::kFree},
                            {"occupied", MapColours::kOccupied}};
  ViewResult r = detail::publish(c.image(), side, png_path, "heatmap");
  r.extent_min = c.min();
  r.extent_max = c.max();
  return r;
}

ViewResult render_coverage_gaps(const SiteData& site, const GapOptions& o, const std::string& png_path) {
  const FreeSpaceGrid grid = site_free_space(site, o.free_space_config);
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
  for (std::size_t k = 0; k < g.size(); ++k) mask.values[k] = gaps.mask[k] ? 1.0f : 0.0f;
  const Rgb covered = {190, 225, 190};
  c.draw_raster(mask, grid, [&](float v) { return v > 0.5f ? MapColours::kGap : covered; });
  side["drawn"].push_back("free space: covered (pale green) and gaps (red)");
  std::vector<MapCanvas::LegendItem> legend;
  draw_survey(c, site, o.style, side, legend);
  // Label the listed gaps.
  json list = json::array();
  for (std::size_t k = 0; k < gaps.gaps.size(); ++k) {
    const Gap& gp = gaps.gaps[k];
    const cv::Point a = c.to_pxi(gp.min.x(), gp.max.y()), b = c.to_pxi(gp.max.x(), gp.min.y());
    cv::rectangle(c.image(), a, b, cv::Scalar(0, 0, 150), 1);
    const cv::Point ctr = c.to_pxi(gp.centroid.x(), gp.centroid.y());
    const std::string s = "#" + std::to_string(k + 1);
    detail::text(c.image(), s, {ctr.x - 8, ctr.y + 5}, 0.45, kWhite, 3);
    detail::text(c.image(), s, {ctr.x - 8, ctr.y + 5}, 0.45, kBlack, 1);
    list.push_back({{"id", k + 1},
                    {"area_m2", gp.area_m2},
                    {"centroid_m", {gp.centroid.x(), gp.centroid.y()}},
                    {"bbox_m", {{"min", {gp.min.x(), gp.min.y()}}, {"max", {gp.max.x(), gp.max.y()}}}},
                    {"cells", gp.cells},
                    {"cells_far_from_fingerprints", gp.cells_far},
                    {"cells_below_rssi", gp.cells_weak},
                    {"cells_few_aps", gp.cells_few_aps}});
  }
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
  legend.insert(legend.begin(), {detail::bgr(MapColours::kGap), "coverage gap (#id)", 's'});
  legend.insert(legend.begin() + 1, {detail::bgr(covered), "covered free space", 's'});
  background_legend(legend, false);
  c.draw_legend(legend, MapCanvas::kTop + 14);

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
  side["unlisted_small_gaps"] = gaps.unlisted_small;
  side["colour_scale"] = {{"type", "categorical"}, {"gap_rgb", MapColours::kGap}, {"covered_rgb", covered}};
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

}  // namespace

ViewResult render_query_overlay(const SiteData& site, const std::string& query_json, const std::string& png_path,
                                const OverlayOptions& o) {
  std::string source;
  const std::string text = json_argument_text(query_json, &source);
  return render_query_overlay(site, eval::read_query_json(text, source), source, png_path, o);
}

ViewResult render_query_overlay(const SiteData& site, const eval::QueryRecord& query, const std::string& source,
                                const std::string& png_path, const OverlayOptions& o) {
  const QueryDoc q = query_doc(query, source, "");
  const FreeSpaceGrid grid = site_free_space(site, FreeSpaceConfig{});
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
  for (int k = 0; k < std::min<int>(k_max, q.lidar.size()); ++k) items.push_back(q.lidar[k].position.head<2>());
  for (int k = 0; k < std::min<int>(k_max, q.wifi.size()); ++k) items.push_back(q.wifi[k].position.head<2>());
  if (q.T_map_robot) items.push_back(q.T_map_robot->block<2, 1>(0, 3));
  Eigen::Vector2d mn, mx;
  items_extent(items, o.margin_m, grid.geometry, mn, mx);
  MapCanvas c(mn, mx, grid.geometry.resolution, o.style);
  c.draw_free_space(grid);
  json side = common_sidecar(site, grid, c);
  std::vector<MapCanvas::LegendItem> legend;
  if (o.style.draw_trajectory && site.trajectory.size() > 1) {
    c.draw_trajectory(site.trajectory, cv::Scalar(150, 150, 150), 2);
    legend.push_back({cv::Scalar(150, 150, 150), "survey trajectory", 'l'});
    side["drawn"].push_back("survey trajectory");
  }
  const cv::Scalar red = detail::bgr(214, 39, 40), blue = detail::bgr(31, 119, 180), orange = detail::bgr(255, 127, 14),
                   green = detail::bgr(44, 160, 44);
  if (!scan_map.empty()) {
    for (const auto& p : scan_map) {
      const cv::Point px = c.to_pxi(p.x(), p.y());
      if (c.panel().contains(px)) cv::circle(c.image(), px, 1, red, cv::FILLED);
    }
    legend.push_back({red, "query scan, registered", '.'});
    side["drawn"].push_back("query scan registered by T_map_robot (" + std::to_string(scan_map.size()) + " points)");
  }
  auto label = [&](const Eigen::Vector3d& p, const std::string& s, cv::Scalar col, int dx) {
    const cv::Point px = c.to_pxi(p.x(), p.y());
    detail::text(c.image(), s, {px.x + dx, px.y - 6}, 0.4, kWhite, 3);
    detail::text(c.image(), s, {px.x + dx, px.y - 6}, 0.4, col, 1);
  };
  for (int k = std::min<int>(k_max, q.lidar.size()) - 1; k >= 0; --k) {
    detail::marker(c.image(), c.to_pxi(q.lidar[k].position.x(), q.lidar[k].position.y()), 'o', 8, blue);
    label(q.lidar[k].position, "L" + std::to_string(k + 1), blue, 8);
  }
  for (int k = std::min<int>(k_max, q.wifi.size()) - 1; k >= 0; --k) {
    detail::marker(c.image(), c.to_pxi(q.wifi[k].position.x(), q.wifi[k].position.y()), '^', 6, orange);
    label(q.wifi[k].position, "W" + std::to_string(k + 1), orange, -24);
  }
  if (!q.lidar.empty())
    legend.push_back({blue, "LiDAR top-" + std::to_string(std::min<int>(k_max, q.lidar.size())), 'o'});
  if (!q.wifi.empty())
    legend.push_back({orange, "Wi-Fi top-" + std::to_string(std::min<int>(k_max, q.wifi.size())), '^'});
  if (q.gt_position) {
    const cv::Point px = c.to_pxi(q.gt_position->x(), q.gt_position->y());
    cv::circle(c.image(), px, std::max(3, static_cast<int>(std::lround(3.0 * c.px_per_m()))), kBlack, 1, cv::LINE_AA);
    detail::marker(c.image(), px, 'x', 7, kBlack);
    legend.push_back({kBlack, "ground truth, 3 m circle", 'x'});
    side["drawn"].push_back("ground truth with the 3 m correctness circle");
  }
  if (q.fused_position) {
    detail::marker(c.image(), c.to_pxi(q.fused_position->x(), q.fused_position->y()), '*', 12, green);
    legend.push_back({green, "fused choice", '*'});
  }
  if (q.T_map_robot) {
    const Eigen::Vector3d t = q.T_map_robot->block<3, 1>(0, 3);
    const Eigen::Vector3d fwd = q.T_map_robot->block<3, 1>(0, 0);
    const cv::Point a = c.to_pxi(t.x(), t.y());
    const cv::Point b = c.to_pxi(t.x() + 2.0 * fwd.x(), t.y() + 2.0 * fwd.y());
    cv::arrowedLine(c.image(), a, b, red, 2, cv::LINE_AA, 0, 0.3);
    legend.push_back({red, "registered pose + heading", 'l'});
  }
  std::string verdict = q.correct ? (*q.correct ? "correct" : "WRONG") : "unknown";
  const std::string title =
      o.style.title.empty() ? site_title(site) + ": relocalization of one query (" + verdict + ")" : o.style.title;
  std::string sub = "branch: " + (q.fused_branch.empty() ? std::string("?") : q.fused_branch);
  if (!q.fused_reason.empty()) sub += " (" + q.fused_reason + ")";
  if (q.T_map_robot)
    sub += "; registration " + std::string(q.registration_converged ? "converged" : "NOT converged") + ", fitness " +
           detail::fmt(q.registration_fitness, 3);
  c.draw_frame(title, sub);
  background_legend(legend, false);
  c.draw_legend(legend, MapCanvas::kTop + 14);
  auto pos = [](const Eigen::Vector3d& p) { return json{p.x(), p.y(), p.z()}; };
  side["query"] = {{"source", source},
                   {"gt_position", q.gt_position ? pos(*q.gt_position) : json(nullptr)},
                   {"fused_position", q.fused_position ? pos(*q.fused_position) : json(nullptr)},
                   {"branch", q.fused_branch},
                   {"reason", q.fused_reason},
                   {"correct", q.correct ? json(*q.correct) : json(nullptr)},
                   {"lidar_drawn", std::min<int>(k_max, q.lidar.size())},
                   {"wifi_drawn", std::min<int>(k_max, q.wifi.size())},
                   {"scan_file", q.scan_file},
                   {"scan_points", scan_map.size()}};
  side["colour_scale"] = {{"type", "categorical"}};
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
  const FreeSpaceGrid grid = site_free_space(site, FreeSpaceConfig{});
  const auto& g = grid.geometry;
  MapCanvas c({g.origin_x, g.origin_y}, {g.max_x(), g.max_y()}, g.resolution, o.style);
  c.draw_free_space(grid);
  json side = common_sidecar(site, grid, c);
  std::vector<MapCanvas::LegendItem> legend;
  if (site.trajectory.size() > 1) {
    c.draw_trajectory(site.trajectory, cv::Scalar(150, 150, 150), 2);
    legend.push_back({cv::Scalar(150, 150, 150), "survey trajectory", 'l'});
  }
  const cv::Scalar red = detail::bgr(214, 39, 40), green = detail::bgr(44, 160, 44), grey(120, 120, 120);
  std::size_t n_ok = 0, n_bad = 0, n_unknown = 0, n_nopos = 0;
  for (int pass = 0; pass < 2; ++pass)  // wrong on top of correct
    for (const auto& q : e.queries) {
      const Eigen::Vector3d* p = q.gt_position ? &*q.gt_position : (q.fused_position ? &*q.fused_position : nullptr);
      const bool wrong = q.correct && !*q.correct;
      if (wrong != (pass == 1)) continue;
      if (!p) {
        ++n_nopos;
        continue;
      }
      const cv::Scalar col = !q.correct ? grey : (*q.correct ? green : red);
      cv::circle(c.image(), c.to_pxi(p->x(), p->y()), 4, col, cv::FILLED, cv::LINE_AA);
      cv::circle(c.image(), c.to_pxi(p->x(), p->y()), 4, kBlack, 1, cv::LINE_AA);
      if (!q.correct)
        ++n_unknown;
      else
        (*q.correct ? n_ok : n_bad)++;
    }
  legend.push_back({green, "top-1 correct (" + std::to_string(n_ok) + ")", 'o'});
  legend.push_back({red, "top-1 wrong (" + std::to_string(n_bad) + ")", 'o'});
  if (n_unknown) legend.push_back({grey, "no verdict (" + std::to_string(n_unknown) + ")", 'o'});
  const std::size_t n = n_ok + n_bad;
  const std::string title = o.style.title.empty()
                                ? site_title(site) + ": fused top-1 along the query trajectory (" +
                                      (n ? detail::fmt(100.0 * n_ok / n, 1) : std::string("-")) + " % correct)"
                                : o.style.title;
  c.draw_frame(title, "queries drawn at their ground-truth position; correct = within 3 m; " + source);
  background_legend(legend, false);
  c.draw_legend(legend, MapCanvas::kTop + 14);
  side["drawn"].push_back("survey trajectory");
  side["drawn"].push_back("queries at ground truth: green = fused top-1 correct, red = wrong");
  side["queries"] = {
      {"source", source}, {"correct", n_ok}, {"wrong", n_bad}, {"no_verdict", n_unknown}, {"no_position", n_nopos}};
  side["colour_scale"] = {{"type", "categorical"}, {"correct_rgb", {44, 160, 44}}, {"wrong_rgb", {214, 39, 40}}};
  ViewResult r = detail::publish(c.image(), side, png_path, "trajectory");
  r.extent_min = c.min();
  r.extent_max = c.max();
  return r;
}

}  // namespace radiomap::render
