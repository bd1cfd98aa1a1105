// LiDAR models with per-ring elevation tables, their JSON, recognition from the clouds, calibration files, the
// range-image projection of uneven rings, and the PointCloud2 decoder on hand-built byte layouts.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "common/test_util.hpp"
#include "radiomap/angles.hpp"
#include "radiomap/error.hpp"
#include "radiomap/lidar_model.hpp"
#include "radiomap/reloc/extractors.hpp"
#include "radiomap/rosbag/import.hpp"
#include "radiomap/rosbag/pointcloud2.hpp"

namespace fs = std::filesystem;
using namespace radiomap;

namespace {

constexpr double kDeg = radiomap::kPi / 180.0;

const fs::path& tmp_dir() { return test_util::suite_dir("lidar_models"); }

Eigen::Vector3f polar(double range, double az_deg, double el_deg) {
  return Eigen::Vector3f(static_cast<float>(range * std::cos(el_deg * kDeg) * std::cos(az_deg * kDeg)),
                         static_cast<float>(range * std::cos(el_deg * kDeg) * std::sin(az_deg * kDeg)),
                         static_cast<float>(range * std::sin(el_deg * kDeg)));
}

}  // namespace

TEST(LidarTable, Hdl64eIsUnevenAndMatchesItsNominalCalibration) {
  const LidarModel m = LidarModel::by_name("hdl64e");
  ASSERT_EQ(m.rings, 64);
  ASSERT_EQ(m.ring_elevations_deg.size(), 64u);
  EXPECT_NEAR(m.ring_elevation_deg(0), -24.33, 1e-9);                                 // lowest laser of the lower block
  EXPECT_NEAR(m.ring_elevation_deg(63), 2.0, 1e-9);                                   // highest of the upper block
  EXPECT_NEAR(m.ring_elevation_deg(1) - m.ring_elevation_deg(0), 0.5, 1e-9);          // lower block: 1/2 deg
  EXPECT_NEAR(m.ring_elevation_deg(63) - m.ring_elevation_deg(62), 1.0 / 3.0, 2e-3);  // upper block: 1/3 deg
  EXPECT_EQ(m.elevation_min_deg, m.ring_elevations_deg.front());
  EXPECT_EQ(m.elevation_max_deg, m.ring_elevations_deg.back());
  const LidarModel v = LidarModel::by_name("vlp32c");
  EXPECT_EQ(v.rings, 32);
  EXPECT_DOUBLE_EQ(v.elevation_min_deg, -25.0);
  EXPECT_DOUBLE_EQ(v.elevation_max_deg, 15.0);
  EXPECT_THROW(LidarModel::by_name("hdl-64"), UsageError);
}

TEST(LidarTable, RingOfElevationIsTheNearestTableEntry) {
  const LidarModel m = LidarModel::by_name("hdl64e");
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(m.elevation_min_deg - 0.2, m.elevation_max_deg + 0.15);
  for (int i = 0; i < 20000; ++i) {
    const double el = u(rng);
    int best = 0;
    for (int r = 1; r < m.rings; ++r)
      if (std::abs(el - m.ring_elevation_deg(r)) < std::abs(el - m.ring_elevation_deg(best))) best = r;
    ASSERT_EQ(m.ring_of_elevation(el), best) << "elevation " << el;
  }
  EXPECT_EQ(m.ring_of_elevation(-24.33 - 0.26), -1);  // beyond half the first spacing (0.25 deg)
  EXPECT_EQ(m.ring_of_elevation(2.0 + 0.17), -1);     // beyond half the last spacing (1/6 deg)
}

TEST(LidarTable, EveryRingOfAnUneven64RingModelLandsOnItsOwnRow) {
  const LidarModel m = LidarModel::by_name("hdl64e");
  LidarScan with_ring, without_ring;
  for (int r = 0; r < m.rings; ++r)
    for (int k = 0; k < 4; ++k) {
      const double az = -170.0 + 90.0 * k + 1.3 * r;
      with_ring.points.push_back(polar(12.0 + 0.1 * r, az, m.ring_elevation_deg(r)));
      with_ring.ring.push_back(static_cast<std::uint16_t>(r));
    }
  without_ring.points = with_ring.points;
  for (const LidarScan* s : {&with_ring, &without_ring}) {
    const RangeImage img = reloc::project_to_range_image(*s, m);
    ASSERT_EQ(img.rows, 64);
    for (int row = 0; row < img.rows; ++row) {
      int filled = 0;
      float range = -1;
      for (int c = 0; c < img.cols; ++c)
        if (!img.empty_at(row, c)) ++filled, range = img.at(row, c);
      // Row 0 is the highest ring: ring 63 - row, four points, at its own range.
      ASSERT_EQ(filled, 4) << "row " << row << (s == &with_ring ? " (ring field)" : " (elevation)");
      EXPECT_NEAR(range, 12.0 + 0.1 * (63 - row), 1e-4) << "row " << row;
    }
  }
  // The table matters: binned as if evenly spaced over the same span, rings share rows and rows stay empty.
  LidarModel even = m;
  even.ring_elevations_deg.clear();
  const RangeImage e = reloc::project_to_range_image(without_ring, even);
  int empty_rows = 0;
  for (int row = 0; row < e.rows; ++row) {
    bool any = false;
    for (int c = 0; c < e.cols; ++c) any = any || !e.empty_at(row, c);
    empty_rows += any ? 0 : 1;
  }
  EXPECT_GT(empty_rows, 5);
}

TEST(LidarTable, JsonRoundTripKeepsTheTableAndLeavesEvenModelsAsBefore) {
  const LidarModel m = LidarModel::by_name("vlp32c");
  const std::string j = lidar_model_to_json(m);
  EXPECT_NE(j.find("ring_elevations_deg"), std::string::npos);
  const LidarModel back = lidar_model_from_json(j, "model.json");
  EXPECT_EQ(back.ring_elevations_deg, m.ring_elevations_deg);
  EXPECT_EQ(back.rings, 32);
  // An even model's JSON has no table key (stores written before tables read and write the same bytes).
  EXPECT_EQ(lidar_model_to_json(LidarModel::vlp16_hires()),
            "{\"name\":\"vlp16-hires\",\"rings\":16,\"elevation_min_deg\":-10.0,\"elevation_max_deg\":10.0,"
            "\"azimuth_bins\":1800,\"azimuth_fov_deg\":360.0,\"min_range_m\":0.3,\"max_range_m\":100.0,"
            "\"rate_hz\":10.0}");
  // A table that is not increasing, or of the wrong size, is refused naming the field.
  std::string bad = j;
  bad.replace(bad.find("-25.0"), 5, "99.0");
  EXPECT_THROW(lidar_model_from_json(bad, "model.json"), InputError);
  try {
    lidar_model_from_json(
        R"({"name":"x","rings":3,"elevation_min_deg":-1,"elevation_max_deg":1,"azimuth_bins":100,
            "ring_elevations_deg":[-1,1]})",
        "m.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("ring_elevations_deg"), std::string::npos) << e.what();
  }
}

TEST(LidarTable, CalibrationFilesGiveTheirTables) {
  // Ouster metadata: beam_altitude_angles from the top beam down, lidar_mode "2048x10".
  const fs::path ouster = tmp_dir() / "os1.json";
  {
    std::ofstream f(ouster);
    f << R"({"prod_line": "OS-1-16", "lidar_mode": "2048x10", "beam_altitude_angles": [)";
    for (int i = 0; i < 16; ++i) f << (i ? "," : "") << 15.0 - 2.1 * i + (i % 3) * 0.05;
    f << "]}";
  }
  const LidarModel o = rosbag::lidar_model_from_option(ouster.string());
  EXPECT_EQ(o.rings, 16);
  EXPECT_EQ(o.azimuth_bins, 2048);
  EXPECT_EQ(o.name, "os1-16-calibrated");
  EXPECT_NEAR(o.ring_elevation_deg(15), 15.0, 1e-12);                  // the top beam is radiomap's last ring
  EXPECT_NEAR(o.ring_elevation_deg(0), 15.0 - 2.1 * 15 + 0.0, 1e-12);  // i = 15: 15 % 3 = 0
  // velodyne_pointcloud calibration YAML: vert_correction in radians, any laser order.
  const fs::path yaml = tmp_dir() / "hdl32.yaml";
  {
    std::ofstream f(yaml);
    f << "lasers:\n";
    for (int i : {3, 0, 2, 1})
      f << "- {dist_correction: 1.4, laser_id: " << i << ", rot_correction: 0.0,\n"
        << "   vert_correction: " << (-0.2 + 0.05 * i) << "}\n";
    f << "num_lasers: 4\n";
  }
  const LidarModel v = rosbag::lidar_model_from_option(yaml.string());
  ASSERT_EQ(v.rings, 4);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(v.ring_elevation_deg(i), (-0.2 + 0.05 * i) / kDeg, 1e-9);
  EXPECT_THROW(rosbag::lidar_model_from_option("no-such-model"), UsageError);
}

TEST(LidarRecognition, RingCountAndElevationsPickOnePreset) {
  auto seen = [](const LidarModel& m, double noise) {
    std::vector<double> el = m.elevations_deg();
    for (std::size_t i = 0; i < el.size(); ++i) el[i] += (i % 2 ? noise : -noise);
    return el;
  };
  for (const auto& name : LidarModel::preset_names()) {
    const LidarModel m = LidarModel::by_name(name);
    const auto hits = rosbag::recognise_lidar(seen(m, 0.05), m.rings);
    ASSERT_EQ(hits.size(), 1u) << name;
    EXPECT_EQ(hits[0], name);
  }
  // Rings that returned nothing (NaN) do not stop it; a wrong spread or ring count does.
  std::vector<double> el = seen(LidarModel::by_name("vlp16-hires"), 0.0);
  el[15] = el[14] = std::nan("");
  EXPECT_EQ(rosbag::recognise_lidar(el, 16), std::vector<std::string>{"vlp16-hires"});
  std::vector<double> wide = seen(LidarModel::by_name("vlp16-hires"), 0.0);
  for (double& e : wide) e *= 1.2;  // -12..+12: no VLP-16 variant
  EXPECT_TRUE(rosbag::recognise_lidar(wide, 16).empty());
  EXPECT_TRUE(rosbag::recognise_lidar(seen(LidarModel::os1_32(), 0.0), 33).empty());
}

// ---------------------------------------------------------------------------------------------------------------
// PointCloud2 payloads built byte by byte.

namespace {

using rosbag::CloudLayout;
using rosbag::PointFieldInfo;

void put(std::vector<std::uint8_t>& buf, std::size_t at, const void* v, std::size_t n, bool big_endian) {
  const auto* b = static_cast<const std::uint8_t*>(v);
  for (std::size_t i = 0; i < n; ++i) buf[at + i] = big_endian ? b[n - 1 - i] : b[i];
}

struct RefPoint {
  float x, y, z, intensity;
  std::uint16_t ring;
  float time;
};

std::vector<RefPoint> ref_points() {
  std::vector<RefPoint> p;
  for (int i = 0; i < 50; ++i)
    p.push_back({1.5f + 0.25f * i, -3.0f + 0.125f * i, 0.5f - 0.0625f * i, static_cast<float>(i % 7) * 11.0f,
                 static_cast<std::uint16_t>(i % 16), 1e-3f * static_cast<float>(i)});
  return p;
}

/// Velodyne XYZIRT (22-byte points), little- or big-endian.
std::vector<std::uint8_t> velodyne_bytes(const std::vector<RefPoint>& pts, bool be, CloudLayout& l) {
  l = CloudLayout{};
  l.width = static_cast<std::uint32_t>(pts.size());
  l.point_step = 22;
  l.row_step = 22 * l.width;
  l.is_bigendian = be;
  l.fields = {{"x", 0, 7, 1},          {"y", 4, 7, 1},     {"z", 8, 7, 1},
              {"intensity", 12, 7, 1}, {"ring", 16, 4, 1}, {"time", 18, 7, 1}};
  std::vector<std::uint8_t> b(l.row_step);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const std::size_t o = i * 22;
    put(b, o, &pts[i].x, 4, be);
    put(b, o + 4, &pts[i].y, 4, be);
    put(b, o + 8, &pts[i].z, 4, be);
    put(b, o + 12, &pts[i].intensity, 4, be);
    put(b, o + 16, &pts[i].ring, 2, be);
    put(b, o + 18, &pts[i].time, 4, be);
  }
  return b;
}

}  // namespace

TEST(PointCloud2, VelodyneLayoutBothByteOrders) {
  const auto pts = ref_points();
  for (bool be : {false, true}) {
    CloudLayout l;
    const auto bytes = velodyne_bytes(pts, be, l);
    const auto d = rosbag::decode_pointcloud2(l, bytes.data(), bytes.size(), 100.0, "test");
    ASSERT_EQ(d.scan.points.size(), pts.size());
    ASSERT_EQ(d.scan.ring.size(), pts.size());
    ASSERT_EQ(d.point_time_s.size(), pts.size());
    EXPECT_EQ(d.time_field, rosbag::PointTimeField::kVelodyneTime);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      EXPECT_EQ(d.scan.points[i], Eigen::Vector3f(pts[i].x, pts[i].y, pts[i].z)) << i << (be ? " BE" : " LE");
      EXPECT_EQ(d.scan.intensity[i], pts[i].intensity);
      EXPECT_EQ(d.scan.ring[i], pts[i].ring);
      EXPECT_FLOAT_EQ(static_cast<float>(d.point_time_s[i]), pts[i].time);
    }
    EXPECT_EQ(d.max_ring, 15);
  }
}

TEST(PointCloud2, OusterOrganisedLayoutDropsNoReturns) {
  // Ouster's legacy PointOS layout: 48-byte points, x y z at 0/4/8, intensity float32 at 16, t uint32 (ns) at 20,
  // reflectivity uint16 at 24, ring uint8 at 26, ambient uint16 at 28, range uint32 at 32; 4 rows x 6 columns.
  CloudLayout l;
  l.height = 4;
  l.width = 6;
  l.point_step = 48;
  l.row_step = 48 * 6 + 16;  // padded rows
  l.fields = {{"x", 0, 7, 1},          {"y", 4, 7, 1},        {"z", 8, 7, 1},
              {"intensity", 16, 7, 1}, {"t", 20, 6, 1},       {"reflectivity", 24, 4, 1},
              {"ring", 26, 2, 1},      {"ambient", 28, 4, 1}, {"range", 32, 6, 1}};
  std::vector<std::uint8_t> b(l.row_step * l.height, 0xAB);
  std::vector<Eigen::Vector3f> expect;
  for (std::uint32_t r = 0; r < 4; ++r)
    for (std::uint32_t c = 0; c < 6; ++c) {
      const std::size_t o = r * l.row_step + c * l.point_step;
      const bool no_return = (r + c) % 5 == 0;
      const float x = no_return ? 0.f : 2.0f + c, y = no_return ? 0.f : 0.5f * r, z = no_return ? 0.f : -0.25f;
      std::memcpy(&b[o], &x, 4);
      std::memcpy(&b[o + 4], &y, 4);
      std::memcpy(&b[o + 8], &z, 4);
      const float in = 7.0f * c;
      std::memcpy(&b[o + 16], &in, 4);
      const std::uint32_t t = 1000000u * c;  // 1 ms per column
      std::memcpy(&b[o + 20], &t, 4);
      b[o + 26] = static_cast<std::uint8_t>(r);
      if (!no_return) expect.emplace_back(x, y, z);
    }
  const auto d = rosbag::decode_pointcloud2(l, b.data(), b.size(), 5.0, "test");
  EXPECT_EQ(d.points_in_message, 24u);
  EXPECT_EQ(d.dropped_invalid, 24u - expect.size());
  ASSERT_EQ(d.scan.points, expect);
  EXPECT_EQ(d.time_field, rosbag::PointTimeField::kOusterT);
  ASSERT_EQ(d.scan.ring.size(), expect.size());
  EXPECT_EQ(d.scan.ring.back(), 3);
  EXPECT_NEAR(d.point_time_s.back(), 5e-3, 1e-12);
}

TEST(PointCloud2, Float64XyzAndNanPoints) {
  CloudLayout l;
  l.width = 3;
  l.point_step = 32;
  l.row_step = 96;
  l.is_bigendian = true;
  l.fields = {{"z", 16, 8, 1}, {"y", 8, 8, 1}, {"x", 0, 8, 1}, {"timestamp", 24, 8, 1}};
  std::vector<std::uint8_t> b(96, 0);
  const double v[3][4] = {{1.25, -2.5, 3.75, 10.5}, {std::nan(""), 1, 1, 10.6}, {-1, -2, -3, 10.7}};
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 4; ++k) put(b, static_cast<std::size_t>(i * 32 + k * 8), &v[i][k], 8, true);
  const auto d = rosbag::decode_pointcloud2(l, b.data(), b.size(), 10.0, "test");
  ASSERT_EQ(d.scan.points.size(), 2u);
  EXPECT_EQ(d.scan.points[0], Eigen::Vector3f(1.25f, -2.5f, 3.75f));
  EXPECT_EQ(d.scan.points[1], Eigen::Vector3f(-1, -2, -3));
  EXPECT_TRUE(d.scan.ring.empty());
  EXPECT_TRUE(d.scan.intensity.empty());
  EXPECT_NEAR(d.point_time_s[1], 0.7, 1e-9);  // absolute timestamp -> after the header stamp
}

TEST(PointCloud2, MalformedLayoutsAreRefusedNamingTheField) {
  const auto pts = ref_points();
  CloudLayout l;
  auto bytes = velodyne_bytes(pts, false, l);
  auto message = [&](CloudLayout bad, std::size_t size) -> std::string {
    try {
      rosbag::decode_pointcloud2(bad, bytes.data(), size, 0, "survey.bag: topic '/p' message 3");
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  CloudLayout no_z = l;
  no_z.fields.erase(no_z.fields.begin() + 2);
  EXPECT_NE(message(no_z, bytes.size()).find("no x, y and z"), std::string::npos);
  EXPECT_NE(message(no_z, bytes.size()).find("message 3"), std::string::npos);
  CloudLayout past = l;
  past.fields[5].offset = 20;  // time runs past the 22-byte point
  EXPECT_NE(message(past, bytes.size()).find("fields.time"), std::string::npos);
  EXPECT_NE(message(l, bytes.size() - 1).find("data"), std::string::npos);  // payload shorter than announced
  CloudLayout int_x = l;
  int_x.fields[0].datatype = 4;
  EXPECT_NE(message(int_x, bytes.size()).find("FLOAT32 or FLOAT64"), std::string::npos);
  CloudLayout short_row = l;
  short_row.row_step = 10;
  EXPECT_NE(message(short_row, bytes.size()).find("row_step"), std::string::npos);
}
