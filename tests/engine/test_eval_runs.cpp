// The run directories eval reads (queries.hpp): a LiDAR-only run queries its frames, a Wi-Fi-only run its scans,
// a self-query protocol bounds each query's map; the ground truth against an analytic trajectory; bad input names
// the file and the field.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "radiomap/error.hpp"
#include "radiomap/eval/import_lidar2d.hpp"
#include "radiomap/eval/queries.hpp"
#include "radiomap/io/esp32_log.hpp"
#include "radiomap/io/kitti_bin.hpp"
#include "radiomap/io/kitti_poses.hpp"
#include "radiomap/io/tum.hpp"
#include "synthetic.hpp"

namespace radiomap {
namespace {

namespace fs = std::filesystem;
using namespace eval;

// A straight walk x(t) = 0.5 t, y = 2 (t in [0, 20] s): the truth at any stamp is analytic.
Trajectory line_walk() {
  Trajectory t;
  for (int i = 0; i <= 20; i += 5) {
    StampedPose p;
    p.stamp = i;
    p.T_map_robot.translation() = Eigen::Vector3d(0.5 * i, 2.0, 0.0);
    t.push_back(p);
  }
  return t;
}

class RunDir : public ::testing::Test {
 protected:
  std::string dir;
  void SetUp() override {
    dir = std::string(RADIOMAP_BINARY_DIR) + "/test-eval-runs-" +
          ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir);
    fs::create_directories(dir);
    io::write_tum(dir + "/trajectory_gt.tum", line_walk());
  }
  void TearDown() override { fs::remove_all(dir); }
  // Seven frames at t = 1, 3, ..., 13 s.
  void write_lidar() {
    fs::create_directories(dir + "/lidar");
    const test::Scene scene;
    LidarModel m = LidarModel::vlp16_hires();
    m.azimuth_bins = 90;
    std::vector<double> stamps;
    for (int i = 0; i < 7; ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "/lidar/%06d.bin", i);
      io::write_kitti_bin(dir + name, test::cast_scan(scene, m, 0.5 * (1 + 2 * i), 2.0, 0.0));
      stamps.push_back(1.0 + 2 * i);
    }
    io::write_times(dir + "/lidar/times.txt", stamps);
  }
  // Four scans at t = 2.5, 6.5, 10.5, 14.5 s.
  void write_wifi() {
    std::vector<WifiScan> scans;
    for (int i = 0; i < 4; ++i) {
      WifiScan s;
      s.stamp = 2.5 + 4 * i;
      ApReading r;
      r.mac = 0x0a0000000001ull;
      r.rssi_dbm = -50 - i;
      r.channel = 6;
      s.readings.push_back(r);
      scans.push_back(s);
    }
    io::write_esp32_log(dir + "/wifi.log", scans);
  }
  void write(const std::string& name, const std::string& text) { std::ofstream(dir + "/" + name) << text; }
  // The InputError's message, or "" when none is thrown.
  std::string error_of(int stride = 1) {
    try {
      load_query_set(dir, stride);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(RunDir, ALidarOnlyRunQueriesEveryStrideFrameWithTheTruthAtItsStamp) {
  write_lidar();
  const QuerySet s = load_query_set(dir, 3);
  EXPECT_EQ(s.kind, RunKind::kLidar);
  EXPECT_TRUE(s.protocol.name.empty());
  ASSERT_EQ(s.inputs.size(), 3u);  // frames 0, 3, 6
  for (std::size_t k = 0; k < 3; ++k) {
    const EvalInput& in = s.inputs[k];
    EXPECT_EQ(in.index, 3 * k);
    EXPECT_TRUE(in.has_lidar);
    EXPECT_TRUE(in.wifi.readings.empty());
    EXPECT_DOUBLE_EQ(in.stamp, 1.0 + 6 * k);
    EXPECT_NEAR(in.T_map_robot_gt.translation().x(), 0.5 * in.stamp, 1e-9);
    EXPECT_NEAR(in.T_map_robot_gt.translation().y(), 2.0, 1e-9);
    EXPECT_FALSE(in.scan.points.empty());
    EXPECT_FALSE(in.map_before_stamp < std::numeric_limits<double>::infinity());
  }
}

TEST_F(RunDir, AWifiOnlyRunQueriesItsScans) {
  write_wifi();
  const QuerySet s = load_query_set(dir, 2);
  EXPECT_EQ(s.kind, RunKind::kWifi);
  ASSERT_EQ(s.inputs.size(), 2u);  // scans 0, 2
  EXPECT_EQ(s.inputs[1].index, 2u);
  EXPECT_FALSE(s.inputs[1].has_lidar);
  EXPECT_TRUE(s.inputs[1].scan_file.empty());
  EXPECT_NEAR(s.inputs[1].stamp, 10.5, 1e-6);
  EXPECT_NEAR(s.inputs[1].T_map_robot_gt.translation().x(), 5.25, 1e-6);
  EXPECT_EQ(s.inputs[1].wifi.readings.size(), 1u);
}

TEST_F(RunDir, APairedRunPairsEachScanWithTheNearestFrame) {
  write_lidar();
  write_wifi();
  const QuerySet s = load_query_set(dir, 1);
  EXPECT_EQ(s.kind, RunKind::kLidarWifi);
  ASSERT_EQ(s.inputs.size(), 4u);
  // Scan at 6.5 s: the frame at 7 s; scan at 14.5 s: the last frame (13 s); truth at the frame's stamp.
  EXPECT_DOUBLE_EQ(s.inputs[0].stamp, 3.0);
  EXPECT_DOUBLE_EQ(s.inputs[1].stamp, 7.0);
  EXPECT_DOUBLE_EQ(s.inputs[3].stamp, 13.0);
  EXPECT_NEAR(s.inputs[3].T_map_robot_gt.translation().x(), 6.5, 1e-9);
}

TEST_F(RunDir, TheSelfRevisitProtocolBoundsEachQuerysMap) {
  write_lidar();
  write(
      "protocol.json",
      R"({"protocol": "self_revisit", "exclude_recent_frames": 2, "revisit_radius_m": 3.0, "query_frames": [2, 4, 5, 6]})");
  const QuerySet s = load_query_set(dir, 2);  // every 2nd of the list: frames 2 and 5
  EXPECT_EQ(s.protocol.name, "self_revisit");
  EXPECT_EQ(s.protocol.exclude_recent_frames, 2);
  ASSERT_EQ(s.inputs.size(), 2u);
  EXPECT_EQ(s.inputs[0].index, 2u);
  EXPECT_DOUBLE_EQ(s.inputs[0].map_before_stamp, 1.0);  // frame 0's stamp
  EXPECT_EQ(s.inputs[1].index, 5u);
  EXPECT_DOUBLE_EQ(s.inputs[1].map_before_stamp, 7.0);  // frame 3's stamp
}

TEST_F(RunDir, BadRunsNameTheFileAndTheField) {
  EXPECT_NE(error_of().find("neither lidar/ nor wifi.log"), std::string::npos) << error_of();
  write_lidar();
  write("protocol.json", R"({"protocol": "self_revisit", "exclude_recent_frames": 2, "query_frames": [1]})");
  EXPECT_NE(error_of().find("query_frames[0]"), std::string::npos) << error_of();
  EXPECT_NE(error_of().find("no map before its window"), std::string::npos) << error_of();
  write("protocol.json", R"({"protocol": "self_revisit", "exclude_recent_frames": 2, "query_frames": [3, 3]})");
  EXPECT_NE(error_of().find("query_frames[1]"), std::string::npos) << error_of();
  write("protocol.json", R"({"protocol": "self_revisit", "exclude_recent_frames": 2, "query_frames": [9]})");
  EXPECT_NE(error_of().find("past the run's last frame"), std::string::npos) << error_of();
  write("protocol.json", R"({"protocol": "self_revisit", "exclude": 2, "query_frames": [3]})");
  EXPECT_NE(error_of().find("exclude"), std::string::npos) << error_of();
  EXPECT_NE(error_of().find("protocol.json"), std::string::npos) << error_of();
  write("protocol.json", R"({"protocol": "self_revisit", "exclude_recent_frames": 2, "query_frames": [3]})");
  write_wifi();  // a protocol only in a LiDAR-only run
  EXPECT_NE(error_of().find("needs a LiDAR-only run"), std::string::npos) << error_of();
  fs::remove(dir + "/protocol.json");
  fs::remove(dir + "/trajectory_gt.tum");
  EXPECT_NE(error_of().find("trajectory_gt.tum"), std::string::npos) << error_of();
}

// A fake lidar2d log: two laps of a 10 m x 10 m square, 1 m per frame (40 frames a lap), a planar scanner of 180
// beams at 1 deg from -90 deg (a few beams dropped as no-returns). With a window of 5 frames and 3 m, the
// revisits are analytic: frames 37..39 (within 3 m of frame 0 across the loop's closure) and all of the second lap.
class Lidar2dLog : public ::testing::Test {
 protected:
  std::string log, out;
  void SetUp() override {
    const std::string base = std::string(RADIOMAP_BINARY_DIR) + "/test-lidar2d-" +
                             ::testing::UnitTest::GetInstance()->current_test_info()->name();
    log = base + "-log";
    out = base + "-run";
    fs::remove_all(log);
    fs::remove_all(out);
    fs::create_directories(log + "/velodyne");
    std::ofstream poses(log + "/poses_tum.txt"), times(log + "/times.txt");
    poses << "# timestamp_s x y z qx qy qz qw\n";
    for (int i = 0; i < 80; ++i) {
      const int k = i % 40, side = k / 10, d = k % 10;
      const double x = side == 0 ? d : side == 1 ? 10 : side == 2 ? 10 - d : 0;
      const double y = side == 0 ? 0 : side == 1 ? d : side == 2 ? 10 : 10 - d;
      poses << 5.0 + i << " " << x << " " << y << " 0 0 0 0 1\n";
      times << (i == 20 ? 18.5 : 1.0 * i) << "\n";  // one step back at line 21
      LidarScan s;
      for (int b = 0; b < 180; ++b) {
        if (b % 7 == 3) continue;  // no return
        const double a = (-90.0 + b) * 3.14159265358979323846 / 180, r = 4.0 + 0.01 * b;
        s.points.emplace_back(static_cast<float>(r * std::cos(a)), static_cast<float>(r * std::sin(a)), 0.0f);
      }
      char name[32];
      std::snprintf(name, sizeof name, "/velodyne/%06d.bin", i);
      io::write_kitti_bin(log + name, s);
    }
  }
  void TearDown() override {
    fs::remove_all(log);
    fs::remove_all(out);
  }
  Lidar2dImportOptions opts() const {
    Lidar2dImportOptions o;
    o.exclude_recent_frames = 5;
    o.revisit_radius_m = 3.0;
    return o;
  }
  std::string error_of() {
    try {
      import_lidar2d(log, out, opts());
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(Lidar2dLog, ImportsARunWithItsRevisitProtocol) {
  const Lidar2dImportResult r = import_lidar2d(log, out, opts());
  EXPECT_EQ(r.frames, 80u);
  EXPECT_EQ(r.lidar_model.rings, 1);
  EXPECT_NEAR(r.lidar_model.azimuth_fov_deg, 180.0, 1e-9);
  EXPECT_EQ(r.lidar_model.azimuth_bins, 360);  // 180 beams at 1 deg over the full circle
  EXPECT_NE(r.stamps_source.find("line 21"), std::string::npos) << r.stamps_source;
  const QuerySet s = load_query_set(out, 1);
  EXPECT_EQ(s.kind, RunKind::kLidar);
  EXPECT_EQ(s.protocol.exclude_recent_frames, 5);
  std::vector<std::size_t> expect = {37, 38, 39};
  for (std::size_t i = 40; i < 80; ++i) expect.push_back(i);
  EXPECT_EQ(s.protocol.query_frames, expect);
  ASSERT_EQ(s.inputs.size(), expect.size());
  // Re-timed by index (the median step is 1 s): query i sees the map before frame i - 5's stamp.
  EXPECT_DOUBLE_EQ(s.inputs[0].stamp, 37.0);
  EXPECT_DOUBLE_EQ(s.inputs[0].map_before_stamp, 32.0);
  EXPECT_NEAR(s.inputs[3].T_map_robot_gt.translation().x(), 0.0, 1e-9);  // frame 40 = frame 0's pose
  EXPECT_NEAR(s.inputs[3].T_map_robot_gt.translation().y(), 0.0, 1e-9);
  EXPECT_EQ(s.inputs[3].scan.points.size(), 180u - 26u);
  EXPECT_TRUE(fs::exists(out + "/trajectory_estimate.tum"));
  EXPECT_TRUE(fs::exists(out + "/build.json"));
  EXPECT_TRUE(fs::exists(out + "/run.json"));
  // An existing run is not replaced without force.
  EXPECT_THROW(import_lidar2d(log, out, opts()), UsageError);
}

TEST_F(Lidar2dLog, BadLogsNameFileLineAndFieldAndWriteNothing) {
  {
    std::ofstream p(log + "/poses_tum.txt", std::ios::app);
    p << "85 1 2 0 0 0 zero 1\n";
  }
  std::string e = error_of();
  EXPECT_NE(e.find("poses_tum.txt:82"), std::string::npos) << e;
  EXPECT_NE(e.find("qz"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(out));
  {
    std::ofstream p(log + "/poses_tum.txt", std::ios::app);
    p << "\n";
  }
  std::vector<std::string> lines;
  {
    std::ifstream in(log + "/poses_tum.txt");
    for (std::string l; std::getline(in, l);) lines.push_back(l);
  }
  {
    std::ofstream p(log + "/poses_tum.txt");
    for (std::size_t i = 0; i + 3 < lines.size(); ++i) p << lines[i] << "\n";  // 79 poses for 80 scans
  }
  e = error_of();
  EXPECT_NE(e.find("79 poses for 80 scans"), std::string::npos) << e;
  fs::remove(log + "/times.txt");
  e = error_of();
  EXPECT_NE(e.find("times.txt"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(out));
  for (const auto& f : fs::directory_iterator(fs::path(out).parent_path()))
    EXPECT_NE(f.path().filename().string().rfind("." + fs::path(out).filename().string(), 0), 0u) << f.path();
}

}  // namespace
}  // namespace radiomap
