#include "radiomap/io/kitti_bin.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>

#include "radiomap/error.hpp"
#include "radiomap/io/file_writer.hpp"
#include "radiomap/io/text.hpp"

namespace radiomap::io {

LidarScan read_kitti_bin(const std::string& path) {
  const std::string bytes = read_file(path);
  if (bytes.size() % 16 != 0)
    throw InputError(path, "size " + std::to_string(bytes.size()) +
                               " bytes is not a multiple of 16 (x, y, z, intensity float32): truncated?");
  if (bytes.empty()) throw InputError(path, "empty scan (no point)");
  const std::size_t n = bytes.size() / 16;
  LidarScan scan;
  scan.points.resize(n);
  scan.intensity.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    float v[4];
    std::memcpy(v, bytes.data() + i * 16, 16);
    if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]))
      throw InputError(path, "point " + std::to_string(i) + " has a non-finite coordinate");
    scan.points[i] = Eigen::Vector3f(v[0], v[1], v[2]);
    scan.intensity[i] = v[3];
  }
  return scan;
}

void write_kitti_bin(const std::string& path, const LidarScan& scan) {
  FileWriter f(path);
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const float v[4] = {scan.points[i].x(), scan.points[i].y(), scan.points[i].z(),
                        i < scan.intensity.size() ? scan.intensity[i] : 0.0f};
    f.write(v, sizeof v);
  }
  f.close();
}

}  // namespace radiomap::io
