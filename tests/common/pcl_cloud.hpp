#pragma once
// A LidarScan as PCL's own PCLPointCloud2 (x, y, z as FLOAT32, then optionally intensity FLOAT32 and ring UINT16,
// packed in that order), so that tests and the fuzz seeds can have PCL write the files radiomap's readers and writers
// are compared against. Include "common/pcl_cloud.hpp" (links PCL's common headers; only PCL-based tests use it).
#include <pcl/PCLPointCloud2.h>

#include <cstdint>
#include <cstring>

#include "radiomap/types.hpp"

namespace test_util {

/// `scan` as a dense PCLPointCloud2 of height 1; `intensity` / `ring` add those fields (the scan must carry them).
inline pcl::PCLPointCloud2 pcl_cloud_of(const radiomap::LidarScan& scan, bool intensity, bool ring) {
  pcl::PCLPointCloud2 c;
  const auto add = [&](const char* name, std::uint8_t type, std::uint32_t size) {
    pcl::PCLPointField f;
    f.name = name;
    f.offset = c.point_step;
    f.datatype = type;
    f.count = 1;
    c.fields.push_back(f);
    c.point_step += size;
  };
  add("x", pcl::PCLPointField::FLOAT32, 4);
  add("y", pcl::PCLPointField::FLOAT32, 4);
  add("z", pcl::PCLPointField::FLOAT32, 4);
  if (intensity) add("intensity", pcl::PCLPointField::FLOAT32, 4);
  if (ring) add("ring", pcl::PCLPointField::UINT16, 2);
  c.height = 1;
  c.width = static_cast<std::uint32_t>(scan.points.size());
  c.is_dense = true;
  c.row_step = c.point_step * c.width;
  c.data.assign(c.row_step, 0);
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    std::uint8_t* p = c.data.data() + i * c.point_step;
    std::memcpy(p, scan.points[i].data(), 12);
    if (intensity) std::memcpy(p + 12, &scan.intensity[i], 4);
    if (ring) std::memcpy(p + (intensity ? 16 : 12), &scan.ring[i], 2);
  }
  return c;
}

}  // namespace test_util
