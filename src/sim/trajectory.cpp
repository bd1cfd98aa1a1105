// Run trajectories: a planned path (lines + corner arcs) at constant speed, body motion, and a drifting estimate.
#include "radiomap/sim/trajectory.hpp"
#include "radiomap/angles.hpp"

#include <algorithm>
#include <cmath>

#include "radiomap/error.hpp"
#include "radiomap/sim/random.hpp"

namespace radiomap::sim {
namespace {
using V2 = Eigen::Vector2d;
double wrap_pi(double a) { return std::atan2(std::sin(a), std::cos(a)); }
}  // namespace

PathPlan::PathPlan(const std::vector<V2>& w, double speed, const MotionConfig& motion) {
  if (w.size() < 2) throw UsageError("PathPlan: needs at least 2 waypoints");
  if (!(speed > 0)) throw UsageError("PathPlan: speed must be > 0");
  for (std::size_t i = 0; i + 1 < w.size(); ++i)
    if ((w[i + 1] - w[i]).norm() < 1e-6) throw UsageError("PathPlan: consecutive waypoints coincide");
  const double max_rate = motion.max_yaw_rate_deg_s * kPi / 180.0;
  const std::size_t n = w.size();
  // Tangent length cut from each side of every interior corner: r tan(theta / 2), at most half of either segment.
  std::vector<double> cut(n, 0.0), turn(n, 0.0);
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const V2 u1 = (w[i] - w[i - 1]).normalized(), u2 = (w[i + 1] - w[i]).normalized();
    turn[i] = std::atan2(u1.x() * u2.y() - u1.y() * u2.x(), u1.dot(u2));
    const double half = std::abs(turn[i]) / 2;
    if (std::abs(turn[i]) < 1e-9) continue;
    if (half >= kPi / 2 - 1e-6) continue;  // a U-turn: go to the waypoint and turn in place
    const double want = motion.corner_radius_m * std::tan(half);
    cut[i] = std::min({want, 0.5 * (w[i] - w[i - 1]).norm(), 0.5 * (w[i + 1] - w[i]).norm()});
  }
  double t = 0.0, s = 0.0;
  auto push = [&](Piece p) {
    p.t0 = t;
    p.s0 = s;
    t += p.duration;
    s += p.length;
    pieces_.push_back(p);
  };
  V2 cursor = w[0];
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const V2 u = (w[i + 1] - w[i]).normalized();
    const V2 line_end = w[i + 1] - u * cut[i + 1];
    Piece line;
    line.arc = false;
    line.p0 = cursor;
    line.dir = u;
    line.length = (line_end - cursor).norm();
    line.yaw0 = std::atan2(u.y(), u.x());
    line.sweep = 0;
    line.duration = line.length / speed;
    if (line.length > 1e-9) push(line);
    cursor = line_end;
    if (i + 2 < n && std::abs(turn[i + 1]) > 1e-9) {
      const double th = turn[i + 1];
      const double half = std::abs(th) / 2;
      const double radius = half < kPi / 2 - 1e-6 ? cut[i + 1] / std::tan(half) : 0.0;
      const V2 left(-u.y(), u.x());
      Piece arc;
      arc.arc = true;
      arc.radius = radius;
      arc.center = cursor + left * (th > 0 ? radius : -radius);
      arc.a0 = std::atan2(cursor.y() - arc.center.y(), cursor.x() - arc.center.x());
      arc.p0 = cursor;
      arc.yaw0 = std::atan2(u.y(), u.x());
      arc.sweep = th;
      arc.length = radius * std::abs(th);
      arc.duration = std::max(arc.length / speed, std::abs(th) / max_rate);
      push(arc);
      const V2 u2 = (w[i + 2] - w[i + 1]).normalized();
      cursor = w[i + 1] + u2 * cut[i + 1];
    }
  }
  duration_ = t;
  length_ = s;
}

PathPlan::Sample PathPlan::at(double t) const {
  Sample out;
  t = std::clamp(t, 0.0, duration_);
  auto it = std::upper_bound(pieces_.begin(), pieces_.end(), t, [](double v, const Piece& p) { return v < p.t0; });
  const Piece& p = *(it == pieces_.begin() ? it : std::prev(it));
  const double f = p.duration > 0 ? std::clamp((t - p.t0) / p.duration, 0.0, 1.0) : 1.0;
  out.s_m = p.s0 + f * p.length;
  if (!p.arc) {
    out.xy = p.p0 + p.dir * (f * p.length);
    out.yaw = p.yaw0;
  } else {
    const double a = p.a0 + f * p.sweep;
    out.xy = p.center + p.radius * V2(std::cos(a), std::sin(a));
    if (p.radius == 0) out.xy = p.center;
    out.yaw = wrap_pi(p.yaw0 + f * p.sweep);
  }
  return out;
}

Trajectory generate_ground_truth(const RunSpec& run, double floor_z_m, double rate_hz, std::uint64_t seed) {
  if (!(rate_hz > 0)) throw UsageError("generate_ground_truth: rate must be > 0");
  const PathPlan plan(run.waypoints, run.speed_mps, run.motion);
  Rng rng(seed);
  const double ph_z = rng.uniform(0, 2 * kPi), ph_r = rng.uniform(0, 2 * kPi), ph_p = rng.uniform(0, 2 * kPi);
  const double deg = kPi / 180.0;
  const MotionConfig& m = run.motion;
  Trajectory traj;
  const std::size_t frames = static_cast<std::size_t>(std::floor(plan.duration_s() * rate_hz + 1e-9)) + 1;
  traj.reserve(frames);
  for (std::size_t k = 0; k < frames; ++k) {
    const double tr = static_cast<double>(k) / rate_hz;
    const auto s = plan.at(tr);
    const double w = 2 * kPi * m.bounce_frequency_hz * tr;
    const double z = floor_z_m + run.sensor_height_m + m.bounce_amplitude_m * std::sin(w + ph_z);
    // A gait sways the body sideways at half the step frequency and pitches it at the step frequency.
    const double roll = m.roll_amplitude_deg * deg * std::sin(0.5 * w + ph_r);
    const double pitch = m.pitch_amplitude_deg * deg * std::sin(w + ph_p);
    StampedPose p;
    p.stamp = run.start_time_s + tr;
    p.T_map_robot = Eigen::Isometry3d::Identity();
    p.T_map_robot.linear() =
        (Eigen::AngleAxisd(s.yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    p.T_map_robot.translation() = Eigen::Vector3d(s.xy.x(), s.xy.y(), z);
    traj.push_back(p);
  }
  return traj;
}

Trajectory generate_estimate(const Trajectory& gt, const DriftConfig& drift, std::uint64_t seed) {
  Trajectory est;
  if (gt.empty()) return est;
  Rng rng(seed);
  const double scale = 1.0 + drift.scale_error_sigma * rng.normal();
  est.reserve(gt.size());
  est.push_back(gt.front());
  for (std::size_t k = 1; k < gt.size(); ++k) {
    // Odometry increment T_prev_cur of the ground truth, perturbed, integrated: DLO without loop closure.
    const Eigen::Isometry3d delta = gt[k - 1].T_map_robot.inverse() * gt[k].T_map_robot;
    const double ds = delta.translation().head<2>().norm();
    const double sq = std::sqrt(ds);
    Eigen::Isometry3d noisy = delta;
    noisy.translation() *= scale;
    noisy.translation().x() += drift.lateral_random_walk_m_sqrt_m * sq * rng.normal();
    noisy.translation().y() += drift.lateral_random_walk_m_sqrt_m * sq * rng.normal();
    noisy.translation().z() += drift.z_random_walk_m_sqrt_m * sq * rng.normal();
    const double dyaw = drift.yaw_random_walk_rad_sqrt_m * sq * rng.normal();
    noisy.linear() = Eigen::AngleAxisd(dyaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * delta.linear();
    StampedPose p;
    p.stamp = gt[k].stamp;
    p.T_map_robot = est.back().T_map_robot * noisy;
    // Keep the rotation orthonormal after many products.
    p.T_map_robot.linear() = Eigen::Quaterniond(p.T_map_robot.rotation()).normalized().toRotationMatrix();
    est.push_back(p);
  }
  return est;
}

StampedPose interpolate_pose(const Trajectory& tr, double t) {
  if (tr.empty()) throw UsageError("interpolate_pose: empty trajectory");
  if (t <= tr.front().stamp) return {t, tr.front().T_map_robot};
  if (t >= tr.back().stamp) return {t, tr.back().T_map_robot};
  auto it = std::upper_bound(tr.begin(), tr.end(), t, [](double v, const StampedPose& p) { return v < p.stamp; });
  const StampedPose& b = *it;
  const StampedPose& a = *std::prev(it);
  const double f = (t - a.stamp) / (b.stamp - a.stamp);
  StampedPose out;
  out.stamp = t;
  out.T_map_robot = Eigen::Isometry3d::Identity();
  const Eigen::Quaterniond qa(a.T_map_robot.rotation()), qb(b.T_map_robot.rotation());
  out.T_map_robot.linear() = qa.slerp(f, qb).toRotationMatrix();
  out.T_map_robot.translation() = (1 - f) * a.T_map_robot.translation() + f * b.T_map_robot.translation();
  return out;
}

double trajectory_length_m(const Trajectory& tr) {
  double len = 0.0;
  for (std::size_t i = 1; i < tr.size(); ++i)
    len += (tr[i].T_map_robot.translation() - tr[i - 1].T_map_robot.translation()).norm();
  return len;
}

}  // namespace radiomap::sim
