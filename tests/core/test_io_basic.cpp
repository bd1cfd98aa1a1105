// Round trips and bad-input errors of the core readers (TUM, ESP32 log, KITTI .bin) and MAC parsing.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "common/test_util.hpp"
#include "radiomap/error.hpp"
#include "radiomap/io/esp32_log.hpp"
#include "radiomap/io/kitti_bin.hpp"
#include "radiomap/io/text.hpp"
#include "radiomap/io/tum.hpp"
#include "radiomap/lidar_model.hpp"

namespace fs = std::filesystem;
using namespace radiomap;

namespace {
using test_util::write_text;
const fs::path& tmpdir() {  // one scratch folder per process, emptied once
  static const fs::path d = test_util::fresh_dir("core");
  return d;
}
std::string error_of(const std::function<void()>& f) { return test_util::input_error_of(f); }
}  // namespace

TEST(Text, EscapeMarkupServesHtmlAndXmlAttributesAndContent) {
  // Entities for & < > ", numeric references for newline and tab, a space for another control character, ' kept.
  EXPECT_EQ(io::escape_markup("a<b>&\"c'\n\t\x01z"), "a&lt;b&gt;&amp;&quot;c'&#10;&#9; z");
  EXPECT_EQ(io::escape_markup("plain text, 3 m"), "plain text, 3 m");
  EXPECT_EQ(io::escape_markup("\xc3\xa9"), "\xc3\xa9");  // UTF-8 passes through
}

TEST(Mac, ParseFormat) {
  Mac m = 0;
  ASSERT_TRUE(parse_mac("AA:bb:0C:dd:Ee:01", m));
  EXPECT_EQ(m, 0xaabb0cddee01ULL);
  EXPECT_EQ(format_mac(m), "aa:bb:0c:dd:ee:01");
  EXPECT_TRUE(parse_mac("aa-bb-0c-dd-ee-01", m));
  EXPECT_FALSE(parse_mac("aa:bb:0c:dd:ee", m));
  EXPECT_FALSE(parse_mac("aa:bb:0c:dd:ee:0g", m));
}

TEST(Tum, RoundTripAndTumConvention) {
  const fs::path p = tmpdir() / "t.tum";
  // A file in the TUM benchmark's own convention: comments, qx qy qz qw order (qw last).
  write_text(p,
             "# timestamp tx ty tz qx qy qz qw\n1.0 1 2 3 0 0 0.7071067811865476 0.7071067811865476\n"
             "2.5 4 5 6 0 0 0 1\n");
  const Trajectory t = io::read_tum(p.string());
  ASSERT_EQ(t.size(), 2u);
  EXPECT_DOUBLE_EQ(t[0].stamp, 1.0);
  // 90 deg about z: x axis maps to y.
  const Eigen::Vector3d x = t[0].T_map_robot.rotation() * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(x.y(), 1.0, 1e-9);
  EXPECT_NEAR(t[1].T_map_robot.translation().z(), 6.0, 1e-12);
  const fs::path q = tmpdir() / "t2.tum";
  io::write_tum(q.string(), t);
  const Trajectory u = io::read_tum(q.string());
  ASSERT_EQ(u.size(), t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_NEAR(u[i].stamp, t[i].stamp, 1e-9);
    EXPECT_TRUE(u[i].T_map_robot.isApprox(t[i].T_map_robot, 1e-6));
  }
}

TEST(Tum, BadInputNamesFileLineField) {
  const fs::path p = tmpdir() / "bad.tum";
  write_text(p, "1 0 0 0 0 0 0 1\n2 0 0 nan 0 0 0 1\n");
  EXPECT_NE(error_of([&] { io::read_tum(p.string()); }).find("bad.tum:2: field 'z'"), std::string::npos);
  write_text(p, "1 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n");
  EXPECT_NE(error_of([&] { io::read_tum(p.string()); }).find(":2: field 'stamp'"), std::string::npos);
  write_text(p, "1 0 0 0 0 0 0\n");
  EXPECT_NE(error_of([&] { io::read_tum(p.string()); }).find(":1: expected 8 fields"), std::string::npos);
  write_text(p, "1 0 0 0 0 0 0 2\n");
  EXPECT_NE(error_of([&] { io::read_tum(p.string()); }).find("not unit"), std::string::npos);
  write_text(p, "# only a comment\n");
  EXPECT_NE(error_of([&] { io::read_tum(p.string()); }).find("no pose"), std::string::npos);
  EXPECT_NE(error_of([&] { io::read_tum((tmpdir() / "missing.tum").string()); }).find("cannot open"),
            std::string::npos);
}

TEST(Esp32Log, RoundTripWithHiddenAndOddSsids) {
  std::vector<WifiScan> scans(2);
  scans[0].readings = {{0x024f1a000007ULL, "corridor,net \"x\"", -61, 1}, {0x024f1a000009ULL, "", -83, 13}};
  scans[1].readings = {{0x024f1a000007ULL, "tab\there", -58, 1}};
  const std::vector<std::vector<double>> stamps = {{10.0, 11.0}, {12.5}};
  const fs::path p = tmpdir() / "w.log";
  io::write_esp32_log(p.string(), scans, stamps);
  const auto back = io::read_esp32_log(p.string());
  ASSERT_EQ(back.size(), 2u);
  EXPECT_DOUBLE_EQ(back[0].stamp, 10.5);  // mean of record times
  EXPECT_DOUBLE_EQ(back[1].stamp, 12.5);
  ASSERT_EQ(back[0].readings.size(), 2u);
  EXPECT_EQ(back[0].readings[0].ssid, "corridor,net \"x\"");
  EXPECT_EQ(back[0].readings[1].ssid, "");
  EXPECT_EQ(back[0].readings[1].channel, 13);
  EXPECT_EQ(back[1].readings[0].ssid, "tab\there");
  EXPECT_EQ(back[1].readings[0].rssi_dbm, -58);
}

TEST(Esp32Log, BadRecords) {
  const fs::path p = tmpdir() / "bad.log";
  write_text(p, "1.0,0,02:4f:1a:00:00:07,-61,1,\"a\"\n1.1,0,02:4f:1a:00:00:07,-62,1,\"a\"\n");
  EXPECT_NE(error_of([&] { io::read_esp32_log(p.string()); }).find("bad.log:2: field 'mac'"), std::string::npos);
  write_text(p, "1.0,0,02:4f:1a:00:00:07,-61,200,\"a\"\n");
  EXPECT_NE(error_of([&] { io::read_esp32_log(p.string()); }).find(":1: field 'channel'"), std::string::npos);
  write_text(p, "1.0,0,02:4f:1a:00:00:07,loud,1,\"a\"\n");
  EXPECT_NE(error_of([&] { io::read_esp32_log(p.string()); }).find(":1: field 'rssi_dbm'"), std::string::npos);
  write_text(p, "1.0,1,02:4f:1a:00:00:07,-61,1,\"a\"\n2.0,0,02:4f:1a:00:00:08,-61,1,\"a\"\n");
  EXPECT_NE(error_of([&] { io::read_esp32_log(p.string()); }).find(":2: field 'scan'"), std::string::npos);
  write_text(p, "# nothing\n");
  EXPECT_NE(error_of([&] { io::read_esp32_log(p.string()); }).find("no Wi-Fi record"), std::string::npos);
}

TEST(KittiBin, RoundTripAndTruncation) {
  LidarScan s;
  s.points = {{1, 2, 3}, {-4.5f, 0.25f, 7}};
  s.intensity = {0.5f, 1.0f};
  const fs::path p = tmpdir() / "s.bin";
  io::write_kitti_bin(p.string(), s);
  EXPECT_EQ(fs::file_size(p), 32u);
  const LidarScan b = io::read_kitti_bin(p.string());
  ASSERT_EQ(b.points.size(), 2u);
  EXPECT_EQ(b.points[1], s.points[1]);
  EXPECT_EQ(b.intensity[0], 0.5f);
  fs::resize_file(p, 30);
  EXPECT_NE(error_of([&] { io::read_kitti_bin(p.string()); }).find("not a multiple of 16"), std::string::npos);
  fs::resize_file(p, 0);
  EXPECT_NE(error_of([&] { io::read_kitti_bin(p.string()); }).find("empty scan"), std::string::npos);
}

TEST(KittiBin, ReadsTheIntelDataSet) {
  // A file written by someone else's converter (shared/data/lidar2d-intel, KITTI layout, z = 0).
  const fs::path p = fs::path(RADIOMAP_SHARED_DIR) / "data/lidar2d-intel/velodyne/000000.bin";
  if (!fs::exists(p)) GTEST_SKIP() << "shared data not present: " << p;
  const LidarScan s = io::read_kitti_bin(p.string());
  EXPECT_GT(s.points.size(), 100u);
  EXPECT_LE(s.points.size(), 180u);  // 180 beams, no-return beams dropped
  for (const auto& pt : s.points) {
    EXPECT_EQ(pt.z(), 0.0f);
    EXPECT_LT(pt.head<2>().norm(), 80.0f);
  }
}

TEST(LidarModel, PresetsMatchDatasheets) {
  const auto vlp = LidarModel::vlp16_hires();
  EXPECT_EQ(vlp.rings, 16);
  EXPECT_DOUBLE_EQ(vlp.ring_elevation_deg(0), -10.0);
  EXPECT_DOUBLE_EQ(vlp.ring_elevation_deg(15), 10.0);
  EXPECT_NEAR(vlp.ring_elevation_deg(1) - vlp.ring_elevation_deg(0), 20.0 / 15.0, 1e-12);
  const auto os1 = LidarModel::os1_32();
  EXPECT_EQ(os1.rings, 32);
  EXPECT_DOUBLE_EQ(os1.ring_elevation_deg(31) - os1.ring_elevation_deg(0), 45.0);
  EXPECT_EQ(os1.ring_of_elevation(22.4), 31);
  EXPECT_EQ(os1.ring_of_elevation(-40), -1);
  EXPECT_THROW(LidarModel::by_name("hdl-64"), UsageError);
}
