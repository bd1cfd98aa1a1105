#pragma once
/// @file registration.hpp
/// Method.md (D): registration of the query scan against the map around the chosen candidate.
///
/// radiomap's own GICP (Segal et al. 2009, "Generalized-ICP") on Eigen + nanoflann, built for one scan against a
/// map that does not change:
///
///     target (once per map)  = map voxel-downsampled to map_voxel_m, a k-d tree over it, per point the covariance
///                              of its k_covariance nearest neighbours regularised to a plane, R diag(eps, 1, 1) R^T
///     source (per query)     = the scan voxel-downsampled to voxel_m (points within max_range_m of the sensor), its
///                              covariances the same way
///     T_map_robot            = argmin sum_i r_i^T (C_j + R C_i R^T)^-1 r_i,  r_i = q_j - T p_i, j = the target
///                              point nearest T p_i within max_correspondence_m; Levenberg-Marquardt on SE(3)
///                              (right perturbation), correspondences re-found at every outer iteration, stopped
///                              when an update is below rotation_epsilon_rad and translation_epsilon_m
///
/// Single-threaded and deterministic: same inputs -> same bytes. No PCL type here.
///
/// "converged" means the answer can be trusted, not merely that the optimiser stopped: a result is converged
/// when the optimiser's update fell below the thresholds within max_iterations AND at least min_overlap of the
/// query points have a map point within overlap_distance_m at the final pose AND fitness_m2 <= max_fitness_m2
/// AND (when max_move_m / max_turn_deg are set, as the Relocalizer does when the guess is a verified pose) the
/// result stays within them of the guess (a slide along a corridor, a heading flip). `reason` says which failed.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

namespace radiomap::reloc {

struct RegistrationConfig {
  double voxel_m = 0.25;        ///< [m] voxel leaf of the query scan (> 0)
  double map_voxel_m = 0.25;    ///< [m] voxel leaf of the map target (> 0)
  double max_range_m = 0.0;     ///< [m] query points farther than this from the sensor are dropped (0 = none)
  double coarse_voxel_m = 1.0;  ///< [m] voxel of a first, coarse level (scan and map); 0 = one level
  double coarse_max_correspondence_m = 3.0;  ///< [m] correspondence distance of the coarse level
  int k_covariance = 10;                     ///< [-] nearest neighbours whose covariance describes a point's surface
  double max_correspondence_m = 1.0;         ///< [m] a query point further than this from every map point is ignored
  int max_iterations = 30;                   ///< [-] outer (correspondence) iterations
  double rotation_epsilon_rad = 1.7e-3;      ///< [rad] stop when an update rotates less than this (0.1 deg) ...
  double translation_epsilon_m = 1e-3;       ///< [m] ... and translates less than this
  double retry_below_overlap = 0.9;          ///< [-] a result that did not converge or explains less of the scan than
                                     ///< this is retried: from the guess turned by +-1 and +-2 retry_yaw_deg, then
                                     ///< with the coarse level first (0 = never retry); a converged attempt beats
                                     ///< one that did not, then the one explaining most of the scan
  double retry_yaw_deg = 5.0;       ///< [deg] yaw step of those retries (0 = none)
  double overlap_distance_m = 0.5;  ///< [m] a query point is "explained" with a map point this close
  double min_overlap = 0.9;         ///< [-] fraction of query points that must be explained to converge
  double max_fitness_m2 = 0.5;      ///< [m^2] mean squared distance of the correspondences above which: not converged
  double max_move_m = 0.0;          ///< [m] a result further than this from the guess (horizontally): not
                                    ///< converged (0 = unchecked)
  double max_turn_deg = 0.0;        ///< [deg] a result turned more than this from the guess: not converged
                                    ///< (0 = unchecked)
  std::size_t max_points = 0;       ///< [-] query points kept after downsampling, evenly strided in scan order
                                    ///< (0 = all)
  int min_points = 30;              ///< [-] fewer query or map points than this: not attempted
};

struct RegistrationResult {
  bool attempted = false;  ///< false when there were too few points (reason says so)
  bool converged = false;  ///< the optimiser converged AND overlap, fitness and the move from the guess are
                           ///< within the config's bounds (file comment)
  Eigen::Isometry3d T_map_robot = Eigen::Isometry3d::Identity();  ///< the refined pose (= the guess if !attempted)
  double fitness_m2 = 0.0;    ///< mean squared distance of the query points to their map correspondence [m^2] at
                              ///< the final pose, over the points with one within max_correspondence_m
  double overlap = 0.0;       ///< [-] fraction of query points with a map point within overlap_distance_m at the end
  int iterations = 0;         ///< outer iterations done at the fine level (correspondence searches)
  int coarse_iterations = 0;  ///< the same at the coarse level (0 when the winning attempt had none)
  int attempts = 0;           ///< optimisations run (1 + retries)
  bool optimizer_converged = false;              ///< the update fell below the epsilons within max_iterations
  double moved_m = 0.0, turned_deg = 0.0;        ///< [m, deg] of the result from the guess (horizontal, yaw)
  std::size_t query_points = 0, map_points = 0;  ///< after downsampling (map: the target's size)
  std::string reason;                            ///< why not attempted / not converged; "" when converged
};

/// A registration target built once per map: the map voxel-downsampled to cfg.map_voxel_m, its k-d tree and the
/// per-point surface covariances. Immutable; shared by copies; safe to use from several threads.
/// Throws UsageError for a non-positive voxel or k_covariance < 3.
class RegistrationTarget {
 public:
  RegistrationTarget() = default;  ///< empty: every registration against it is "not attempted"
  RegistrationTarget(const std::vector<Eigen::Vector3f>& map_points, const RegistrationConfig& cfg);
  std::size_t size() const;
  const std::vector<Eigen::Vector3f>& points() const;  ///< the downsampled points, in voxel-key order
  struct Impl;

 private:
  std::shared_ptr<const Impl> impl_;
  friend RegistrationResult register_scan(const std::vector<Eigen::Vector3f>&, const RegistrationTarget&,
                                          const Eigen::Isometry3d&, const RegistrationConfig&);
};

/// Registers `scan_robot` (points in the robot frame) to a target built once, starting from `T_map_robot_guess`.
/// Throws UsageError for an invalid configuration (non-positive voxel, correspondence distance or iterations).
RegistrationResult register_scan(const std::vector<Eigen::Vector3f>& scan_robot, const RegistrationTarget& target,
                                 const Eigen::Isometry3d& T_map_robot_guess, const RegistrationConfig& cfg);

/// The same against plain map points (map frame): builds the target from them first (for one-off use; a caller
/// with many queries builds a RegistrationTarget once).
RegistrationResult register_scan(const std::vector<Eigen::Vector3f>& scan_robot,
                                 const std::vector<Eigen::Vector3f>& map_points,
                                 const Eigen::Isometry3d& T_map_robot_guess, const RegistrationConfig& cfg);

}  // namespace radiomap::reloc
