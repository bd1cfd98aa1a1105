#pragma once
/// @file interpolate.hpp
/// SE(3) interpolation on a trajectory: the pose of every Wi-Fi scan and every LiDAR frame of a survey.
///
/// Interpolation is decoupled (as in the TUM / evo tools): the translation is linear in time and the rotation is
/// the spherical linear interpolation (slerp, shortest arc) of the two bracketing quaternions. A stamp outside
/// the trajectory's closed time span [front().stamp, back().stamp] has no pose: it is never extrapolated.
/// All functions are pure and thread-safe.
#include <Eigen/Geometry>
#include <optional>
#include <string>

#include "radiomap/types.hpp"

namespace radiomap {

/// Pose at fraction s in [0, 1] between T_a (s = 0) and T_b (s = 1): linear translation, slerp rotation.
Eigen::Isometry3d interpolate_se3(const Eigen::Isometry3d& T_a, const Eigen::Isometry3d& T_b, double s);

/// T_map_robot at `stamp` [s], or std::nullopt when the stamp is outside the trajectory's time span (or the
/// trajectory is empty). O(log n). Precondition: stamps strictly increasing (what the readers guarantee).
std::optional<Eigen::Isometry3d> interpolate_pose(const Trajectory& trajectory, double stamp);

/// Yaw [rad] of a pose: atan2 of the rotated x axis' y and x components (heading in the map's xy plane).
double yaw_of(const Eigen::Isometry3d& T_map_robot);

/// Throws InputError(`source`, ...) unless stamps are finite and strictly increasing and poses finite.
void check_trajectory(const Trajectory& trajectory, const std::string& source);

}  // namespace radiomap
