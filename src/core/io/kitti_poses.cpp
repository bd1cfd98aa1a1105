#include "radiomap/io/kitti_poses.hpp"

#include <cmath>
#include <cstdio>

#include "radiomap/error.hpp"
#include "radiomap/io/file_writer.hpp"
#include "radiomap/io/text.hpp"

namespace radiomap::io {

namespace {
std::vector<double> read_times_impl(const std::string& path, bool ordered) {
  std::vector<double> out;
  for_each_numeric_record(path, {"stamp"}, "one stamp per line",
                          [&](std::size_t line_no, const std::vector<double>& v, const std::vector<std::string>& tok) {
                            if (ordered && !out.empty() && !(v[0] > out.back()))
                              throw InputError(path, line_no, "stamp",
                                               "timestamp " + tok[0] + " is not after the previous one");
                            out.push_back(v[0]);
                          });
  if (out.empty()) throw InputError(path, "no timestamp in the file");
  return out;
}
}  // namespace

std::vector<double> read_times(const std::string& path) { return read_times_impl(path, true); }
std::vector<double> read_times_unordered(const std::string& path) { return read_times_impl(path, false); }

void write_times(const std::string& path, const std::vector<double>& stamps) {
  FileWriter f(path);
  for (const double t : stamps) f.printf("%.9f\n", t);
  f.close();
}

Trajectory read_kitti_poses(const std::string& poses_path, const std::string& times_path, bool skip_non_monotonic,
                            std::size_t* skipped) {
  const std::vector<double> times = skip_non_monotonic ? read_times_unordered(times_path) : read_times(times_path);
  std::size_t index = 0, dropped = 0;
  Trajectory traj;
  std::size_t last_line = 0;
  for_each_numeric_record(
      poses_path, {"r11", "r12", "r13", "tx", "r21", "r22", "r23", "ty", "r31", "r32", "r33", "tz"},
      "12 fields (row-major 3x4 [R | t])",
      [&](std::size_t ln, const std::vector<double>& v, const std::vector<std::string>&) {
        Eigen::Matrix3d R;
        R << v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10];
        const double ortho = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
        if (ortho > 1e-3 || R.determinant() < 0)
          throw InputError(poses_path, ln, "r11..r33",
                           "rotation is not orthonormal (max |R^T R - I| = " + std::to_string(ortho) + ", det " +
                               std::to_string(R.determinant()) + ")");
        if (index >= times.size())
          throw InputError(poses_path, ln, "",
                           "more poses than stamps in " + times_path + " (" + std::to_string(times.size()) + ")");
        StampedPose p;
        p.stamp = times[index++];
        last_line = ln;
        if (!traj.empty() && !(p.stamp > traj.back().stamp)) {
          ++dropped;  // only reachable with skip_non_monotonic (read_times() checks the order otherwise)
          return;
        }
        p.T_map_robot.linear() = Eigen::Quaterniond(R).normalized().toRotationMatrix();
        p.T_map_robot.translation() = Eigen::Vector3d(v[3], v[7], v[11]);
        traj.push_back(p);
      });
  if (traj.empty()) throw InputError(poses_path, "no pose in the file");
  if (skipped) *skipped = dropped;
  if (index != times.size())
    throw InputError(poses_path, last_line, "",
                     std::to_string(index) + " poses but " + std::to_string(times.size()) + " stamps in " + times_path);
  return traj;
}

void write_kitti_poses(const std::string& path, const Trajectory& trajectory) {
  FileWriter f(path);
  for (const auto& p : trajectory) {
    const Eigen::Matrix<double, 3, 4> M = p.T_map_robot.matrix().topRows<3>();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) f.printf("%.9e%c", M(r, c), (r == 2 && c == 3) ? '\n' : ' ');
  }
  f.close();
}

}  // namespace radiomap::io
