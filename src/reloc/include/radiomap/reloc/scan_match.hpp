#pragma once
/// @file scan_match.hpp
/// Verification of place candidates against the map by correlative scan matching (E. Olson, "Real-time
/// correlative scan matching", ICRA 2009), searched exactly by branch and bound over two translation resolutions
/// (W. Hess et al., "Real-time loop closure in 2D LIDAR SLAM", ICRA 2016).
///
/// Why: a place descriptor compares the query with keyframes, and in a self-similar corridor the keyframes a door
/// spacing apart have nearly the same descriptor. Scoring the query scan itself against the map, at every pose
/// of a window around a candidate, uses where each door, pilaster and junction is relative to the robot.
///
/// The contract:
/// - The map's horizontal surfaces are dropped when the matcher is built (on a grid of resolution_m voxels: a
///   voxel whose column holds fewer than 3 consecutive occupied voxels through it and at least 7 of whose 8
///   horizontal neighbours, in its layer or the ones above and below, are occupied), so that a floor or ceiling
///   inside the slice does not look like a wall everywhere. The query's are the caller's to drop (the
///   Relocalizer passes vertical_surface_points() of the range image).
/// - The slice: |z| <= band_m in the robot frame (z up; a level robot assumed). The query points in it with a
///   horizontal range in [min_range_m, max_range_m] are projected to the plane and downsampled to one point
///   (the mean) per resolution_m cell.
/// - Per seed, a likelihood field is built from the map points with z - z_seed in the slice within the search
///   window plus max_range_m: L(cell) = exp(-d^2 / (2 sigma^2)), d = distance from the cell centre to the nearest
///   occupied cell centre (d <= 3 sigma, else 0). The cells are placed relative to the seed (one is centred on
///   it), so that levels and coarse_cells, which only change the field's margin, never move a point across a cell
///   border: every depth and width of the branch and bound finds the same best score.
/// - Scan score of a pose (x, y, yaw): the mean of L over the query points it places (the map explains the
///   scan). The search covers the translations on the resolution_m grid within search_radius_m of the seed and
///   the yaws prior +- yaw_window_deg (step yaw_step_deg; also prior + 180 deg when both_headings; a window that
///   spans the circle searches every yaw_step_deg of the circle as one heading); per heading its best pose is
///   exact on that grid (best-first branch and bound over `levels` levels of nodes of coarse_cells^l translations
///   a side, each bounded by the field's max-pool over its extent; levels = 0 scores every pose).
/// - Stamps (optional): a map built with per-point stamps can be searched as it was before a time: a seed's
///   map_before_stamp keeps only the points observed before it (a voxel's stamp is its earliest point's). The
///   self-query protocols use it (a frame is matched against the part of the log before it).
/// - Map score of that pose (the scan explains the map): the map slice is ray-cast from the pose over 360
///   azimuths, those within fov_deg of the robot's heading (0.1 m steps, min_range_m to max_range_m); each first hit,
///   at the mean of its cell's map points, scores exp(-d^2 / (2 sigma^2)) with d its distance to the nearest query
///   point (0 beyond 3 sigma); the mean. It penalises mapped structure the scan should have seen and did not, which the
///   scan score cannot.
/// - A seed's score = scan score x map score (x other_headings_weight for a pose of the other headings); of its
///   heading hypotheses (the prior, its opposite, the other headings), the one with the higher score wins.
/// - The result's pose takes x, y and yaw from the match, and z, roll and pitch from the seed.
/// Deterministic; thread-safe (match() is const, no shared state).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace radiomap::reloc {

struct ScanMatchConfig {
  double resolution_m = 0.2;     ///< [m] cell of the likelihood field and step of the fine translation search
  double sigma_m = 0.2;          ///< [m] std of a point's distance to the map in the likelihood
  double band_m = 0.4;           ///< [m] half height of the slice around the sensor used on both sides
  double min_range_m = 0.5;      ///< [m] query points closer than this (the robot itself) are dropped
  double max_range_m = 25.0;     ///< [m] query points farther than this are dropped
  double search_radius_m = 6.0;  ///< [m] translations searched around each seed
  /// [1/m] >= 0: the search maximises the scan score less this per metre of the pose's horizontal distance from its
  /// seed, so that of two poses that match alike (a corridor's doors one period apart) the one nearer the seed
  /// wins. The scores reported are the raw ones (0 = no prior). The other headings' search (other_headings_weight)
  /// starts at the prior headings' best score / weight on this objective: a pose there pays its prior on top.
  double displacement_weight_per_m = 0.0;
  double yaw_window_deg = 4.0;  ///< [deg] yaws searched on each side of a heading hypothesis (the w prior's
                                ///< error: median 0.15 deg, tail to 5-7 deg on the simulated sites)
  double yaw_step_deg = 0.5;    ///< [deg]
  bool both_headings = true;    ///< also search the prior + 180 deg (a corridor's w profile is near-symmetric)
  /// [-] in [0, 1]: also search every other heading (the circle's yaws other_headings_step_deg apart outside the
  /// windows above), its best pose's score weighted by this: a heading far from the descriptor's must match that
  /// much better to win (0 = not searched; 1 = the descriptor's heading is no prior)
  double other_headings_weight = 0.0;
  double other_headings_step_deg = 1.0;  ///< [deg]
  int coarse_cells = 4;                  ///< [cells] each branch-and-bound level's nodes are this many times wider (per
                                         ///< side) than the level's below, in [1, 16]
  int levels = 1;                ///< [-] branch-and-bound levels above the fine grid (top nodes: coarse_cells^levels
                                 ///< cells a side; 0 = every pose scored), in [0, 6]
  std::size_t max_points = 800;  ///< [-] query points kept (evenly strided after downsampling)
  std::size_t min_points = 30;   ///< [-] fewer query points or map cells than this: not attempted
  bool use_map_score = true;     ///< false: a seed's score is the scan score alone (measured worse: evaluation.md)
  /// [deg] the sensor's horizontal field of view, centred on the robot's +x, in (0, 360]: the map score ray-casts
  /// only the azimuths within it (the Relocalizer passes its LiDAR model's)
  double fov_deg = 360.0;
  /// [-] threads the seeds of one match() are searched on (each seed independently: the answers do not depend on
  /// it), >= 1; the machines radiomap runs on have two cores or more
  std::size_t threads = 2;
};

/// Where to search: a candidate's map position and a heading hypothesis for the robot.
struct ScanMatchSeed {
  Eigen::Isometry3d T_map_robot = Eigen::Isometry3d::Identity();  ///< centre (x, y, z) and prior yaw of the search
  /// [s] only the map points observed before this stamp are matched (needs a stamped map; +inf = all)
  double map_before_stamp = std::numeric_limits<double>::infinity();
  /// false: this seed's search has no displacement prior (ScanMatchConfig::displacement_weight_per_m), for a seed
  /// whose position says little about where the pose is within the window
  bool displacement_prior = true;
};

/// The best pose found around one seed.
struct SeedMatch {
  Eigen::Isometry3d T_map_robot = Eigen::Isometry3d::Identity();  ///< x, y, yaw matched; z, roll, pitch of the seed
  double score = 0.0;                                             ///< [0, 1] scan_score * map_score: the seed's verdict
  double scan_score = 0.0;  ///< [0, 1] mean likelihood of the query points in the map's field (the search's score)
  double map_score = 0.0;   ///< [0, 1] mean likelihood, in the query's field, of the returns the map predicts
  /// score of the best pose of the prior's opposite heading (of the prior's when the opposite won; 0 when
  /// !both_headings)
  double second_heading_score = 0.0;
  bool flipped = false;        ///< the best yaw is the prior + 180 deg
  bool other_heading = false;  ///< the best yaw is one of the other headings (other_headings_weight)
  std::size_t map_cells = 0;   ///< occupied cells of the seed's slice of the map
};

struct ScanMatchResult {
  bool attempted = false;  ///< false: too few query points (reason says so); seeds is then empty
  std::string reason;
  std::size_t query_points = 0;  ///< after slicing, downsampling and striding
  std::vector<SeedMatch> seeds;  ///< aligned with the seeds given
  std::size_t poses_scored = 0;  ///< coarse bounds + fine poses evaluated (the branch and bound's work)
};

class ScanMatcher {
 public:
  /// Indexes `map_points` (map frame) in horizontal tiles. `point_stamps`, empty or one per point, are the times
  /// the points were observed [s] (ScanMatchSeed::map_before_stamp). Throws UsageError for a non-positive
  /// resolution, sigma, step or range, levels outside [0, 8], or a stamp count that is neither 0 nor the points'.
  ScanMatcher(const std::vector<Eigen::Vector3f>& map_points, const ScanMatchConfig& cfg,
              const std::vector<double>& point_stamps = {});
  ~ScanMatcher();
  ScanMatcher(ScanMatcher&&) noexcept;
  ScanMatcher& operator=(ScanMatcher&&) noexcept;

  /// Matches `scan_robot` (points in the robot frame) around every seed.
  ScanMatchResult match(const std::vector<Eigen::Vector3f>& scan_robot, const std::vector<ScanMatchSeed>& seeds) const;

  /// The map slice's range profile from `position_map`: for each of `azimuths` horizontal rays (ray k at azimuth
  /// 2 pi k / azimuths in the map frame, from +x towards +y), the horizontal distance [m] of its first occupied
  /// cell of the slice |z - position_map.z()| <= band_m (the map's resolution_m voxel columns; the ray sampled every
  /// resolution_m / 4 from min_range_m), or NaN when none lies within range_m. Only map points observed before
  /// `before_stamp` count. The slice is the one match() scores against (horizontal surfaces dropped).
  std::vector<float> horizontal_profile(const Eigen::Vector3d& position_map, int azimuths, double range_m,
                                        double before_stamp = std::numeric_limits<double>::infinity()) const;
  /// The same from each of `positions_map` (at one height, else UsageError), on one occupancy grid: profile i is
  /// horizontal_profile(positions_map[i], ...) exactly.
  std::vector<std::vector<float>> horizontal_profiles(
      const std::vector<Eigen::Vector3d>& positions_map, int azimuths, double range_m,
      double before_stamp = std::numeric_limits<double>::infinity()) const;

  const ScanMatchConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace radiomap::reloc
