#pragma once
/// @file trajectory.hpp
/// Trajectories of a run: the ground truth T_map_robot from waypoints + speed (corners rounded, turns limited in
/// yaw rate, body motion of the platform added), and a DLO-like estimate that drifts slowly from it.
/// All functions are pure (thread-safe).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "radiomap/sim/site.hpp"
#include "radiomap/types.hpp"

namespace radiomap::sim {

/// The planned path: straight lines between waypoints with circular arcs at the corners (radius up to
/// MotionConfig::corner_radius_m, smaller where segments are short; 0 = a turn in place). Travelled at
/// `speed_mps`, arcs no faster than max_yaw_rate_deg_s.
class PathPlan {
 public:
  /// Throws UsageError when fewer than 2 waypoints, two consecutive waypoints coincide, or speed <= 0.
  PathPlan(const std::vector<Eigen::Vector2d>& waypoints, double speed_mps, const MotionConfig& motion);
  double duration_s() const { return duration_; }
  double length_m() const { return length_; }
  /// Planar pose at time t in [0, duration] (clamped): x, y [m], yaw [rad]; and the path length done [m].
  struct Sample {
    Eigen::Vector2d xy = Eigen::Vector2d::Zero();
    double yaw = 0.0;
    double s_m = 0.0;
  };
  Sample at(double t) const;

 private:
  struct Piece {
    // line: p0 + s dir; arc: center + radius (cos, sin)(a0 + f sweep)
    Eigen::Vector2d p0 = Eigen::Vector2d::Zero(), dir = Eigen::Vector2d::UnitX(), center = Eigen::Vector2d::Zero();
    double length = 0, yaw0 = 0, sweep = 0, radius = 0, a0 = 0, duration = 0, t0 = 0, s0 = 0;
    bool arc = false;
  };
  std::vector<Piece> pieces_;
  double duration_ = 0.0, length_ = 0.0;
};

/// Ground truth of a run at every LiDAR frame: stamps start_time_s + k / rate_hz for k = 0 .. while inside the
/// plan's duration. Translation z = floor + sensor_height (+ bounce); roll/pitch from the platform's body motion
/// with phases drawn from `seed`.
Trajectory generate_ground_truth(const RunSpec& run, double floor_z_m, double rate_hz, std::uint64_t seed);

/// DLO-like estimate with the same stamps: starts at the true first pose and integrates the true odometry
/// increments perturbed by a constant scale error, yaw and vertical random walks and an in-plane position random
/// walk (DriftConfig, per square root of travelled distance). Deterministic for `seed`.
Trajectory generate_estimate(const Trajectory& ground_truth, const DriftConfig& drift, std::uint64_t seed);

/// Pose at time t by linear interpolation of the translation and slerp of the rotation between the two
/// neighbouring poses (clamped to the ends). Throws UsageError on an empty trajectory.
StampedPose interpolate_pose(const Trajectory& trajectory, double t);

/// Path length of a trajectory [m] (sum of translation steps).
double trajectory_length_m(const Trajectory& trajectory);

}  // namespace radiomap::sim
