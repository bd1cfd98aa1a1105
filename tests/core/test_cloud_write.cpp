// The one point-cloud writer (radiomap/io/cloud_write.hpp, no PCL) against PCL itself: the same bytes as
// pcl::PCDWriter::writeBinary for the same cloud, and PCL reads the files back with the same points, empty
// scans included.
#include <gtest/gtest.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "common/pcl_cloud.hpp"
#include "common/test_util.hpp"
#include "radiomap/error.hpp"
#include "radiomap/io/cloud_write.hpp"

namespace fs = std::filesystem;
using namespace radiomap;

namespace {

// The same scan as a PCLPointCloud2, written by PCL's binary writer.
void write_with_pcl(const fs::path& path, const LidarScan& scan, io::PcdFields fields) {
  const pcl::PCLPointCloud2 c = test_util::pcl_cloud_of(scan, fields.intensity, fields.ring);
  pcl::PCDWriter w;
  ASSERT_EQ(w.writeBinary(path.string(), c, Eigen::Vector4f::Zero(), Eigen::Quaternionf::Identity()), 0);
}

LidarScan random_scan(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-50.0f, 50.0f);
  LidarScan s;
  for (std::size_t i = 0; i < n; ++i) {
    s.points.emplace_back(u(rng), u(rng), u(rng));
    s.intensity.push_back(std::abs(u(rng)));
    s.ring.push_back(static_cast<std::uint16_t>(i % 16));
  }
  return s;
}

TEST(CloudWrite, PcdBytesAreExactlyPclsForEveryFieldSet) {
  if (::getpagesize() != 4096) GTEST_SKIP() << "PCL pads to the page size; this machine's is not 4096";
  const fs::path d = test_util::fresh_dir("cloud_write");
  for (const std::size_t n : {std::size_t{1}, std::size_t{7}, std::size_t{5000}}) {
    const LidarScan s = random_scan(n, static_cast<unsigned>(n));
    for (const io::PcdFields f : {io::PcdFields{false, false}, io::PcdFields{true, false}, io::PcdFields{false, true},
                                  io::PcdFields{true, true}}) {
      io::write_pcd_binary((d / "ours.pcd").string(), s, f);
      write_with_pcl(d / "pcl.pcd", s, f);
      EXPECT_EQ(test_util::read_bytes(d / "ours.pcd"), test_util::read_bytes(d / "pcl.pcd"))
          << n << " points, " << f.intensity << f.ring;
    }
    // The overload without fields writes the ones the scan carries.
    io::write_pcd_binary((d / "ours.pcd").string(), s);
    write_with_pcl(d / "pcl.pcd", s, {true, true});
    EXPECT_EQ(test_util::read_bytes(d / "ours.pcd"), test_util::read_bytes(d / "pcl.pcd"));
    io::write_pcd_binary((d / "ours.pcd").string(), s.points);
    write_with_pcl(d / "pcl.pcd", s, {});
    EXPECT_EQ(test_util::read_bytes(d / "ours.pcd"), test_util::read_bytes(d / "pcl.pcd"));
  }
  // Empty: what PCL writes for an empty cloud, and PCL reads it back as an empty cloud with the fields asked for.
  io::write_pcd_binary((d / "empty.pcd").string(), LidarScan{}, {true, true});
  write_with_pcl(d / "pcl.pcd", LidarScan{}, {true, true});
  EXPECT_EQ(test_util::read_bytes(d / "empty.pcd"), test_util::read_bytes(d / "pcl.pcd"));
  pcl::PCLPointCloud2 blob;
  ASSERT_EQ(pcl::io::loadPCDFile((d / "empty.pcd").string(), blob), 0);
  EXPECT_EQ(blob.width * blob.height, 0u);
  ASSERT_EQ(blob.fields.size(), 5u);
  EXPECT_EQ(blob.fields[4].name, "ring");
  fs::remove_all(d);
}

TEST(CloudWrite, PclReadsThePointsBack) {
  const fs::path d = test_util::fresh_dir("cloud_write");
  const LidarScan s = random_scan(321, 9);
  io::write_pcd_binary((d / "s.pcd").string(), s);
  pcl::PCLPointCloud2 blob;
  ASSERT_EQ(pcl::io::loadPCDFile((d / "s.pcd").string(), blob), 0);
  ASSERT_EQ(blob.width, 321u);
  ASSERT_EQ(blob.point_step, 18u);
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    float xyz[3], in;
    std::uint16_t ring;
    std::memcpy(xyz, blob.data.data() + i * 18, 12);
    std::memcpy(&in, blob.data.data() + i * 18 + 12, 4);
    std::memcpy(&ring, blob.data.data() + i * 18 + 16, 2);
    ASSERT_EQ(Eigen::Vector3f(xyz[0], xyz[1], xyz[2]), s.points[i]) << i;
    ASSERT_EQ(in, s.intensity[i]);
    ASSERT_EQ(ring, s.ring[i]);
  }
  EXPECT_THROW(io::write_pcd_binary((d / "no" / "such" / "dir.pcd").string(), s), IoError);
  fs::remove_all(d);
}

}  // namespace
