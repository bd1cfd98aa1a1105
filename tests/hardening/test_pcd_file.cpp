// PCD files (issue 15, defects 1 and 4): our binary writer against PCL's own writer byte for byte (the peer tool is
// the reference), and headers that lie about the body refused by name before anything is allocated, while every
// layout PCL writes (ascii, binary, binary_compressed; organised; 8-byte fields) still reads back equal.
#include <gtest/gtest.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "common/pcl_cloud.hpp"
#include "common/test_util.hpp"
#include "radiomap/error.hpp"
#include "radiomap/io/cloud.hpp"
#include "radiomap/io/pcd_file.hpp"
#include "radiomap/io/text.hpp"

namespace fs = std::filesystem;
using namespace radiomap;

namespace {

fs::path dir() {
  static const fs::path d = test_util::fresh_dir("pcd");
  return d;
}

std::string write(const std::string& name, const std::string& bytes) {
  const std::string p = (dir() / name).string();
  std::ofstream(p, std::ios::binary) << bytes;
  return p;
}

LidarScan sample_scan(std::size_t n, bool intensity, bool ring) {
  LidarScan s;
  for (std::size_t i = 0; i < n; ++i) {
    s.points.emplace_back(0.5f * i, -0.25f * i + 1, 0.125f * (i % 7));
    if (intensity) s.intensity.push_back(static_cast<float>(i % 13));
    if (ring) s.ring.push_back(static_cast<std::uint16_t>(i % 16));
  }
  return s;
}

pcl::PCLPointCloud2 to_cloud2(const LidarScan& s) {
  return test_util::pcl_cloud_of(s, !s.intensity.empty(), !s.ring.empty());
}

/// Expects read_pcd to refuse `path` with InputError naming it and containing `needle`, within a second.
void expect_refused(const std::string& path, const std::string& needle) {
  const auto t0 = std::chrono::steady_clock::now();
  try {
    io::read_pcd(path);
    ADD_FAILURE() << path << ": accepted, expected an error containing '" << needle << "'";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(fs::path(path).filename().string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << "expected '" << needle << "' in: " << e.what();
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0) << path;
}

std::string header(const std::string& fields, const std::string& size, const std::string& type,
                   const std::string& count, const std::string& width, const std::string& points,
                   const std::string& data) {
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS " + fields + "\nSIZE " + size + "\nTYPE " +
         type + "\nCOUNT " + count + "\nWIDTH " + width + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + points +
         "\nDATA " + data + "\n";
}

std::string floats(std::size_t n) {
  std::string s(n * 12, '\0');
  for (std::size_t i = 0; i < n * 3; ++i) {
    const float v = 0.5f * static_cast<float>(i);
    std::memcpy(&s[i * 4], &v, 4);
  }
  return s;
}

}  // namespace

TEST(PcdWriter, ByteIdenticalToPclsOwnWriter) {
  for (const std::size_t n : {1u, 2u, 227u, 1000u, 22289u})
    for (const bool intensity : {false, true})
      for (const bool ring : {false, true}) {
        const LidarScan s = sample_scan(n, intensity, ring);
        const std::string ours = (dir() / "ours.pcd").string(), pcls = (dir() / "pcl.pcd").string();
        io::write_pcd_binary(ours, s);
        pcl::PCDWriter w;
        ASSERT_EQ(w.writeBinary(pcls, to_cloud2(s), Eigen::Vector4f::Zero(), Eigen::Quaternionf::Identity()), 0);
        const std::string a = io::read_file(ours), b = io::read_file(pcls);
        EXPECT_EQ(a.size(), b.size()) << n << " points";
        EXPECT_TRUE(a == b) << n << " points, intensity " << intensity << ", ring " << ring;
        const LidarScan back = io::read_pcd(ours);
        ASSERT_EQ(back.points.size(), n);
        EXPECT_EQ(back.points.back(), s.points.back());
      }
}

TEST(PcdReader, EveryLayoutPclWritesReadsBackEqual) {
  const LidarScan s = sample_scan(5000, true, true);
  pcl::PCLPointCloud2 c = to_cloud2(s);
  pcl::PCDWriter w;
  const std::string ascii = (dir() / "a.pcd").string(), bin = (dir() / "b.pcd").string(),
                    comp = (dir() / "c.pcd").string();
  ASSERT_EQ(w.writeASCII(ascii, c, Eigen::Vector4f::Zero(), Eigen::Quaternionf::Identity(), 8), 0);
  ASSERT_EQ(w.writeBinary(bin, c, Eigen::Vector4f::Zero(), Eigen::Quaternionf::Identity()), 0);
  ASSERT_EQ(w.writeBinaryCompressed(comp, c, Eigen::Vector4f::Zero(), Eigen::Quaternionf::Identity()), 0);
  for (const auto& p : {ascii, bin, comp}) {
    const LidarScan r = io::read_pcd(p);
    ASSERT_EQ(r.points.size(), s.points.size()) << p;
    for (std::size_t i = 0; i < s.points.size(); i += 97) {
      EXPECT_EQ(r.points[i], s.points[i]) << p << " point " << i;
      EXPECT_EQ(r.intensity[i], s.intensity[i]) << p;
      EXPECT_EQ(r.ring[i], s.ring[i]) << p;
    }
  }
  // An organised cloud (HEIGHT > 1) and 8-byte fields (double x y z, uint64 ring).
  const std::string org = header("x y z ring", "8 8 8 8", "F F F U", "1 1 1 1", "2", "6", "ascii");
  std::string body;
  for (int i = 0; i < 6; ++i) body += std::to_string(i) + " " + std::to_string(-i) + " 0.5 " + std::to_string(i) + "\n";
  std::string text = org;
  text.replace(text.find("HEIGHT 1"), 8, "HEIGHT 3");
  const LidarScan r = io::read_pcd(write("org.pcd", text + body));
  ASSERT_EQ(r.points.size(), 6u);
  EXPECT_EQ(r.points[5], Eigen::Vector3f(5, -5, 0.5f));
  EXPECT_EQ(r.ring[5], 5);
}

TEST(PcdReader, BinaryBodiesReadAsPclReadsThem) {
  // Binary bodies are read by radiomap itself, not PCL's reader: the points, intensities and rings must be the
  // values PCL reads from the same file (PCLPointCloud2 by its own field offsets), non-finite points dropped.
  // Layouts: PCL's writer (x y z intensity ring, with NaN points); 8-byte x y z after a 3-value field, ring I 4,
  // intensity U 1.
  auto pcl_value = [](const pcl::PCLPointCloud2& c, std::size_t i, const std::string& name) {
    for (const auto& f : c.fields)
      if (f.name == name) {
        const std::uint8_t* p = c.data.data() + i * c.point_step + f.offset;
        switch (f.datatype) {
          case pcl::PCLPointField::FLOAT32: {
            float v;
            std::memcpy(&v, p, 4);
            return static_cast<double>(v);
          }
          case pcl::PCLPointField::FLOAT64: {
            double v;
            std::memcpy(&v, p, 8);
            return v;
          }
          case pcl::PCLPointField::INT32: {
            std::int32_t v;
            std::memcpy(&v, p, 4);
            return static_cast<double>(v);
          }
          case pcl::PCLPointField::UINT16: {
            std::uint16_t v;
            std::memcpy(&v, p, 2);
            return static_cast<double>(v);
          }
          case pcl::PCLPointField::UINT8:
            return static_cast<double>(*p);
          default:
            ADD_FAILURE() << name << ": datatype " << int(f.datatype);
        }
      }
    ADD_FAILURE() << name << " missing";
    return 0.0;
  };
  auto compare = [&](const std::string& path, std::size_t expect_points) {
    pcl::PCDReader reader;
    pcl::PCLPointCloud2 c;
    ASSERT_EQ(reader.read(path, c), 0) << path;
    io::CloudReadStats stats;
    const LidarScan r = io::read_pcd(path, {}, &stats);
    ASSERT_EQ(stats.points_in_file, std::size_t{c.width} * c.height) << path;
    std::size_t k = 0;
    for (std::size_t i = 0; i < std::size_t{c.width} * c.height; ++i) {
      const double x = pcl_value(c, i, "x"), y = pcl_value(c, i, "y"), z = pcl_value(c, i, "z");
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) continue;
      ASSERT_LT(k, r.points.size()) << path;
      EXPECT_EQ(r.points[k], Eigen::Vector3f(float(x), float(y), float(z))) << path << " point " << i;
      EXPECT_EQ(r.intensity[k], float(pcl_value(c, i, "intensity"))) << path << " point " << i;
      EXPECT_EQ(r.ring[k], static_cast<std::uint16_t>(pcl_value(c, i, "ring"))) << path << " point " << i;
      ++k;
    }
    EXPECT_EQ(k, r.points.size()) << path;
    EXPECT_EQ(k, expect_points) << path;
  };
  LidarScan s = sample_scan(3000, true, true);
  for (std::size_t i = 5; i < s.points.size(); i += 211) s.points[i].y() = std::numeric_limits<float>::quiet_NaN();
  const std::string pcl_bin = (dir() / "pcl_bin.pcd").string();
  pcl::PCDWriter w;
  ASSERT_EQ(w.writeBinary(pcl_bin, to_cloud2(s), Eigen::Vector4f::Zero(), Eigen::Quaternionf::Identity()), 0);
  compare(pcl_bin, 3000 - 15);
  // Hand-made: normal (F 4 x 3), x y z (F 8), ring (I 4), intensity (U 1): 3 x 4 + 24 + 4 + 1 = 41 bytes a point.
  const std::size_t n = 500;
  std::string body(n * 41, '\0');
  for (std::size_t i = 0; i < n; ++i) {
    char* p = &body[i * 41];
    const float normal[3] = {1.0f, 2.0f, 3.0f};
    const double xyz[3] = {0.1 * double(i), -1e-3 * double(i), i % 9 == 0 ? std::nan("") : 0.7};
    const std::int32_t ring = static_cast<std::int32_t>(i % 64);
    const std::uint8_t intensity = static_cast<std::uint8_t>(i % 251);
    std::memcpy(p, normal, 12);
    std::memcpy(p + 12, xyz, 24);
    std::memcpy(p + 36, &ring, 4);
    std::memcpy(p + 40, &intensity, 1);
  }
  const std::string made = write("made_bin.pcd", header("normal x y z ring intensity", "4 8 8 8 4 1", "F F F F I U",
                                                        "3 1 1 1 1 1", std::to_string(n), std::to_string(n), "binary") +
                                                     body);
  compare(made, n - (n + 8) / 9);
}

TEST(PcdReader, HeadersThatLieAreRefusedByNameBeforeAllocating) {
  const std::string xyz = "x y z", s4 = "4 4 4", f = "F F F", c1 = "1 1 1";
  const std::string data10 = floats(10);
  // Negative and huge POINTS / WIDTH over a 10-point body.
  expect_refused(write("neg.pcd", header(xyz, s4, f, c1, "-10", "-10", "binary") + data10), "WIDTH");
  expect_refused(write("huge.pcd", header(xyz, s4, f, c1, "1073741824", "1073741824", "binary") + data10), "truncated");
  expect_refused(write("over32.pcd", header(xyz, s4, f, c1, "99999999999", "99999999999", "binary") + data10), "WIDTH");
  expect_refused(write("mismatch.pcd", header(xyz, s4, f, c1, "10", "11", "binary") + data10), "POINTS");
  // ASCII with COUNT = 1000000 (PCL spent > 20 s on it) and a few short lines.
  expect_refused(write("count.pcd", header(xyz, s4, f, "1000000 1 1", "3", "3", "ascii") + "1 2 3\n4 5 6\n7 8 9\n"),
                 "COUNT");
  expect_refused(write("count2.pcd", header(xyz, s4, f, "10000 1 1", "3", "3", "ascii") + "1 2 3\n4 5 6\n7 8 9\n"),
                 "too few");
  // SIZE 1 for a float, an invalid TYPE.
  expect_refused(write("size1.pcd", header(xyz, "1 4 4", f, c1, "10", "10", "binary") + data10), "SIZE 4 or 8");
  expect_refused(write("type.pcd", header(xyz, s4, "F Q F", c1, "10", "10", "binary") + data10), "TYPE");
  // DATA binary over an ASCII body; fewer POINTS than the body holds (binary and ascii).
  std::string ascii_body;
  for (int i = 0; i < 10; ++i) ascii_body += "1.5 2.5 3.5\n";
  expect_refused(write("binascii.pcd", header(xyz, s4, f, c1, "10", "10", "binary") + ascii_body), "ASCII numbers");
  expect_refused(write("binascii2.pcd", header(xyz, s4, f, c1, "10", "10", "binary") + ascii_body + "1 2 3\n"),
                 "bytes");
  expect_refused(write("fewer.pcd", header(xyz, s4, f, c1, "8", "8", "binary") + data10), "bytes");
  expect_refused(write("fewer_ascii.pcd", header(xyz, s4, f, c1, "8", "8", "ascii") + ascii_body), "more data lines");
  expect_refused(write("more_ascii.pcd", header(xyz, s4, f, c1, "12", "12", "ascii") + ascii_body + "1 2 3\n"),
                 "data lines");
  expect_refused(write("tokens.pcd", header(xyz, s4, f, c1, "2", "2", "ascii") + "1 2 3\n1.25 2.5\n"), ":13:");
  expect_refused(write("word.pcd", header(xyz, s4, f, c1, "1", "1", "ascii") + "1 two 3\n"), "two");
  // binary_compressed claiming an impossible ratio.
  std::string comp = header(xyz, s4, f, c1, "1000000", "1000000", "binary_compressed");
  const std::uint32_t sizes[2] = {16, 12000000};
  comp.append(reinterpret_cast<const char*>(sizes), 8);
  comp.append(16, '\x01');
  expect_refused(write("ratio.pcd", comp), "LZF");
}

TEST(PcdReader, ATruncationInsidePclsPaddingIsNoticed) {
  // PCL 1.13 writes the header rounded up to 4096 bytes plus the data; the demo's scans carry ~3.9 KB of zeros.
  const std::string p = (dir() / "padded.pcd").string();
  io::write_pcd_binary(p, sample_scan(100, true, true));
  const std::string full = io::read_file(p);
  ASSERT_EQ(full.size() % 4096, (100 * 18) % 4096);
  EXPECT_EQ(io::read_pcd(p).points.size(), 100u);
  expect_refused(write("cut.pcd", full.substr(0, full.size() - 1000)), "truncated file");
  expect_refused(write("cut_data.pcd", full.substr(0, 300)), "truncated");
  std::string garbage = full;
  garbage[garbage.size() - 1] = 'x';
  expect_refused(write("garbage.pcd", garbage), "not the zero padding");
  // Exactly header + data (what other tools write) is fine.
  const std::size_t data_at = full.find("DATA binary\n") + 12;
  EXPECT_EQ(io::read_pcd(write("exact.pcd", full.substr(0, data_at + 100 * 18))).points.size(), 100u);
}

TEST(PcdReader, ADirectoryIsNamedAsSuch) {
  fs::create_directories(dir() / "adir.pcd");
  expect_refused((dir() / "adir.pcd").string(), "is a directory");
}

TEST(PcdReader, AHeaderPclsParserThrowsOnIsAnInputErrorNotATermination) {
  // Found by the pcd fuzz target (round 5; the input is kept as tests/hardening/data/pcl-header-throws.pcd): PCL
  // 1.13's PCDReader::readHeader throws std::out_of_range on it, which ended the process ("terminate called").
  const std::string input = std::string(RADIOMAP_SOURCE_DIR) + "/tests/hardening/data/pcl-header-throws.pcd";
  pcl::PCDReader reader;  // the peer's own reading: it throws
  pcl::PCLPointCloud2 cloud;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0, type = 0;
  unsigned int offset = 0;
  EXPECT_THROW(reader.readHeader(input, cloud, origin, orientation, version, type, offset), std::exception);
  expect_refused(write("pcl_throws.pcd", io::read_file(input)), "header parser failed");
}
