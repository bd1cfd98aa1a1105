// Readers of issue 4 against references: analytic poses, the same data in another convention (TUM vs KITTI),
// hand-written files in the producing tool's own convention (WiGLE app, ILC, PCL ASCII PCD / PLY), brute force.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <random>
#include <set>

#include "common/test_util.hpp"
#include "radiomap/angles.hpp"
#include "radiomap/error.hpp"
#include "radiomap/interpolate.hpp"
#include "radiomap/io/cloud.hpp"
#include "radiomap/io/ilc.hpp"
#include "radiomap/io/kitti_poses.hpp"
#include "radiomap/io/scan_dir.hpp"
#include "radiomap/io/text.hpp"
#include "radiomap/io/tum.hpp"
#include "radiomap/io/wigle.hpp"

namespace fs = std::filesystem;
using namespace radiomap;

namespace {
using test_util::write_text;
fs::path tmpdir(const std::string& name) { return test_util::fresh_dir("readers", name); }
std::string error_of(const std::function<void()>& f) { return test_util::input_error_of(f); }
const std::string kShared = RADIOMAP_SHARED_DIR;
}  // namespace

// ---- SE(3) interpolation ----------------------------------------------------------------------------------------

TEST(Interpolate, MatchesAnalyticMotion) {
  // Translation linear in time, rotation at a constant rate about a fixed axis: exactly what linear + slerp give.
  const Eigen::Vector3d p0(1, -2, 0.5), v(0.7, 0.2, -0.1);
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.5, 1.0).normalized();
  const double omega = 0.9;  // [rad/s]
  auto truth = [&](double t) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(omega * t, axis).toRotationMatrix();
    T.translation() = p0 + v * t;
    return T;
  };
  Trajectory traj;
  for (int i = 0; i <= 20; ++i) traj.push_back({0.5 * i, truth(0.5 * i)});
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 10.0);
  for (int k = 0; k < 200; ++k) {
    const double t = u(rng);
    const auto T = interpolate_pose(traj, t);
    ASSERT_TRUE(T.has_value()) << t;
    EXPECT_LT((T->matrix() - truth(t).matrix()).cwiseAbs().maxCoeff(), 1e-9) << "t = " << t;
  }
  ASSERT_TRUE(interpolate_pose(traj, 0.0).has_value());
  ASSERT_TRUE(interpolate_pose(traj, 10.0).has_value());
  EXPECT_TRUE(interpolate_pose(traj, 10.0)->isApprox(truth(10.0), 1e-12));
  EXPECT_FALSE(interpolate_pose(traj, -1e-9).has_value());  // never extrapolated
  EXPECT_FALSE(interpolate_pose(traj, 10.0 + 1e-9).has_value());
  EXPECT_FALSE(interpolate_pose({}, 1.0).has_value());
}

TEST(Interpolate, SlerpTakesTheShortArc) {
  Eigen::Isometry3d a = Eigen::Isometry3d::Identity(), b = Eigen::Isometry3d::Identity();
  a.linear() = Eigen::AngleAxisd(3.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  b.linear() = Eigen::AngleAxisd(-3.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  // Half way along the short arc (through +-pi), not through 0.
  EXPECT_NEAR(std::abs(yaw_of(interpolate_se3(a, b, 0.5))), kPi, 1e-9);
}

TEST(Interpolate, CheckTrajectoryRejectsNanAndNonMonotonic) {
  Trajectory t(3);
  t[0].stamp = 0;
  t[1].stamp = 1;
  t[2].stamp = 2;
  EXPECT_NO_THROW(check_trajectory(t, "t"));
  t[1].T_map_robot.translation().x() = std::nan("");
  EXPECT_NE(error_of([&] { check_trajectory(t, "t"); }).find("non-finite"), std::string::npos);
  t[1].T_map_robot.translation().x() = 0;
  t[2].stamp = 1;
  EXPECT_NE(error_of([&] { check_trajectory(t, "t"); }).find("not after"), std::string::npos);
}

// ---- KITTI poses + times -----------------------------------------------------------------------------------------

TEST(KittiPoses, IntelKittiEqualsIntelTum) {
  // The Intel data set ships the same trajectory in both conventions: compare pose by pose.
  // The log has stamps that go back (the first on line 296 of times.txt): strict reading names it, skipping drops
  // every stamp not after the last kept one (4 of them, counted here independently).
  const std::string dir = kShared + "/data/lidar2d-intel";
  if (!fs::exists(dir)) GTEST_SKIP() << "shared data not present: " << dir << " (set RADIOMAP_SHARED_DIR)";
  EXPECT_NE(error_of([&] {
              io::read_kitti_poses(dir + "/poses_kitti.txt", dir + "/times.txt");
            }).find("times.txt:296: field 'stamp'"),
            std::string::npos);
  std::size_t skipped = 0;
  const Trajectory k = io::read_kitti_poses(dir + "/poses_kitti.txt", dir + "/times.txt", true, &skipped);
  std::size_t expect_skipped = 0;
  double kept = -1e300;
  for (const auto& line : io::read_lines(dir + "/times.txt")) {
    const double t = std::stod(line);
    if (t > kept)
      kept = t;
    else
      ++expect_skipped;
  }
  EXPECT_EQ(expect_skipped, 4u);
  EXPECT_EQ(skipped, expect_skipped);
  ASSERT_EQ(k.size(), 910u - expect_skipped);
  // Reference: the TUM file parsed directly here (stamp x y z qx qy qz qw), the same non-monotonic row dropped.
  std::vector<std::vector<double>> tum;
  for (const auto& line : io::read_lines(dir + "/poses_tum.txt")) {
    const auto tok = io::split_ws(line);
    if (tok.empty() || tok[0][0] == '#') continue;
    std::vector<double> v;
    for (const auto& x : tok) v.push_back(std::stod(x));
    if (!tum.empty() && !(v[0] > tum.back()[0])) continue;
    tum.push_back(v);
  }
  ASSERT_EQ(tum.size(), k.size());
  for (std::size_t i = 0; i < k.size(); ++i) {
    const auto& v = tum[i];
    EXPECT_LT((k[i].T_map_robot.translation() - Eigen::Vector3d(v[1], v[2], v[3])).norm(), 1e-5) << i;
    const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    EXPECT_LT((k[i].T_map_robot.rotation() - q.normalized().toRotationMatrix()).cwiseAbs().maxCoeff(), 1e-6) << i;
    // times.txt is relative to the first scan; the TUM file keeps the log's clock.
    EXPECT_NEAR(k[i].stamp - k[0].stamp, v[0] - tum[0][0], 1e-5) << i;
  }
}

TEST(KittiPoses, RoundTripAndBadInput) {
  const fs::path d = tmpdir("kitti");
  Trajectory traj;
  for (int i = 0; i < 5; ++i) {
    StampedPose p;
    p.stamp = 0.1 * i;
    p.T_map_robot.linear() = Eigen::AngleAxisd(0.3 * i, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    p.T_map_robot.translation() = Eigen::Vector3d(i, -i, 0.5 * i);
    traj.push_back(p);
  }
  io::write_kitti_poses((d / "poses.txt").string(), traj);
  std::vector<double> stamps;
  for (const auto& p : traj) stamps.push_back(p.stamp);
  io::write_times((d / "times.txt").string(), stamps);
  const Trajectory back = io::read_kitti_poses((d / "poses.txt").string(), (d / "times.txt").string());
  ASSERT_EQ(back.size(), traj.size());
  for (std::size_t i = 0; i < traj.size(); ++i) {
    EXPECT_TRUE(back[i].T_map_robot.isApprox(traj[i].T_map_robot, 1e-8));
    EXPECT_NEAR(back[i].stamp, traj[i].stamp, 1e-9);
  }
  const std::string id = "1 0 0 0 0 1 0 0 0 0 1 0\n";
  write_text(d / "p.txt", id + "1 0 0 nan 0 1 0 0 0 0 1 0\n");
  write_text(d / "t.txt", "0\n1\n");
  EXPECT_NE(error_of([&] {
              io::read_kitti_poses((d / "p.txt").string(), (d / "t.txt").string());
            }).find("p.txt:2: field 'tx'"),
            std::string::npos);
  write_text(d / "p.txt", id + "2 0 0 0 0 1 0 0 0 0 1 0\n");
  EXPECT_NE(
      error_of([&] { io::read_kitti_poses((d / "p.txt").string(), (d / "t.txt").string()); }).find("not orthonormal"),
      std::string::npos);
  write_text(d / "p.txt", id + id + id);
  EXPECT_NE(error_of([&] {
              io::read_kitti_poses((d / "p.txt").string(), (d / "t.txt").string());
            }).find("more poses than stamps"),
            std::string::npos);
  write_text(d / "p.txt", id + id);
  write_text(d / "t.txt", "0\n0\n");
  EXPECT_NE(error_of([&] { io::read_times((d / "t.txt").string()); }).find("t.txt:2: field 'stamp'"),
            std::string::npos);
  write_text(d / "p.txt", id + "1 0 0 0 0 1 0 0 0 0 1\n");
  write_text(d / "t.txt", "0\n1\n");
  EXPECT_NE(error_of([&] {
              io::read_kitti_poses((d / "p.txt").string(), (d / "t.txt").string());
            }).find(":2: expected 12 fields"),
            std::string::npos);
}

// ---- ILC path files ----------------------------------------------------------------------------------------------

TEST(Ilc, ChannelOfFrequency) {
  EXPECT_EQ(io::channel_of_frequency(2412), 1);
  EXPECT_EQ(io::channel_of_frequency(2437), 6);
  EXPECT_EQ(io::channel_of_frequency(2472), 13);
  EXPECT_EQ(io::channel_of_frequency(2484), 14);
  EXPECT_EQ(io::channel_of_frequency(5180), 36);
  EXPECT_EQ(io::channel_of_frequency(5785), 157);
  EXPECT_EQ(io::channel_of_frequency(1234), 0);
}

TEST(Ilc, HandWrittenFile) {
  const fs::path d = tmpdir("ilc");
  write_text(d / "walk.txt",
             "#\tstartTime:1000\n"
             "1000\tTYPE_WAYPOINT\t1.0\t2.0\n"
             "2000\tTYPE_WIFI\tnet-a\taa:bb:cc:00:00:01\t-50\t2412\t1990\n"
             "2000\tTYPE_WIFI\t\taa:bb:cc:00:00:02\t-70\t5180\t1500\n"        // 500 ms old: kept (max age 2 s)
             "2000\tTYPE_WIFI\tnet-c\taa:bb:cc:00:00:03\t-80\t2437\t-5000\n"  // stale: dropped
             "2000\tTYPE_BEACON\tuuid\t1\t2\t-59\t-70\t1.0\taa:bb:cc:dd:ee:ff\t2000\n"
             "3000\tTYPE_WAYPOINT\t3.0\t2.0\n"
             "3000\tTYPE_WAYPOINT\t5.0\t2.0\n"  // same stamp: merged (mean)
             "2500\tTYPE_WIFI\tnet-a\taa:bb:cc:00:00:01\t-55\t2412\t2500\n");
  const io::IlcPath p = io::read_ilc_path((d / "walk.txt").string());
  ASSERT_EQ(p.waypoints.size(), 2u);
  EXPECT_DOUBLE_EQ(p.waypoints[0].stamp, 1.0);
  EXPECT_DOUBLE_EQ(p.waypoints[1].T_map_robot.translation().x(), 4.0);
  ASSERT_EQ(p.scans.size(), 2u);
  EXPECT_DOUBLE_EQ(p.scans[0].stamp, 2.0);
  ASSERT_EQ(p.scans[0].readings.size(), 2u);
  EXPECT_EQ(p.scans[0].readings[0].ssid, "net-a");
  EXPECT_EQ(p.scans[0].readings[0].channel, 1);
  EXPECT_EQ(p.scans[0].readings[1].ssid, "");
  EXPECT_EQ(p.scans[0].readings[1].channel, 36);
  EXPECT_EQ(p.stale_dropped, 1u);
  EXPECT_DOUBLE_EQ(p.scans[1].stamp, 2.5);
  EXPECT_EQ(io::read_ilc_path((d / "walk.txt").string(), -1).scans[0].readings.size(), 3u);
  EXPECT_TRUE(p.ble.empty());  // Bluetooth records are read on request only
  const io::IlcPath b = io::read_ilc_path((d / "walk.txt").string(), 2.0, true);
  ASSERT_EQ(b.ble.size(), 1u);  // the TYPE_BEACON line: MAC field 9, RSSI field 7
  EXPECT_DOUBLE_EQ(b.ble[0].stamp, 2.0);
  EXPECT_EQ(b.ble[0].mac, 0xaabbccddeeffULL);
  EXPECT_EQ(b.ble[0].rssi_dbm, -70);
  EXPECT_EQ(b.scans.size(), p.scans.size());
  write_text(d / "blue.txt",
             "500\tTYPE_WAYPOINT\t0\t0\n1000\tTYPE_BLUE\tw46\t02:00:00:00:00:0a\t-88\n900\tTYPE_BLUE\t\t02:00:00:00:00:"
             "0b\t-91\n");
  const io::IlcPath blue = io::read_ilc_path((d / "blue.txt").string(), 2.0, true);
  ASSERT_EQ(blue.ble.size(), 2u);  // sorted by time
  EXPECT_EQ(blue.ble[0].mac, 0x02000000000bULL);
  EXPECT_EQ(blue.ble[1].name, "w46");
  EXPECT_EQ(blue.ble[1].rssi_dbm, -88);
  write_text(d / "badble.txt", "500\tTYPE_WAYPOINT\t0\t0\n1000\tTYPE_BLUE\tw46\t02:00:00:00:00:0a\t5\n");
  EXPECT_NE(
      error_of([&] { io::read_ilc_path((d / "badble.txt").string(), 2.0, true); }).find("badble.txt:2: field 'rssi'"),
      std::string::npos);
  EXPECT_NO_THROW(io::read_ilc_path((d / "badble.txt").string(), 2.0, false));
  write_text(d / "bad.txt", "1000\tTYPE_WIFI\tnet\tnot-a-mac\t-50\t2412\t1000\n");
  EXPECT_NE(error_of([&] { io::read_ilc_path((d / "bad.txt").string()); }).find("bad.txt:1: field 'bssid'"),
            std::string::npos);
}

TEST(Ilc, RealWalkMatchesAnIndependentCount) {
  const fs::path dir = kShared + "/data/wifi-ilc-site2-f8/paths";
  if (!fs::exists(dir)) GTEST_SKIP() << "shared data not present: " << dir << " (set RADIOMAP_SHARED_DIR)";
  const std::string f = (dir / "5dd4da9cd48f840006f144e0.txt").string();
  // Reference: a direct count over the raw lines (unique waypoint stamps, unique non-stale scan stamps).
  std::set<std::string> wp, scans;
  for (const auto& line : io::read_lines(f)) {
    const auto t = io::split_char(line, '\t');
    if (t.size() > 1 && t[1] == "TYPE_WAYPOINT") wp.insert(t[0]);
    if (t.size() > 6 && t[1] == "TYPE_WIFI") scans.insert(t[0]);
  }
  const io::IlcPath all = io::read_ilc_path(f, -1);
  EXPECT_EQ(all.waypoints.size(), wp.size());
  EXPECT_EQ(all.scans.size(), scans.size());
  EXPECT_EQ(all.stale_dropped, 0u);
  EXPECT_NO_THROW(check_trajectory(all.waypoints, f));
  const io::IlcPath fresh = io::read_ilc_path(f, 2.0);
  EXPECT_GT(fresh.stale_dropped, 0u);
  EXPECT_DOUBLE_EQ(all.waypoints.front().T_map_robot.translation().x(), 66.59882);
}

// ---- WiGLE CSV ---------------------------------------------------------------------------------------------------

TEST(Wigle, AppExportConvention) {
  const fs::path d = tmpdir("wigle");
  // As the WiGLE Android app writes it: pre-header, header, WIFI / BT / GSM rows, RFC 4180 quoting.
  write_text(d / "WigleWifi_20191120.csv",
             "WigleWifi-1.4,appRelease=2.53,model=Pixel 3,release=10,device=blueline,display=QP1A,board=blueline,"
             "brand=google\n"
             "MAC,SSID,AuthMode,FirstSeen,Channel,RSSI,CurrentLatitude,CurrentLongitude,AltitudeMeters,"
             "AccuracyMeters,Type\n"
             "f8:1a:67:12:34:56,home-net,[WPA2-PSK-CCMP][ESS],2019-11-20 05:59:01,6,-61,30.27,120.16,12.5,4.0,WIFI\n"
             "F8:1A:67:12:34:57,\"cafe, \"\"free\"\"\",[ESS],2019-11-20 05:59:01,11,-77,30.27,120.16,12.5,4.0,WIFI\n"
             "00:11:22:33:44:55,headset,Misc [LE],2019-11-20 05:59:01,0,-80,30.27,120.16,12.5,4.0,BLE\n"
             "310260_12345_678,T-Mobile,GSM;us,2019-11-20 05:59:02,0,-95,30.27,120.16,12.5,4.0,GSM\n"
             "f8:1a:67:12:34:56,home-net,[WPA2-PSK-CCMP][ESS],2019-11-20 05:59:03,6,-58,30.27,120.16,12.5,4.0,WIFI\n");
  const auto scans = io::read_wigle_csv((d / "WigleWifi_20191120.csv").string());
  ASSERT_EQ(scans.size(), 2u);
  EXPECT_DOUBLE_EQ(scans[0].stamp, 1574229541.0);  // 2019-11-20 05:59:01 UTC
  ASSERT_EQ(scans[0].readings.size(), 2u);
  EXPECT_EQ(scans[0].readings[1].ssid, "cafe, \"free\"");
  EXPECT_EQ(scans[0].readings[1].mac, 0xf81a67123457ULL);
  EXPECT_EQ(scans[0].readings[1].channel, 11);
  EXPECT_EQ(scans[1].readings[0].rssi_dbm, -58);
  // Round trip through our writer.
  const auto rows = io::read_wigle_rows((d / "WigleWifi_20191120.csv").string());
  std::vector<io::WigleRow> wifi;
  for (const auto& r : rows)
    if (r.type == "WIFI") wifi.push_back(r);
  io::write_wigle_csv((d / "back.csv").string(), wifi);
  const auto back = io::read_wigle_rows((d / "back.csv").string());
  ASSERT_EQ(back.size(), wifi.size());
  for (std::size_t i = 0; i < back.size(); ++i) {
    EXPECT_EQ(back[i].reading.mac, wifi[i].reading.mac);
    EXPECT_EQ(back[i].reading.ssid, wifi[i].reading.ssid);
    EXPECT_EQ(back[i].reading.rssi_dbm, wifi[i].reading.rssi_dbm);
    EXPECT_EQ(back[i].auth_mode, wifi[i].auth_mode);
    EXPECT_DOUBLE_EQ(back[i].first_seen_unix, wifi[i].first_seen_unix);
    EXPECT_NEAR(back[i].latitude_deg, wifi[i].latitude_deg, 1e-9);
  }
  write_text(d / "bad.csv",
             "WigleWifi-1.4,appRelease=1\nMAC,SSID,AuthMode,FirstSeen,Channel,RSSI,Type\n"
             "f8:1a:67:12:34:56,x,[ESS],2019-13-20 05:59:01,6,-61,WIFI\n");
  EXPECT_NE(error_of([&] { io::read_wigle_csv((d / "bad.csv").string()); }).find("bad.csv:3: field 'FirstSeen'"),
            std::string::npos);
  write_text(d / "bad.csv", "MAC,SSID\n");
  EXPECT_NE(error_of([&] { io::read_wigle_csv((d / "bad.csv").string()); }).find("WigleWifi-"), std::string::npos);
}

// ---- PCD / PLY ---------------------------------------------------------------------------------------------------

TEST(Cloud, AsciiPcdInPclConventionWithNaN) {
  const fs::path d = tmpdir("pcd");
  // PCL's own ASCII layout (what pcl_convert_pcd_ascii_binary writes), an organised 2x2 cloud with one NaN.
  write_text(d / "a.pcd",
             "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z intensity ring\n"
             "SIZE 4 4 4 4 2\nTYPE F F F F U\nCOUNT 1 1 1 1 1\nWIDTH 2\nHEIGHT 2\nVIEWPOINT 0 0 0 1 0 0 0\n"
             "POINTS 4\nDATA ascii\n1 2 3 10 0\nnan nan nan 0 1\n-1.5 0.25 4 20 2\n7 8 9 30 3\n");
  io::CloudReadStats stats;
  const LidarScan s = io::read_pcd((d / "a.pcd").string(), {}, &stats);
  ASSERT_EQ(s.points.size(), 3u);
  EXPECT_EQ(stats.points_in_file, 4u);
  EXPECT_EQ(stats.dropped_nonfinite, 1u);
  EXPECT_EQ(s.points[1], Eigen::Vector3f(-1.5f, 0.25f, 4.0f));
  EXPECT_FLOAT_EQ(s.intensity[2], 30.0f);
  EXPECT_EQ(s.ring[1], 2);
  // Round trip through our binary writer.
  io::write_pcd_binary((d / "b.pcd").string(), s);
  const LidarScan b = io::read_pcd((d / "b.pcd").string());
  EXPECT_EQ(b.points, s.points);
  EXPECT_EQ(b.intensity, s.intensity);
  EXPECT_EQ(b.ring, s.ring);
}

TEST(Cloud, TruncatedEmptyAndMalformed) {
  const fs::path d = tmpdir("pcdbad");
  LidarScan s;
  for (int i = 0; i < 100; ++i) s.points.emplace_back(i, 2 * i, 3 * i);
  io::write_pcd_binary((d / "full.pcd").string(), s);
  const std::string bytes = io::read_file((d / "full.pcd").string());
  // PCL pads binary PCDs to a page multiple: cut inside the data, not the padding.
  write_text(d / "cut.pcd", bytes.substr(0, bytes.find("DATA binary\n") + 12 + 600));
  EXPECT_NE(error_of([&] { io::read_pcd((d / "cut.pcd").string()); }).find("truncated"), std::string::npos);
  io::write_pcd_binary((d / "empty.pcd").string(), LidarScan{});
  EXPECT_NE(error_of([&] { io::read_pcd((d / "empty.pcd").string()); }).find("empty scan"), std::string::npos);
  io::CloudReadOptions allow;
  allow.allow_empty = true;
  EXPECT_TRUE(io::read_pcd((d / "empty.pcd").string(), allow).points.empty());
  write_text(d / "junk.pcd", "hello\n");
  EXPECT_NE(error_of([&] { io::read_pcd((d / "junk.pcd").string()); }).find("junk.pcd"), std::string::npos);
  write_text(d / "scan.xyz", "1 2 3\n");
  EXPECT_NE(error_of([&] { io::read_scan((d / "scan.xyz").string()); }).find("unknown scan file extension"),
            std::string::npos);
}

TEST(Cloud, AsciiPlyAndOurBinaryPly) {
  const fs::path d = tmpdir("ply");
  write_text(d / "a.ply",
             "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
             "property float intensity\nend_header\n0 0 0 1\n1.5 -2 3 2\n4 5 6 3\n");
  const LidarScan s = io::read_ply((d / "a.ply").string());
  ASSERT_EQ(s.points.size(), 3u);
  EXPECT_EQ(s.points[1], Eigen::Vector3f(1.5f, -2.0f, 3.0f));
  EXPECT_FLOAT_EQ(s.intensity[2], 3.0f);
  io::write_ply_binary((d / "b.ply").string(), s.points);
  EXPECT_EQ(io::read_ply((d / "b.ply").string()).points, s.points);
}

TEST(Cloud, PeerToolPcd2PlyOpensOurPcd) {
  if (!fs::exists("/usr/bin/pcl_pcd2ply")) GTEST_SKIP() << "pcl-tools not installed";
  const fs::path d = tmpdir("peer");
  LidarScan s;
  for (int i = 0; i < 50; ++i) {
    s.points.emplace_back(0.1f * i, -0.2f * i, 1.0f + i);
    s.intensity.push_back(static_cast<float>(i));
    s.ring.push_back(static_cast<std::uint16_t>(i % 16));
  }
  io::write_pcd_binary((d / "s.pcd").string(), s);
  const std::string cmd = "/usr/bin/pcl_pcd2ply " + (d / "s.pcd").string() + " " + (d / "s.ply").string() + " > " +
                          (d / "log.txt").string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << io::read_file((d / "log.txt").string());
  const LidarScan back = io::read_ply((d / "s.ply").string());
  EXPECT_EQ(back.points, s.points);
  EXPECT_EQ(back.intensity, s.intensity);
}

// ---- Scan directories --------------------------------------------------------------------------------------------

TEST(ScanDir, TimesFileKittiLayoutAndNames) {
  const fs::path d = tmpdir("scandir");
  fs::create_directories(d / "a");
  for (const char* n : {"000001.pcd", "000000.pcd", "notes.txt"}) write_text(d / "a" / n, "x");
  write_text(d / "a" / "times.txt", "0.5\n1.5\n");
  auto dir = io::list_scans((d / "a").string());
  ASSERT_EQ(dir.files.size(), 2u);
  EXPECT_EQ(fs::path(dir.files[0].path).filename(), "000000.pcd");
  EXPECT_DOUBLE_EQ(dir.files[1].stamp, 1.5);
  // KITTI layout: seq/velodyne/*.bin + seq/times.txt.
  fs::create_directories(d / "seq" / "velodyne");
  write_text(d / "seq" / "velodyne" / "000000.bin", "");
  write_text(d / "seq" / "times.txt", "3.25\n");
  dir = io::list_scans((d / "seq" / "velodyne").string());
  EXPECT_DOUBLE_EQ(dir.files[0].stamp, 3.25);
  // File names: nanoseconds and seconds.
  fs::create_directories(d / "ns");
  write_text(d / "ns" / "1574229541461000000.pcd", "x");
  write_text(d / "ns" / "1574229541561000000.pcd", "x");
  dir = io::list_scans((d / "ns").string());
  EXPECT_NEAR(dir.files[1].stamp, 1574229541.561, 1e-6);
  EXPECT_EQ(dir.times_source, "file names");
  write_text(d / "a" / "times.txt", "0.5\n");
  EXPECT_NE(error_of([&] { io::list_scans((d / "a").string()); }).find("1 stamps but 2 scan files"), std::string::npos);
}
