#include "radiomap/interpolate.hpp"

#include <algorithm>
#include <cmath>

#include "radiomap/error.hpp"

namespace radiomap {

Eigen::Isometry3d interpolate_se3(const Eigen::Isometry3d& T_a, const Eigen::Isometry3d& T_b, double s) {
  const Eigen::Quaterniond q_a(T_a.rotation());
  const Eigen::Quaterniond q_b(T_b.rotation());
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  // Eigen's slerp takes the shortest arc (it flips q_b when the dot product is negative).
  T.linear() = q_a.slerp(s, q_b).normalized().toRotationMatrix();
  T.translation() = (1.0 - s) * T_a.translation() + s * T_b.translation();
  return T;
}

std::optional<Eigen::Isometry3d> interpolate_pose(const Trajectory& trajectory, double stamp) {
  if (trajectory.empty() || !std::isfinite(stamp)) return std::nullopt;
  if (stamp < trajectory.front().stamp || stamp > trajectory.back().stamp) return std::nullopt;
  // First pose with a stamp >= the query.
  const auto it = std::lower_bound(trajectory.begin(), trajectory.end(), stamp,
                                   [](const StampedPose& p, double t) { return p.stamp < t; });
  if (it->stamp == stamp) return it->T_map_robot;
  const StampedPose& b = *it;
  const StampedPose& a = *(it - 1);
  const double s = (stamp - a.stamp) / (b.stamp - a.stamp);
  return interpolate_se3(a.T_map_robot, b.T_map_robot, s);
}

double yaw_of(const Eigen::Isometry3d& T_map_robot) {
  const Eigen::Vector3d x = T_map_robot.rotation() * Eigen::Vector3d::UnitX();
  return std::atan2(x.y(), x.x());
}

void check_trajectory(const Trajectory& trajectory, const std::string& source) {
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    const auto& p = trajectory[i];
    if (!std::isfinite(p.stamp)) throw InputError(source, "pose " + std::to_string(i) + ": stamp is not finite");
    if (!p.T_map_robot.matrix().allFinite())
      throw InputError(source, "pose " + std::to_string(i) + " (stamp " + std::to_string(p.stamp) +
                                   "): non-finite value in the pose");
    if (i > 0 && !(p.stamp > trajectory[i - 1].stamp))
      throw InputError(source, "pose " + std::to_string(i) + ": stamp " + std::to_string(p.stamp) +
                                   " is not after the previous one");
  }
}

}  // namespace radiomap
