#pragma once
/// @file radio_map.hpp
/// The computations behind the radio views, on plain data (no store, no VTK, no OpenCV): a 2-D free-space grid
/// of the map, fingerprints -> rasters of interpolated RSSI, and coverage gaps found on those rasters.
///
/// Frames and units: every coordinate is in the `map` frame, metres; only x and y are used (a top-down view).
/// RSSI in dBm. A grid cell (i, j) covers [origin_x + i*res, origin_x + (i+1)*res) x [origin_y + j*res, ...);
/// row j grows with +y (north up when drawn).
///
/// "Never interpolate through walls": a cell is only ever given a value when it is FREE, and a fingerprint
/// reaches a cell only along a path of free cells (geodesic distance: Dijkstra on the 16-connected free-space
/// grid, no corner cutting), up to InterpolationConfig::max_distance_m. A cell that no fingerprint reaches stays
/// NaN ("not interpolated": unsurveyed space), whatever the method.
///
/// Thread safety: all functions are pure (no global state); distinct calls may run concurrently.
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "radiomap/types.hpp"

namespace radiomap::radio {

/// Where a raster lies in the map frame.
struct GridGeometry {
  double origin_x = 0.0;     ///< [m] map x of the left edge of column 0
  double origin_y = 0.0;     ///< [m] map y of the bottom edge of row 0
  double resolution = 0.25;  ///< [m] cell side, > 0
  int width = 0;             ///< columns (x)
  int height = 0;            ///< rows (y)

  std::size_t size() const { return static_cast<std::size_t>(width) * static_cast<std::size_t>(height); }
  std::size_t index(int i, int j) const { return static_cast<std::size_t>(j) * width + i; }
  bool contains(int i, int j) const { return i >= 0 && j >= 0 && i < width && j < height; }
  double cell_x(int i) const { return origin_x + (i + 0.5) * resolution; }  ///< [m] centre of column i
  double cell_y(int j) const { return origin_y + (j + 0.5) * resolution; }  ///< [m] centre of row j
  int col_of(double x) const { return static_cast<int>(std::floor((x - origin_x) / resolution)); }
  int row_of(double y) const { return static_cast<int>(std::floor((y - origin_y) / resolution)); }
  double max_x() const { return origin_x + width * resolution; }
  double max_y() const { return origin_y + height * resolution; }
  /// Throws UsageError when resolution <= 0 or the size is not positive.
  void validate(const std::string& what) const;
};

enum class CellState : std::uint8_t { Unknown = 0, Free = 1, Occupied = 2 };

/// The map's free space seen from above (the sensor-height band of the OctoMap or of the map cloud).
struct FreeSpaceGrid {
  GridGeometry geometry;
  std::vector<CellState> cells;          ///< geometry.size() entries, row-major, row 0 = lowest y
  std::string source;                    ///< "octomap", "map_cloud", "synthetic", ... (recorded in sidecars)
  std::size_t cloud_obstacle_cells = 0;  ///< free cells turned occupied by add_cloud_obstacles()
  std::size_t unreachable_cells = 0;     ///< free cells dropped by keep_reachable_free_space()

  bool is_free(int i, int j) const { return geometry.contains(i, j) && cells[geometry.index(i, j)] == CellState::Free; }
  CellState at(int i, int j) const { return cells[geometry.index(i, j)]; }
  std::size_t free_count() const;
  /// A grid with every cell `state`.
  static FreeSpaceGrid filled(const GridGeometry& geometry, CellState state);
  /// Sets every cell whose centre lies in the axis-aligned rectangle [x0, x1] x [y0, y1] to `state`.
  void fill_rect(double x0, double y0, double x1, double y1, CellState state);
};

/// Version of the free-space computation (free_space_from_octomap, free_space_from_cloud, add_cloud_obstacles,
/// keep_reachable_free_space, FreeSpaceConfig's defaults): part of the key of every cached grid, so that a grid
/// cached by another version is recomputed, never reused. Bump it with any change that alters the cells.
inline constexpr int kFreeSpaceVersion = 1;

/// The grid as bytes, for a cache: geometry, source, counts and the cells run-length encoded (the mine's 0.05 m
/// grid, 41 M cells, takes 180 kB). Little-endian; the same grid gives the same bytes.
std::string encode_free_space(const FreeSpaceGrid& grid);
/// The inverse of encode_free_space(). Throws InputError(what, ...) when the bytes are not exactly one whole grid
/// (wrong magic or version, a bad geometry or cell state, runs that do not add up to width x height, bytes left).
FreeSpaceGrid decode_free_space(std::string_view bytes, const std::string& what);

/// A scalar field over a grid; NaN = no value (not free, or not reached by any fingerprint).
struct Raster {
  GridGeometry geometry;
  std::vector<float> values;
  float at(int i, int j) const { return values[geometry.index(i, j)]; }
  /// Value at the cell containing map point (x, y); NaN outside the grid.
  float sample(double x, double y) const;
};

/// Bilinear-free, exact geodesic distance field helpers ------------------------------------------------------

/// Geodesic distances [m] over the free cells from the free cell nearest to each seed (seeds on a non-free cell
/// snap to the nearest free cell within `snap_m`, else they are ignored), up to `max_distance_m` (infinity =
/// unbounded). Cells not reached hold +infinity. 16-connected moves; a move is allowed only when every cell its
/// segment crosses is free. Overestimates the Euclidean distance by at most 3 % in open space (the 16 move directions).
std::vector<float> geodesic_distance(const FreeSpaceGrid& grid, const std::vector<Eigen::Vector2d>& seeds,
                                     double max_distance_m = std::numeric_limits<double>::infinity(),
                                     double snap_m = 1.0);

// ---- interpolation ------------------------------------------------------------------------------------------

enum class InterpolationMethod { Idw, Gp };
std::string to_string(InterpolationMethod m);
/// "idw" or "gp"; throws UsageError otherwise.
InterpolationMethod interpolation_method_from_string(const std::string& s);

struct InterpolationConfig {
  InterpolationMethod method = InterpolationMethod::Idw;
  double max_distance_m = 6.0;       ///< [m] geodesic reach of one fingerprint; farther cells get no value from it
  double snap_m = 1.0;               ///< [m] a fingerprint outside free space snaps to a free cell within this
  double missing_rssi_dbm = -100.0;  ///< [dBm] RSSI assumed where a fingerprint did not hear the AP ("floor")
  // IDW: v(c) = sum_i w_i s_i / sum_i w_i, w_i = 1 / max(d_i, idw_min_distance_m)^idw_power, d_i geodesic.
  double idw_power = 3.0;            ///< [-] exponent p (3: local in 2-D, where 2 lets far samples dominate)
  double idw_min_distance_m = 0.25;  ///< [m] distances are clamped below to this (no singularity)
  // GP (simple kriging with a constant mean): squared exponential tapered by Wendland's C2 function of support
  // c = max_distance_m: k(d) = sigma_f^2 exp(-d^2 / (2 l^2)) (1 - d/c)^4 (4 d/c + 1) for d < c, else 0 (d
  // geodesic); v(c) = mu + k_c^T (K + sigma_n^2 I)^-1 (s - mu), mu = the floor (missing_rssi_dbm). Cost: one
  // Cholesky of the n x n fingerprint matrix (O(n^3)), then O(n^2 + reach) per AP.
  double gp_length_scale_m = 3.0;    ///< [m] l
  double gp_signal_sigma_db = 20.0;  ///< [dB] sigma_f
  double gp_noise_sigma_db = 3.0;    ///< [dB] sigma_n (shadowing + scanner noise)
};

/// Fingerprints rearranged per AP: the input of the interpolator.
struct RadioSamples {
  std::vector<Eigen::Vector2d> positions;  ///< [m] map xy of each fingerprint
  std::vector<Mac> macs;                   ///< sorted ascending
  std::vector<std::string> ssids;          ///< aligned with macs (first non-empty SSID seen)
  std::vector<int> channels;               ///< aligned with macs (first non-zero channel seen; 0 = unknown)
  /// rssi[a][s]: RSSI of AP macs[a] in sample s [dBm], NaN where not heard.
  std::vector<std::vector<float>> rssi;
  static RadioSamples from_fingerprints(const std::vector<Fingerprint>& fingerprints);
  /// Index of `mac` in macs, or -1.
  int find(Mac mac) const;
};

/// The interpolation stage: precomputes, once, which cells each fingerprint reaches (geodesically) and the
/// method's weights; then interpolates any AP.
///
/// Memory and time: apart from the 1-byte reached() mask, everything per cell is kept only for the cells some
/// fingerprint reaches (the "reached" cells, numbered 0..reached_count()-1 in grid order), so the cost follows the
/// surveyed free space, not the map's bounding box. Each fingerprint's Dijkstra runs in a window of about
/// (2 reach / resolution)^2 cells around it; the fingerprints are spread over the machine's cores (each result is
/// independent of the others and of the thread count, so the output is too). Per reach entry it keeps the cell and
/// the method's weight (IDW: max(d, min)^p; GP: k(d)), so interpolating one AP is one division (IDW) or
/// multiplication (GP) and one addition per entry of the fingerprints that heard it.
class RadioInterpolator {
 public:
  struct Result {
    std::size_t samples_used = 0;     ///< fingerprints placed on the free space
    std::size_t samples_dropped = 0;  ///< fingerprints farther than snap_m from any free cell
    std::size_t cells_reached = 0;    ///< free cells within max_distance_m of a used fingerprint
    double gp_jitter = 0.0;           ///< [dB^2] extra diagonal added so that K factorised (0 = none needed)
  };

  /// Throws UsageError on a non-positive parameter. threads: 0 = the machine's cores (at most 8).
  RadioInterpolator(const FreeSpaceGrid& grid, const RadioSamples& samples, const InterpolationConfig& config,
                    unsigned threads = 0);
  const Result& result() const { return result_; }
  const InterpolationConfig& config() const { return config_; }
  const GridGeometry& geometry() const { return grid_->geometry; }

  /// RSSI of AP `ap` (index into samples.macs) at every cell [dBm]; NaN where not interpolated.
  Raster interpolate_ap(std::size_t ap) const;
  /// The same values on the reached cells only: out[k] is the RSSI at grid cell reached_cells()[k] [dBm].
  void interpolate_ap_reached(std::size_t ap, std::vector<float>& out) const;
  /// Per-cell: 1 where some fingerprint reaches the cell, else 0 (the "interpolated" mask).
  const std::vector<std::uint8_t>& reached() const { return reached_; }
  /// The grid index of each reached cell, ascending.
  const std::vector<std::uint32_t>& reached_cells() const { return cells_; }
  std::size_t reached_count() const { return cells_.size(); }

 private:
  struct Reach {
    std::vector<std::uint32_t> cells;  ///< reached-cell numbers (indices into cells_), ascending
    std::vector<float> dist;           ///< [m] geodesic distance; emptied once the weights are computed
    std::vector<float> idw_pow;        ///< IDW: max(d, idw_min_distance_m)^idw_power (as float)
    std::vector<double> gp_k;          ///< GP: k(d)
  };
  const FreeSpaceGrid* grid_;
  const RadioSamples* samples_;
  InterpolationConfig config_;
  Result result_;
  std::vector<int> sample_used_;  ///< per sample: index into reach_, or -1
  std::vector<Reach> reach_;
  std::vector<std::uint8_t> reached_;
  std::vector<std::uint32_t> cells_;  ///< grid index of each reached cell, ascending
  std::vector<float> idw_den_;        ///< IDW: sum_i w_i per reached cell
  Eigen::MatrixXd gp_chol_;           ///< GP: lower Cholesky factor of K + (sigma_n^2 + jitter) I
};

// ---- heatmap layers -----------------------------------------------------------------------------------------

/// CoChannel: at each cell, how many APs heard at or above the threshold share the air with the strongest 2.4 GHz
/// AP heard there at or above it: those on a 2.4 GHz channel within 4 of its own (20 MHz channels 5 MHz apart
/// overlap unless 5 apart: 1, 6, 11), that AP not counted; 0 = a clean channel or no 2.4 GHz AP at the threshold.
enum class HeatmapMode { Ap, Strongest, Second, Count, Coverage, CoChannel };
std::string to_string(HeatmapMode m);
/// 2.4 GHz channels overlap (20 MHz wide, centres 5 MHz apart): |a - b| <= 4; both in 1..14.
bool channels_overlap_24ghz(int a, int b);
/// "ap", "strongest", "second", "count", "coverage", "cochannel"; throws UsageError otherwise.
HeatmapMode heatmap_mode_from_string(const std::string& s);

struct RadioLayerConfig {
  HeatmapMode mode = HeatmapMode::Strongest;
  std::string ap;                   ///< Ap mode: a MAC ("aa:bb:..") or an SSID (strongest-heard AP of that SSID)
  double threshold_dbm = -67.0;     ///< [dBm] Count: APs at or above it; Coverage: strongest at or above it;
                                    ///< CoChannel: the APs that count (-82 dBm is 802.11's 20 MHz CCA level)
  std::size_t min_times_heard = 1;  ///< APs heard in fewer fingerprints are left out of strongest/second/count
  InterpolationConfig interpolation;
};

struct RadioLayerResult {
  Raster raster;              ///< dBm (Ap/Strongest/Second), count (Count, CoChannel) or 0/1 (Coverage); NaN = none
  std::string quantity;       ///< "rssi", "ap_count", "coverage", "cochannel_aps"
  std::string unit;           ///< "dBm", "APs", ""
  std::vector<Mac> aps_used;  ///< the APs interpolated
  std::string ap_label;       ///< Ap mode: "ssid (mac)"
  RadioInterpolator::Result interpolation;
  std::size_t cells_free = 0;
  std::size_t cells_interpolated = 0;
  float value_min = NAN, value_max = NAN;  ///< over interpolated cells
};

/// Computes one heatmap layer. Throws UsageError when the AP is not in the samples or nothing is free,
/// InputError-free (plain data).
RadioLayerResult compute_radio_layer(const FreeSpaceGrid& grid, const RadioSamples& samples,
                                     const RadioLayerConfig& config);

// ---- coverage gaps ------------------------------------------------------------------------------------------

struct GapConfig {
  double max_fingerprint_distance_m = 5.0;  ///< [m] free cells geodesically farther than this from every
                                            ///< fingerprint are gaps (<= 0 disables the criterion)
  double min_rssi_dbm = -75.0;              ///< [dBm] cells whose strongest RSSI is below this are gaps
                                            ///< (NaN disables; a cell with no interpolated value counts as below)
  int min_aps = 0;                          ///< cells hearing fewer than this many APs at >= count_rssi_dbm
  double count_rssi_dbm = -85.0;            ///< [dBm] the level an AP must reach to count for min_aps
  double min_area_m2 = 0.5;                 ///< [m^2] smaller connected gaps are not listed
  RadioLayerConfig radio;                   ///< interpolation used by the RSSI criteria
};

struct Gap {
  double area_m2 = 0.0;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();  ///< [m]
  Eigen::Vector2d min = Eigen::Vector2d::Zero();       ///< [m] bounding box (cell edges)
  Eigen::Vector2d max = Eigen::Vector2d::Zero();
  std::size_t cells = 0;
  std::size_t cells_far = 0, cells_weak = 0, cells_few_aps = 0;  ///< cells meeting each criterion
  /// Why, told apart (each gap cell is exactly one of these, so the areas add up to area_m2):
  /// - not measured: no fingerprint within reach (farther than max_fingerprint_distance_m, or no interpolated
  ///   value): survey it again before touching an AP;
  /// - measured weak: interpolated, strongest RSSI below min_rssi_dbm;
  /// - measured, too few APs: interpolated, at or above min_rssi_dbm but fewer than min_aps APs at count_rssi_dbm.
  std::size_t cells_not_measured = 0, cells_measured_weak = 0, cells_measured_few_aps = 0;
  double area_not_measured_m2 = 0.0, area_measured_weak_m2 = 0.0, area_measured_few_aps_m2 = 0.0;
  /// "not measured", "measured weak", "too few APs": the reason with the largest area (ties in that order).
  std::string main_reason() const;
};

struct GapResult {
  std::vector<std::uint8_t> mask;  ///< per cell: 1 = gap (listed or not)
  /// per cell: why it is a gap: 0 = not a gap, 1 = not measured, 2 = measured weak, 3 = measured, too few APs
  std::vector<std::uint8_t> reason;
  GridGeometry geometry;
  std::vector<Gap> gaps;  ///< 8-connected regions >= min_area_m2, largest first (ties: by centroid)
  double free_area_m2 = 0.0;
  double gap_area_m2 = 0.0;  ///< of the listed gaps
  double not_measured_area_m2 = 0.0, measured_weak_area_m2 = 0.0, measured_few_aps_area_m2 = 0.0;  ///< of them
  std::size_t unlisted_small = 0;  ///< regions below min_area_m2
  RadioLayerResult strongest;      ///< the strongest-RSSI layer used (empty raster when no RSSI criterion)
};

GapResult find_coverage_gaps(const FreeSpaceGrid& grid, const RadioSamples& samples, const GapConfig& config);

// ---- free space from map data -------------------------------------------------------------------------------

struct FreeSpaceConfig {
  double resolution_m = 0.25;       ///< [m] cell side
  double band_below_m = 0.3;        ///< [m] map points lower than (sensor height - this) are floor, ignored
  double band_above_m = 1.0;        ///< [m] map points higher than (sensor height + this) are ceiling, ignored
  double margin_m = 2.0;            ///< [m] grid margin around the data
  double max_range_m = 15.0;        ///< [m] map cloud: free space is carved by rays from the trajectory up to this
  int rays = 720;                   ///< map cloud: rays per carving pose over 360 deg
  double pose_step_m = 1.0;         ///< [m] map cloud: trajectory spacing of the carving poses
  int occupied_dilation = 1;        ///< [cells] map cloud: occupied cells grown by this (closes sparse walls)
  bool cloud_obstacles = true;      ///< OctoMap source: in-band map-cloud returns are walls too (glass, see below)
  int cloud_obstacle_dilation = 0;  ///< [cells] growth of those returns (the OctoMap already has the walls)
  bool reachable_only = true;       ///< keep only the free space reachable from the trajectory (see below)
  /// [m] a store without a map (Wi-Fi only): the surveyed area is the cells within this of a fingerprint
  /// (free_space_from_survey); such a grid is never cached, so it is not part of a cache key
  double survey_radius_m = 3.0;
};

/// Free space from a map cloud: cells holding a point in the sensor-height band (relative to the nearest
/// trajectory pose's z) are occupied; free cells are those swept by 2-D rays cast from the trajectory until they
/// hit an occupied cell or max_range_m. Throws UsageError when the trajectory is empty.
FreeSpaceGrid free_space_from_cloud(const std::vector<Eigen::Vector3f>& map_cloud, const Trajectory& trajectory,
                                    const FreeSpaceConfig& config);

/// Free space of a survey without a map (a Wi-Fi-only store: no OctoMap, no map cloud): the cells whose centre lies
/// within survey_radius_m of a survey point (the fingerprints' positions) are free, every other cell is unknown; no
/// wall is known, so none is occupied. Source "survey". The grid spans the points grown by survey_radius_m +
/// margin_m. Throws UsageError when there is no point or survey_radius_m <= 0.
FreeSpaceGrid free_space_from_survey(const std::vector<Eigen::Vector3d>& points, const FreeSpaceConfig& config);

/// Free space from an OctoMap file (.bt): leaves in the sensor-height band (relative to the nearest trajectory
/// pose's z) mark their footprint free or occupied (occupied wins). Throws InputError when the file is not an
/// OctoMap.
FreeSpaceGrid free_space_from_octomap(const std::string& bt_path, const Trajectory& trajectory,
                                      const FreeSpaceConfig& config);

/// Marks occupied every cell that holds a map-cloud point in the sensor-height band (grown by
/// cloud_obstacle_dilation cells), over whatever the grid said. Why: an OctoMap clears the voxels of a glass pane,
/// because most beams pass through it and only a few return, so the space seen through a glass facade is "free" and
/// connected to the corridor; the few returns are in the map cloud. Returns the number of free cells it turned occupied
/// (also added to grid.cloud_obstacle_cells).
std::size_t add_cloud_obstacles(FreeSpaceGrid& grid, const std::vector<Eigen::Vector3f>& map_cloud,
                                const Trajectory& trajectory, const FreeSpaceConfig& config);

/// Keeps only the free cells reachable from the trajectory through free cells (4-connected, so that a diagonal
/// gap between two wall cells does not leak); each trajectory pose seeds the free cell nearest to it within 1 m.
/// The other free cells become Unknown: space seen through a window but not walkable from the survey is not part
/// of the surveyed area (no heatmap there, no coverage gap). Returns the number of cells dropped (also added to
/// grid.unreachable_cells). Throws UsageError when the trajectory is empty.
std::size_t keep_reachable_free_space(FreeSpaceGrid& grid, const Trajectory& trajectory);

}  // namespace radiomap::radio
