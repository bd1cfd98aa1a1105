// PLY files (issue 15): radiomap's own PLY reader (io/ply_file.hpp) against PCL's PLYWriter (the peer tool writes the
// reference files: ascii and binary, with and without its camera element) and against hand-written files whose
// values are known, big-endian included; and the headers that made PCL's PLYReader abort the process refused or
// read correctly.
#include <gtest/gtest.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "common/test_util.hpp"
#include "radiomap/error.hpp"
#include "radiomap/io/cloud.hpp"
#include "radiomap/io/ply_file.hpp"

namespace fs = std::filesystem;
using namespace radiomap;

namespace {

fs::path dir() {
  static const fs::path d = test_util::fresh_dir("ply");
  return d;
}

std::string write(const std::string& name, const std::string& bytes) {
  const std::string p = (dir() / name).string();
  std::ofstream(p, std::ios::binary) << bytes;
  return p;
}

template <typename T>
std::string raw(T v, bool big = false) {
  std::string s(sizeof(T), '\0');
  std::memcpy(s.data(), &v, sizeof(T));
  if (big) std::reverse(s.begin(), s.end());
  return s;
}

}  // namespace

TEST(PlyFile, ReadsWhatPclWrites) {
  pcl::PointCloud<pcl::PointXYZI> c;
  for (int i = 0; i < 37; ++i) {
    pcl::PointXYZI p;
    p.x = 0.25f * i;
    p.y = -1.5f + 0.125f * i;
    p.z = 3.0f - 0.5f * (i % 5);
    p.intensity = static_cast<float>(i % 11);
    c.push_back(p);
  }
  pcl::PLYWriter w;
  std::vector<std::string> files;
  for (bool camera : {true, false}) {
    const std::string a = (dir() / (camera ? "a_cam.ply" : "a.ply")).string();
    const std::string b = (dir() / (camera ? "b_cam.ply" : "b.ply")).string();
    ASSERT_EQ(w.write(a, c, false, camera), 0);
    ASSERT_EQ(w.write(b, c, true, camera), 0);
    files.push_back(a);
    files.push_back(b);
  }
  for (const auto& f : files) {
    const LidarScan s = io::read_ply(f);
    ASSERT_EQ(s.points.size(), c.size()) << f;
    ASSERT_EQ(s.intensity.size(), c.size()) << f;
    for (std::size_t i = 0; i < c.size(); ++i) {
      EXPECT_EQ(s.points[i], Eigen::Vector3f(c[i].x, c[i].y, c[i].z)) << f << " point " << i;
      EXPECT_EQ(s.intensity[i], c[i].intensity) << f << " point " << i;
    }
  }
}

TEST(PlyFile, BigEndianListsAndOtherElementsAreWalked) {
  // Two vertices (double x y z, ushort ring, a list that radiomap skips) and a face element after them.
  const std::string header =
      "ply\nformat binary_big_endian 1.0\ncomment by hand\nelement vertex 2\nproperty double x\n"
      "property double y\nproperty double z\nproperty ushort ring\nproperty list uchar int extra\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  std::string body;
  body += raw(1.5, true) + raw(-2.0, true) + raw(0.25, true) + raw<std::uint16_t>(7, true) + raw<std::uint8_t>(2) +
          raw<std::int32_t>(1, true) + raw<std::int32_t>(2, true);
  body += raw(10.0, true) + raw(20.0, true) + raw(-30.0, true) + raw<std::uint16_t>(300, true) + raw<std::uint8_t>(0);
  body += raw<std::uint8_t>(2) + raw<std::int32_t>(0, true) + raw<std::int32_t>(1, true);
  const LidarScan s = io::read_ply(write("be.ply", header + body));
  ASSERT_EQ(s.points.size(), 2u);
  EXPECT_EQ(s.points[0], Eigen::Vector3f(1.5f, -2.0f, 0.25f));
  EXPECT_EQ(s.points[1], Eigen::Vector3f(10.0f, 20.0f, -30.0f));
  ASSERT_EQ(s.ring.size(), 2u);
  EXPECT_EQ(s.ring[0], 7);
  EXPECT_EQ(s.ring[1], 300);
  // One byte less: truncated; one more: trailing garbage.
  EXPECT_THROW(io::read_ply(write("be_short.ply", header + body.substr(0, body.size() - 1))), InputError);
  EXPECT_THROW(io::read_ply(write("be_long.ply", header + body + "x")), InputError);
}

TEST(PlyFile, HeadersThatCrashedPclAreReadOrRefusedByName) {
  const std::string xyz = "property float x\nproperty float y\nproperty float z\n";
  std::string three;
  for (int i = 0; i < 3; ++i) three += raw(1.0f * i) + raw(2.0f) + raw(3.0f);
  // obj_info num_cols x num_rows disagreeing with the vertex count made PCL write past its cloud (assert, abort):
  // it is a remark, the vertex element is the truth.
  const LidarScan s = io::read_ply(
      write("objinfo.ply",
            "ply\nformat binary_little_endian 1.0\nobj_info num_cols 2\nobj_info num_rows 1\nelement vertex 3\n" + xyz +
                "end_header\n" + three));
  EXPECT_EQ(s.points.size(), 3u);
  struct Case {
    const char* what;
    std::string bytes;
    const char* expect;  // in the message
  };
  const std::vector<Case> cases = {
      {"a garbage header line",
       "ply\nformat ascii 1.0\nelement vertex 1\n" + xyz + "propert# ushort ring\nend_header\n1 2 3\n",
       "unknown header line"},
      {"an unknown type", "ply\nformat ascii 1.0\nelement vertex 1\nproperty int8t x\nend_header\n1\n", "unknown type"},
      {"a negative count", "ply\nformat ascii 1.0\nelement vertex -1\n" + xyz + "end_header\n", "element"},
      {"a count of 2^32", "ply\nformat binary_little_endian 1.0\nelement vertex 4294967296\n" + xyz + "end_header\n",
       "element"},
      {"2^31 vertices in 36 bytes",
       "ply\nformat binary_little_endian 1.0\nelement vertex 2147483648\n" + xyz + "end_header\n" + three, "truncated"},
      {"more ascii rows announced than lines",
       "ply\nformat ascii 1.0\nelement vertex 3\n" + xyz + "end_header\n1 2 3\n", "truncated"},
      {"a value too many", "ply\nformat ascii 1.0\nelement vertex 1\n" + xyz + "end_header\n1 2 3 4\n", "values more"},
      {"an ascii float beyond float", "ply\nformat ascii 1.0\nelement vertex 1\n" + xyz + "end_header\n1 2 1e39\n",
       "field 'z'"},
      {"a negative list length",
       "ply\nformat binary_little_endian 1.0\nelement vertex 1\n" + xyz +
           "element face 1\nproperty list char int v\nend_header\n" + three.substr(0, 12) + raw<std::int8_t>(-1),
       "negative"},
      {"a list past the end",
       "ply\nformat binary_little_endian 1.0\nelement vertex 1\n" + xyz +
           "element face 1\nproperty list uint int v\nend_header\n" + three.substr(0, 12) +
           raw<std::uint32_t>(1u << 30),
       "past the end"},
      {"no vertex element", "ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int v\nend_header\n", "vertex"},
      {"no end_header", "ply\nformat ascii 1.0\nelement vertex 1\n" + xyz, "end_header"},
  };
  for (const auto& c : cases) {
    try {
      io::read_ply(write("case.ply", c.bytes));
      ADD_FAILURE() << c.what << ": accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(c.expect), std::string::npos) << c.what << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find("case.ply"), std::string::npos) << c.what << ": " << e.what();
    }
  }
}
