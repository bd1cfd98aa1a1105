#pragma once
/// @file views.hpp
/// The images of `radiomap render <kind>`: radio heatmaps, coverage gaps, 3D views, relocalization overlays and
/// charts, each a PNG a person can read (title, axes in metres, scale bar, colour legend with units, north/axis
/// marker) with a sidecar JSON beside it (`<name>.json` next to `<name>.png`: kind, what was drawn, parameters
/// including the interpolation method and its parameters, data extent, colour scale). docs/render.md shows them.
///
/// Two layers of API:
/// - Store overloads (`render_heatmap(store, ...)`): read what they need from a map store (maps::Store) and call
///   the plain-data versions. They exist when radiomap_maps is built.
/// - Plain-data versions (`render_heatmap(site, ...)`) take a SiteData, so tests and callers without a store can
///   draw synthetic maps.
///
/// Contract of every render_* function:
/// - Output: the PNG at png_path and its sidecar, both written to a temporary name in the same directory and
///   renamed into place (a failure leaves nothing partial). Same inputs => byte-identical PNG and sidecar (no
///   timestamps; timings are not recorded).
/// - 2-D views (heatmaps, gaps, overlays, charts) are drawn with OpenCV; 3-D views with VTK through an
///   OffscreenContext (OSMesa, DISPLAY ignored).
/// - Throws UsageError on bad options (unknown AP, size out of range), InputError on malformed JSON documents
///   (message names the file and the field), IoError when the output cannot be written.
/// - Not thread-safe with respect to the same output path; otherwise calls are independent (the 3D view creates
///   its own GL context on the calling thread).
///
/// JSON documents (written by the engine, read here; see docs/render.md):
/// - a query: `{"gt_position":[x,y,z]?, "lidar_candidates":[{"keyframe":k,"position":[x,y,z],"score":f}..],
///   "wifi_candidates":[{"fingerprint":k,"position":[..],"score":f}..], "fused":{"position":[..],"branch":s,
///   "reason":s,"correct":b}, "registration":{"T_map_robot":[16 row-major],"converged":b,"fitness":f},
///   "scan_file":s}`; every field but "fused" is optional.
/// - an evaluation: `{"modes":{"lidar"|"wifi"|"fused":{"recall_at":[..],"rank_error":[{"rank","mean","std",
///   "min","max"}..]}}, "queries":[query..]}`.
/// A `*_json` argument is a file path, or the JSON text itself when its first non-blank character is '{'.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "radiomap/radio/radio_map.hpp"
#include "radiomap/render/offscreen.hpp"
#include "radiomap/types.hpp"

namespace radiomap::maps {
class Store;
}
namespace radiomap::eval {
struct QueryRecord;
struct EvalDocument;
}  // namespace radiomap::eval

namespace radiomap::render {

// The radio computations the views draw live below the renderer, in radiomap_radio (radiomap/radio/radio_map.hpp,
// usable without VTK); the views take and return its types under these names.
using radio::add_cloud_obstacles;
using radio::CellState;
using radio::compute_radio_layer;
using radio::find_coverage_gaps;
using radio::free_space_from_cloud;
using radio::free_space_from_octomap;
using radio::FreeSpaceConfig;
using radio::FreeSpaceGrid;
using radio::Gap;
using radio::GapConfig;
using radio::GapResult;
using radio::geodesic_distance;
using radio::GridGeometry;
using radio::heatmap_mode_from_string;
using radio::HeatmapMode;
using radio::interpolation_method_from_string;
using radio::InterpolationConfig;
using radio::InterpolationMethod;
using radio::keep_reachable_free_space;
using radio::RadioInterpolator;
using radio::RadioLayerConfig;
using radio::RadioLayerResult;
using radio::RadioSamples;
using radio::Raster;
using radio::to_string;

/// An access point drawn as a labelled marker.
struct ApMarker {
  Mac mac = 0;
  std::string label;                                       ///< e.g. "mine-net 02:4f:1a:00:00:07"
  Eigen::Vector3d position_map = Eigen::Vector3d::Zero();  ///< [m]
  double sigma_m = 0.0;                                    ///< [m] 1-sigma of the estimated position (0: unknown)
  /// Heard in fewer of the store's survey sessions than the store has (so it was not on for all of them): drawn
  /// as a hollow, dashed icon. A store of one session cannot tell, and marks none.
  bool temporary = false;
  std::string sessions_heard;  ///< e.g. "1 of 2 sessions" (empty when the store has one session)
};

/// What the views draw, as plain data (a Store overload fills it from a store).
struct SiteData {
  std::string name;                        ///< shown in titles (e.g. the store's directory name)
  FreeSpaceGrid free_space;                ///< top-down free space; empty cells => computed from map_cloud
  std::vector<Eigen::Vector3f> map_cloud;  ///< [m] map frame
  Trajectory trajectory;                   ///< survey trajectory
  std::vector<Fingerprint> fingerprints;
  std::vector<ApMarker> aps;  ///< APs with a valid estimated position
  /// site_from_store(): how the free-space grid was had: "hit" (read from the store's cache), "stored" (computed
  /// and cached), "not stored: <why>" (computed; the cache could not be written), "off" or "" (not asked for).
  std::string free_space_cache;
};

/// What a render call produced.
struct ViewResult {
  std::string kind;  ///< "heatmap", "gaps", "view3d", "overlay", "trajectory", "recall", "errors", ...
  std::string png_path, sidecar_path;
  int width = 0, height = 0;  ///< [px]
  /// [px] cap height of the smallest text drawn ("H"): the report scales a figure so that it stays >= 7 pt.
  int min_text_cap_px = 0;
  Eigen::Vector2d extent_min = Eigen::Vector2d::Zero();  ///< [m] map extent drawn (2-D map views)
  Eigen::Vector2d extent_max = Eigen::Vector2d::Zero();
  std::string sidecar_json;      ///< the sidecar as written
  std::vector<Gap> gaps;         ///< kind "gaps": the listed coverage gaps (as in the sidecar's "gaps")
  std::string free_space_cache;  ///< views of a store: SiteData::free_space_cache (not in the sidecar)
};

enum class FreeSpaceSource { Auto, Octomap, MapCloud };

/// The frame around every top-down map view's panel [px]: axes left, legends right, title and header lines on top
/// (kHeaderLinePx for each header line beyond the first), the x axis below. The image is kLeft + panel + kRight
/// wide and at least kMinHeight tall.
struct MapFrame {
  static constexpr int kLeft = 80, kRight = 270, kTop = 56, kBottom = 64, kHeaderLinePx = 18, kMinHeight = 480;
};
/// [px] cap height of the smallest text of the 2-D views and charts (ViewResult::min_text_cap_px).
int map_text_cap_px();

/// Common look of the top-down map views. The output's size is separate from the computing cell: the map is
/// sampled at the image's pixels, whatever the grid's resolution.
struct MapStyle {
  std::string title;            ///< empty => a title naming the kind and the site
  double px_per_m = 0.0;        ///< [px/m] map scale; 0 = automatic: kAutoPxPerM within [min_map_px, max_map_px]
  int width_px = 0;             ///< [px] the whole image's width (overrides px_per_m when > 0)
  int min_map_px = 720;         ///< [px] automatic scale: the map panel's longer side is at least this ...
  int max_map_px = 4096;        ///< [px] ... and never beyond this (explicit scales are capped at 16384)
  bool draw_cloud = false;      ///< every map-cloud point as a dark pixel (useful for 2-D scans; 3-D clouds cover all)
  bool draw_trajectory = true;  ///< the survey trajectory (a thin line)
  bool draw_fingerprints = true;  ///< a small hollow ring at each fingerprint
  bool draw_aps = true;           ///< AP icons at their estimated positions with de-overlapped labels
  /// A part of the map only (a tile of a long site, e.g. for the report's pages): when `crop` is set the view
  /// shows [crop_min, crop_max] (map metres) intersected with the map's extent; the data beyond it is clipped.
  bool crop = false;
  Eigen::Vector2d crop_min = Eigen::Vector2d::Zero(), crop_max = Eigen::Vector2d::Zero();  ///< [m]
  std::string part_label;                      ///< appended to the title when not empty (e.g. "part 2 of 3")
  static constexpr double kAutoPxPerM = 16.0;  ///< a 2.4 m corridor ~ 38 px wide
};

/// The colour scale of RSSI heatmaps.
enum class RssiScale {
  Continuous,   ///< viridis over [color_min_dbm, color_max_dbm], the requirement levels marked on the colour bar
  Requirement,  ///< three classes: >= good_dbm (bluish green), >= fair_dbm (orange), below (vermillion); grey =
                ///< not measured (Okabe-Ito hues, ordered in lightness too)
};
RssiScale rssi_scale_from_string(const std::string& s);  ///< "continuous", "requirement"

struct HeatmapOptions {
  RadioLayerConfig layer;  ///< mode (default strongest), AP, threshold, interpolation
  FreeSpaceSource free_space = FreeSpaceSource::Auto;
  FreeSpaceConfig free_space_config;  ///< resolution_m (default 0.25 m/px) and the height band
  bool cache_free_space = true;       ///< views of a store: read / write its free-space grid in the store's cache
  double color_min_dbm = -95.0;       ///< [dBm] colour scale of RSSI layers
  double color_max_dbm = -35.0;       ///< [dBm]
  RssiScale scale = RssiScale::Continuous;
  double good_dbm = -67.0;  ///< [dBm] requirement scale: at or above = good (voice / real-time grade)
  double fair_dbm = -75.0;  ///< [dBm] at or above = fair (data grade); below = poor
  MapStyle style;
};

struct GapOptions {
  GapConfig gaps;
  FreeSpaceSource free_space = FreeSpaceSource::Auto;
  FreeSpaceConfig free_space_config;
  bool cache_free_space = true;  ///< views of a store: as HeatmapOptions::cache_free_space
  MapStyle style;
};

enum class CameraPreset { Top, Oblique, Follow };
enum class ColorBy { Height, Rssi };
CameraPreset camera_preset_from_string(const std::string& s);  ///< "top", "oblique", "follow"; else UsageError
ColorBy color_by_from_string(const std::string& s);            ///< "height", "rssi"; else UsageError

/// An explicit camera (overrides the preset): VTK conventions, map frame.
struct Camera3D {
  Eigen::Vector3d position = Eigen::Vector3d(0, 0, 10);   ///< [m]
  Eigen::Vector3d focal_point = Eigen::Vector3d::Zero();  ///< [m]
  Eigen::Vector3d view_up = Eigen::Vector3d::UnitY();
  double view_angle_deg = 30.0;         ///< vertical field of view (perspective)
  bool parallel = false;                ///< orthographic
  double parallel_scale_m = 10.0;       ///< [m] half the view's height (orthographic)
  double near_m = 0.1, far_m = 1000.0;  ///< [m] clipping range
};

struct View3DOptions {
  CameraPreset preset = CameraPreset::Oblique;
  ColorBy color = ColorBy::Height;
  std::string ap;                  ///< ColorBy::Rssi: MAC or SSID; empty = strongest AP at each point
  int width = 1280, height = 720;  ///< [px]
  double point_size_px = 2.0;
  double clip_above_sensor_m = 1.0;  ///< [m] drop map points higher than the trajectory's highest pose + this, so
                                     ///< the ceiling does not hide the floor plan (<= 0: keep every point)
  bool draw_trajectory = true;       ///< coloured by the strongest RSSI of the nearest fingerprint (in time)
  bool draw_aps = true;              ///< labelled markers at the estimated AP positions
  bool draw_annotations = true;      ///< title, colour bar, metric axes, axis marker
  double follow_at = 0.5;            ///< Follow: where on the trajectory (0 = start, 1 = end)
  double follow_back_m = 10.0;       ///< Follow: camera this far behind the robot
  double follow_up_m = 4.0;          ///< Follow: ... and this far above it
  std::optional<Camera3D> camera;    ///< explicit camera; overrides the preset
  std::string title;
  InterpolationConfig rssi_interpolation;  ///< ColorBy::Rssi: the radio raster used to colour the points
  double rssi_resolution_m = 0.5;          ///< [m] its cell size
  double color_min_dbm = -95.0, color_max_dbm = -35.0;
};

/// How the evaluation trajectory colours its queries.
enum class TrajectoryColour {
  Correctness,  ///< fused top-1 within the correct radius (green) or not (red)
  Verdict,      ///< the check's verdict per query (OverlayOptions::query_verdicts): pass / fail, with reasons
  Error,        ///< the error of the estimate (registered pose, else the fused top-1) on a colour scale, as
                ///< evo_ape colours a trajectory; segments between consecutive queries take the later's colour
};
TrajectoryColour trajectory_colour_from_string(const std::string& s);  ///< "correct", "verdict", "error"

/// A check's verdict on one query (from radiomap check; the renderer does not judge).
struct QueryVerdict {
  bool passed = true;
  std::vector<std::string> reasons;  ///< why it failed, one line each, with the measured value and the limit
};

struct OverlayOptions {
  int top_k = 10;          ///< candidates drawn per branch
  double margin_m = 15.0;  ///< [m] around the drawn items (0 = the whole site)
  MapStyle style;
  /// Overlay: the check's verdict on this query; without it the title states the place verdict (correct / wrong
  /// with the measured error and the radius).
  std::optional<QueryVerdict> verdict;
  std::string query_label;  ///< overlay: e.g. "query 0120" (shown in the title)
  /// Trajectory: how queries are coloured; Verdict needs query_verdicts (one per eval.json query, in order).
  TrajectoryColour colour_by = TrajectoryColour::Correctness;
  std::vector<QueryVerdict> query_verdicts;
  double error_scale_max_m = 0.0;  ///< Error: top of the colour scale [m]; <= 0: the correct radius (3 m)
};

struct CorrelationOptions {
  std::size_t max_aps = 20;  ///< strongest APs of each scan kept (rows/columns)
  std::string title;
};

// ---- plain data in ------------------------------------------------------------------------------------------

ViewResult render_heatmap(const SiteData& site, const HeatmapOptions& options, const std::string& png_path);
/// Also lists the gaps (area [m^2], centroid, bounding box) in the sidecar under "gaps".
ViewResult render_coverage_gaps(const SiteData& site, const GapOptions& options, const std::string& png_path);
ViewResult render_3d_view(const SiteData& site, const View3DOptions& options, const std::string& png_path);
/// The 3D view as an image (no file), and the camera that was used.
Image render_3d_image(const SiteData& site, const View3DOptions& options, Camera3D* camera_used = nullptr);
ViewResult render_query_overlay(const SiteData& site, const std::string& query_json, const std::string& png_path,
                                const OverlayOptions& options = {});
ViewResult render_eval_trajectory(const SiteData& site, const std::string& eval_json, const std::string& png_path,
                                  const OverlayOptions& options = {});
/// The same on documents already read (eval/eval_json.hpp); `source` names them in errors and sidecars.
ViewResult render_query_overlay(const SiteData& site, const eval::QueryRecord& query, const std::string& source,
                                const std::string& png_path, const OverlayOptions& options = {});
ViewResult render_eval_trajectory(const SiteData& site, const eval::EvalDocument& eval, const std::string& source,
                                  const std::string& png_path, const OverlayOptions& options = {});
/// recall@N for N = 1..25 of the three modes (lidar, wifi, fused).
ViewResult render_recall_chart(const std::string& eval_json, const std::string& png_path);
/// Mean distance to ground truth per candidate rank, with min/max bars, for the three modes.
ViewResult render_error_chart(const std::string& eval_json, const std::string& png_path);
/// Channel usage: how many APs the fingerprints hear on each channel, a 2.4 GHz panel (channels 1..14, each AP's
/// 22 MHz span shaded behind the bars, so overlapping channels show) and a 5 GHz panel (the channels in use).
/// The sidecar lists the counts per band and channel and the transmitters on channel 0 (Bluetooth LE, unknown).
/// UsageError without APs.
ViewResult render_channel_chart(const SiteData& site, const std::string& png_path);
/// The paper's Wi-Fi correlation matrix between a query scan and a map fingerprint:
/// C_ij = log2(-S_t,i - S_k,j) where MAC_t,i == MAC_k,j, else 0 (both scans' APs ordered by RSSI, strongest
/// first, at most max_aps each); the sidecar holds the matrix and H = sum_ij C_ij.
ViewResult render_correlation_matrix(const WifiScan& query, const Fingerprint& fingerprint,
                                     const CorrelationOptions& options, const std::string& png_path);

/// H = sum_ij C_ij of the paper's correlation (as above) between a scan and a fingerprint.
double correlation_score(const WifiScan& query, const Fingerprint& fingerprint, std::size_t max_aps = 20);
/// Index of the fingerprint with the largest correlation_score (ties: the lowest index). UsageError when empty.
std::size_t best_correlated_fingerprint(const WifiScan& query, const std::vector<Fingerprint>& fingerprints,
                                        std::size_t max_aps = 20);

// ---- store in (defined when radiomap_maps is built) ---------------------------------------------------------

/// What a view needs from a store. `free_space`: build the top-down grid (OctoMap if the store has one and
/// source allows, else the map cloud; with the OctoMap the map cloud's in-band returns are walls too when
/// config.cloud_obstacles; then only the free space reachable from the trajectory is kept when
/// config.reachable_only, radio_map.hpp); `cloud`: load the map cloud.
///
/// The grid is computed once per store and parameters: with `use_cache`, it is read from the store's cache
/// (maps/store_cache.hpp: STORE/cache/free_space-*.bin) when an entry exists for exactly this store's layers (the
/// SHA-256 of the OctoMap, map cloud and trajectory layers the manifest records), source, every FreeSpaceConfig
/// field and kFreeSpaceVersion; else it is computed as above and cached (a store that cannot be written is only
/// not cached: SiteData::free_space_cache says so). The grid is the same either way, cell for cell.
SiteData site_from_store(const maps::Store& store, bool free_space, bool cloud,
                         FreeSpaceSource source = FreeSpaceSource::Auto, const FreeSpaceConfig& config = {},
                         bool use_cache = true);

ViewResult render_heatmap(const maps::Store& store, const HeatmapOptions& options, const std::string& png_path);
ViewResult render_coverage_gaps(const maps::Store& store, const GapOptions& options, const std::string& png_path);
ViewResult render_3d_view(const maps::Store& store, const View3DOptions& options, const std::string& png_path);
ViewResult render_query_overlay(const maps::Store& store, const std::string& query_json, const std::string& png_path,
                                const OverlayOptions& options = {});
ViewResult render_eval_trajectory(const maps::Store& store, const std::string& eval_json, const std::string& png_path,
                                  const OverlayOptions& options = {});
/// Correlation of a query scan with the store's fingerprint `fingerprint_index`.
ViewResult render_channel_chart(const maps::Store& store, const std::string& png_path);
ViewResult render_correlation_matrix(const maps::Store& store, const WifiScan& query, std::size_t fingerprint_index,
                                     const CorrelationOptions& options, const std::string& png_path);

/// The sidecar path of a PNG: "<dir>/<stem>.json".
std::string sidecar_path_for(const std::string& png_path);

}  // namespace radiomap::render
