// Binary PCD writer (the only file of the simulator that includes PCL).
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>

#include <cstring>

#include "radiomap/error.hpp"
#include "radiomap/sim/simulate.hpp"

namespace radiomap::sim {

void write_pcd_binary(const std::string& path, const LidarScan& scan) {
  pcl::PCLPointCloud2 cloud;
  const auto field = [](const char* name, std::uint32_t offset, std::uint8_t type) {
    pcl::PCLPointField f;
    f.name = name;
    f.offset = offset;
    f.datatype = type;
    f.count = 1;
    return f;
  };
  cloud.fields = {field("x", 0, pcl::PCLPointField::FLOAT32), field("y", 4, pcl::PCLPointField::FLOAT32),
                  field("z", 8, pcl::PCLPointField::FLOAT32), field("intensity", 12, pcl::PCLPointField::FLOAT32),
                  field("ring", 16, pcl::PCLPointField::UINT16)};
  const std::size_t n = scan.points.size();
  cloud.point_step = 18;
  cloud.width = static_cast<std::uint32_t>(n);
  cloud.height = 1;
  cloud.row_step = cloud.point_step * cloud.width;
  cloud.is_dense = true;
  cloud.is_bigendian = false;
  cloud.data.resize(static_cast<std::size_t>(cloud.row_step));
  for (std::size_t i = 0; i < n; ++i) {
    std::uint8_t* p = cloud.data.data() + i * cloud.point_step;
    std::memcpy(p, scan.points[i].data(), 12);
    const float in = i < scan.intensity.size() ? scan.intensity[i] : 0.0f;
    std::memcpy(p + 12, &in, 4);
    const std::uint16_t ring = i < scan.ring.size() ? scan.ring[i] : 0;
    std::memcpy(p + 16, &ring, 2);
  }
  pcl::PCDWriter writer;
  if (n == 0) {
    // PCL refuses to write an empty cloud in binary; write the header-only file it would have written.
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) throw IoError(path + ": cannot open for writing");
    const std::string header =
        writer.generateHeaderBinary(cloud, Eigen::Vector4f::Zero(), Eigen::Quaternionf::Identity());
    const bool ok = std::fwrite(header.data(), 1, header.size(), f) == header.size();
    if (std::fclose(f) != 0 || !ok) throw IoError(path + ": write failed");
    return;
  }
  if (writer.writeBinary(path, cloud, Eigen::Vector4f::Zero(), Eigen::Quaternionf::Identity()) != 0)
    throw IoError(path + ": cannot write PCD");
}

}  // namespace radiomap::sim
