// The one point-cloud writer (cloud_write.hpp): binary PCD in PCL's layout, binary PLY.
#include "radiomap/io/cloud_write.hpp"

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>

#include "radiomap/error.hpp"
#include "radiomap/io/file_writer.hpp"

namespace radiomap::io {
namespace {

constexpr std::size_t kPage = 4096;  // PCL stretches a binary PCD to page size + data size

}  // namespace

void pcd_binary_bytes(const LidarScan& scan, PcdFields fields, std::string& out) {
  const std::size_t n = scan.points.size();
  const std::size_t step = 12 + (fields.intensity ? 4 : 0) + (fields.ring ? 2 : 0);
  std::string names = "x y z", sizes = "4 4 4", types = "F F F", counts = "1 1 1";
  if (fields.intensity) names += " intensity", sizes += " 4", types += " F", counts += " 1";
  if (fields.ring) names += " ring", sizes += " 2", types += " U", counts += " 1";
  const std::string header = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS " + names + "\nSIZE " +
                             sizes + "\nTYPE " + types + "\nCOUNT " + counts + "\nWIDTH " + std::to_string(n) +
                             "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(n) + "\nDATA binary\n";
  if (header.size() > kPage) throw UsageError("PCD header longer than a page");
  // header, the packed points, then zeros: PCL sizes the file as one page plus the data.
  out.assign(kPage + n * step, '\0');
  std::memcpy(out.data(), header.data(), header.size());
  char* p = out.data() + header.size();
  for (std::size_t i = 0; i < n; ++i, p += step) {
    std::memcpy(p, scan.points[i].data(), 12);
    std::size_t at = 12;
    if (fields.intensity) {
      const float v = i < scan.intensity.size() ? scan.intensity[i] : 0.0f;
      std::memcpy(p + at, &v, 4);
      at += 4;
    }
    if (fields.ring) {
      const std::uint16_t v = i < scan.ring.size() ? scan.ring[i] : 0;
      std::memcpy(p + at, &v, 2);
    }
  }
}

PcdFields pcd_fields_of(const LidarScan& scan) {
  const std::size_t n = scan.points.size();
  PcdFields fields;
  fields.intensity = n > 0 && scan.intensity.size() == n;
  fields.ring = n > 0 && scan.ring.size() == n;
  return fields;
}

void write_pcd_binary(const std::string& path, const LidarScan& scan, PcdFields fields) {
  // Plain write(2) through FileWriter, never a memory map (PCL's writer fills one, which dies of SIGBUS on a full
  // disk): a full disk is IoError "PATH: cannot write: no space left on device".
  std::string bytes;
  pcd_binary_bytes(scan, fields, bytes);
  write_file(path, bytes);
}

void write_pcd_binary(const std::string& path, const LidarScan& scan) {
  write_pcd_binary(path, scan, pcd_fields_of(scan));
}

void write_pcd_binary(const std::string& path, const std::vector<Eigen::Vector3f>& points) {
  LidarScan s;
  s.points = points;
  write_pcd_binary(path, s, PcdFields{});
}

void write_ply_binary(const std::string& path, const std::vector<Eigen::Vector3f>& points) {
  // Written directly (the format is three lines of header and packed floats), little-endian.
  FileWriter f(path);
  f.printf(
      "ply\nformat binary_little_endian 1.0\ncomment radiomap map cloud (map frame, metres)\n"
      "element vertex %zu\nproperty float x\nproperty float y\nproperty float z\nend_header\n",
      points.size());
  for (const auto& p : points) f.write(p.data(), 3 * sizeof(float));
  f.close();
}

}  // namespace radiomap::io
