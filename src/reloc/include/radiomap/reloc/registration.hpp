#pragma once
/// @file registration.hpp
/// Method.md (D): registration of the query scan against the map around the chosen candidate (GICP, PCL).
/// No PCL type in this header.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace radiomap::reloc {

struct RegistrationConfig {
  double voxel_m = 0.5;                  ///< [m] voxel leaf for the query scan and the cropped map (0 = none)
  double crop_radius_m = 15.0;           ///< [m] map points within this horizontal distance of the guess are used
  double max_correspondence_m = 2.0;     ///< [m] GICP max correspondence distance
  int max_iterations = 30;               ///< [-] GICP iterations
  double transformation_epsilon = 1e-6;  ///< [-] GICP convergence threshold on the transform increment
  int k_correspondences = 15;            ///< [-] neighbours for the GICP covariances
  double max_fitness_m2 = 0.5;           ///< [m^2] mean squared inlier distance above which it is "not converged"
  int min_points = 30;                   ///< [-] fewer query or map points than this: not attempted
  bool downsample_map = true;            ///< false: map_points are already downsampled (the Relocalizer does it once)
};

struct RegistrationResult {
  bool attempted = false;  ///< false when there were too few points (reason says so)
  bool converged = false;  ///< GICP converged and fitness <= max_fitness_m2
  Eigen::Isometry3d T_map_robot = Eigen::Isometry3d::Identity();  ///< the refined pose (= the guess if !attempted)
  double fitness_m2 = 0.0;  ///< PCL fitness score: mean squared distance of inlier correspondences [m^2]
  int iterations = 0;       ///< GICP iterations done (PCL reports this as nr_iterations_)
  std::size_t query_points = 0, map_points = 0;  ///< after downsampling / cropping
  std::string reason;                            ///< why not attempted / not converged; "" when converged
};

/// Registers `scan_robot` (points in the robot frame) to `map_points` (map frame) starting from `T_map_robot_guess`.
/// Thread-safe (no shared state); the map is cropped and downsampled on every call.
RegistrationResult register_scan(const std::vector<Eigen::Vector3f>& scan_robot,
                                 const std::vector<Eigen::Vector3f>& map_points,
                                 const Eigen::Isometry3d& T_map_robot_guess, const RegistrationConfig& cfg);

/// Voxel-grid downsampling (centroid per occupied voxel), output sorted by voxel key (deterministic).
std::vector<Eigen::Vector3f> voxel_downsample(const std::vector<Eigen::Vector3f>& points, double leaf_m);

}  // namespace radiomap::reloc
