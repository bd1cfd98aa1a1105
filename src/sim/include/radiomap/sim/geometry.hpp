#pragma once
/// @file geometry.hpp
/// The site's walls as 2-D segments extruded from floor to ceiling, a uniform grid over them, and the LiDAR
/// ray caster. Frames: everything here is in the `map` frame unless a name says otherwise; metres.
/// Thread safety: SiteGeometry and RayCaster are immutable after construction; all const methods may be called
/// from many threads at once.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <vector>

#include "radiomap/lidar_model.hpp"
#include "radiomap/sim/site.hpp"
#include "radiomap/types.hpp"

namespace radiomap::sim {

/// One wall segment (from floor_z to ceiling_z, or to the top of a low obstacle).
struct Wall {
  Eigen::Vector2d a = Eigen::Vector2d::Zero(), b = Eigen::Vector2d::Zero();  ///< [m] end points
  int material = 0;                                                          ///< index into SiteGeometry::materials
  int space = -1;     ///< the space whose boundary it is, -1 for an explicit wall or an obstacle's side
  int obstacle = -1;  ///< index into SiteGeometry::obstacles when it is a side of a low obstacle (it ends at its top)
};

/// The footprint and top of a low obstacle (one that does not reach the ceiling): its sides are walls that end at
/// top_z_m, and its flat top is a horizontal surface beams from above can hit.
struct ObstacleTop {
  std::vector<Eigen::Vector2d> footprint;  ///< [m] convex, counter-clockwise
  double top_z_m = 0.0;                    ///< [m]
  int material = 0;                        ///< index into SiteGeometry::materials
};

/// The solid model of a site.
struct SiteGeometry {
  std::vector<Wall> walls;
  std::vector<Material> materials;
  std::vector<ObstacleTop> obstacles;  ///< low obstacles only (full-height ones are plain walls)
  double floor_z_m = 0.0;
  double ceiling_z_m = 3.0;
};

/// Builds the walls: the boundary of the union of the site's spaces (pieces shared by two spaces removed,
/// coincident pieces kept once), with the corridors' features cut in and rough walls displaced, then the
/// explicit walls, then the sides of the obstacles that are there (those without `runs`, plus those of `run` when
/// it is given). Deterministic (depends on the site and `run` only, not on a seed).
SiteGeometry build_geometry(const Site& site, const std::string& run = std::string());

/// A uniform 2-D grid of wall indices (cells list the walls whose bounding box touches them).
class WallGrid {
 public:
  WallGrid() = default;
  /// `cell_m` > 0 [m]; throws UsageError otherwise.
  WallGrid(const std::vector<Wall>& walls, double cell_m);
  /// Indices (sorted, unique) of the walls that the segment p -> q crosses (proper crossings and touches).
  std::vector<int> walls_crossed(const std::vector<Wall>& walls, const Eigen::Vector2d& p,
                                 const Eigen::Vector2d& q) const;

  double cell_m() const { return cell_; }
  int nx() const { return nx_; }
  int ny() const { return ny_; }
  Eigen::Vector2d origin() const { return origin_; }
  /// Walls of cell (ix, iy): [begin, end) into cell_walls().
  std::pair<std::uint32_t, std::uint32_t> cell_range(int ix, int iy) const {
    const std::size_t c = static_cast<std::size_t>(iy) * nx_ + ix;
    return {cell_start_[c], cell_start_[c + 1]};
  }
  const std::vector<std::uint32_t>& cell_walls() const { return cell_walls_; }

 private:
  double cell_ = 1.0;
  int nx_ = 0, ny_ = 0;
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();
  std::vector<std::uint32_t> cell_start_;
  std::vector<std::uint32_t> cell_walls_;
};

/// What a ray hit.
struct RayHit {
  double range_m = 0.0;        ///< [m] distance from the ray origin
  int wall = -1;               ///< index of the wall hit, or kFloor / kCeiling
  int material = -1;           ///< material index (-1 for floor and ceiling)
  double cos_incidence = 1.0;  ///< |cos| of the angle between the ray and the surface normal
  bool top = false;            ///< the flat top of a low obstacle (`wall` is then one of its sides)
  static constexpr int kFloor = -1;
  static constexpr int kCeiling = -2;
};

/// Casts rays against a SiteGeometry through a WallGrid.
class RayCaster {
 public:
  struct Config {
    double cell_m = 1.0;  ///< [m] grid cell size
  };
  explicit RayCaster(SiteGeometry geometry) : RayCaster(std::move(geometry), Config{}) {}
  RayCaster(SiteGeometry geometry, Config config);

  /// Nearest surface (wall of any material including glass, the side or top of a low obstacle, floor or
  /// ceiling) along the ray origin + t dir,
  /// t in (t_min, max_range_m]; `dir` must be a unit vector. `ignore_wall` (>= 0) is skipped (used to continue
  /// through a glass pane). Empty when nothing is hit within range.
  std::optional<RayHit> cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_range_m,
                             double t_min = 0.0, int ignore_wall = -1) const;

  /// One LiDAR revolution from the sensor pose T_map_sensor: for each azimuth column (c * 360 / azimuth_bins
  /// degrees, column 0 at +x, counter-clockwise, within the model's FOV) and each ring (model elevations), casts
  /// a beam and applies the measurement model: glass panes return / drop / pass (Material), random dropouts,
  /// grazing-angle dropouts, Gaussian range noise, min/max range. Points are in the sensor frame, ordered by
  /// column then ring; `ring` and `intensity` are filled (intensity = 255 * reflectivity * cos(incidence)).
  /// Deterministic for a given `seed`.
  LidarScan sweep(const Eigen::Isometry3d& T_map_sensor, const LidarModel& model, const LidarNoiseConfig& noise,
                  std::uint64_t seed, double stamp = 0.0) const;

  const SiteGeometry& geometry() const { return geometry_; }
  const WallGrid& grid() const { return grid_; }

 private:
  struct WallData {
    double ax, ay, ex, ey;  // a and b - a
    int material;
    int obstacle;  // -1, or the low obstacle whose side it is
  };
  SiteGeometry geometry_;
  WallGrid grid_;
  std::vector<WallData> walls_;
};

}  // namespace radiomap::sim
