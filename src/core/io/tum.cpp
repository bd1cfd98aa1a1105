#include "radiomap/io/tum.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>

#include "radiomap/error.hpp"
#include "radiomap/io/file_writer.hpp"
#include "radiomap/io/text.hpp"

namespace radiomap::io {

Trajectory read_tum(const std::string& path) {
  Trajectory traj;
  for_each_numeric_record(
      path, {"stamp", "x", "y", "z", "qx", "qy", "qz", "qw"}, "8 fields 'stamp x y z qx qy qz qw'",
      [&](std::size_t line_no, const std::vector<double>& v, const std::vector<std::string>& tok) {
        Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
        const double norm = q.norm();
        if (std::abs(norm - 1.0) > 1e-3)
          throw InputError(path, line_no, "qx qy qz qw", "quaternion is not unit (norm " + std::to_string(norm) + ")");
        q.normalize();
        if (!traj.empty() && !(v[0] > traj.back().stamp))
          throw InputError(path, line_no, "stamp", "timestamp " + tok[0] + " is not after the previous one");
        StampedPose p;
        p.stamp = v[0];
        p.T_map_robot = Eigen::Isometry3d::Identity();
        p.T_map_robot.linear() = q.toRotationMatrix();
        p.T_map_robot.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
        traj.push_back(p);
      });
  if (traj.empty()) throw InputError(path, "no pose in the file");
  return traj;
}

void write_tum(const std::string& path, const Trajectory& trajectory, const std::string& header_comment) {
  FileWriter f(path);
  if (!header_comment.empty()) f.printf("# %s\n", header_comment.c_str());
  f.printf("# timestamp x y z qx qy qz qw\n");
  for (const auto& p : trajectory) {
    const Eigen::Quaterniond q(p.T_map_robot.rotation());
    const Eigen::Vector3d t = p.T_map_robot.translation();
    f.printf("%.9f %.6f %.6f %.6f %.9f %.9f %.9f %.9f\n", p.stamp, t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w());
  }
  f.close();
}

}  // namespace radiomap::io
