// `radiomap import bag` on bags this test writes itself through rosbag_storage (the API rosbag record uses):
// Velodyne and Ouster cloud layouts, both byte orders, Odometry and PoseStamped trajectories, ESP32 lines on a
// std_msgs/String topic, uncompressed / bz2 / lz4 chunks. What comes out is compared with what the test put in;
// bad bags must exit 3 naming bag, topic and message, and leave nothing behind.
#include <geometry_msgs/PoseStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/String.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <regex>
#include <sstream>

#include "common/test_util.hpp"
#include "radiomap/angles.hpp"
#include "radiomap/io/cloud.hpp"
#include "radiomap/io/esp32_log.hpp"
#include "radiomap/io/text.hpp"
#include "radiomap/io/tum.hpp"
#include "radiomap/lidar_model.hpp"
#include "radiomap/rosbag/bag_damage.hpp"

namespace fs = std::filesystem;
using namespace radiomap;

namespace {

const std::string kExe = RADIOMAP_EXE;
constexpr double kDeg = radiomap::kPi / 180.0;

const fs::path& root() { return test_util::suite_dir("bag_import"); }

test_util::CmdResult run(const std::string& args) {
  return test_util::run_logged(kExe + " " + args, root() / "cmd.log");
}

// ---- What the test puts into its bags -------------------------------------------------------------------------

/// The robot's known motion: a gentle arc.
Eigen::Isometry3d pose_at(double t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.2 * (t - 100.0), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(1.5 * (t - 100.0), 0.1 * (t - 100.0) * (t - 100.0), 0.6);
  return T;
}

struct Pt {
  float x, y, z, intensity;
  std::uint16_t ring;  ///< as the driver numbers it
};

/// One sweep of `model`'s rings, 24 columns, ring numbering up (Velodyne) or down (Ouster); cloud k differs.
std::vector<Pt> sweep(const LidarModel& m, int k, bool ring_down) {
  std::vector<Pt> pts;
  for (int c = 0; c < 24; ++c)
    for (int r = 0; r < m.rings; ++r) {
      const double el = m.ring_elevation_deg(r) * kDeg, az = (15.0 * c + 0.5 * k) * kDeg;
      const double range = 4.0 + 0.25 * c + 0.01 * r + 0.1 * k;
      Pt p;
      p.x = static_cast<float>(range * std::cos(el) * std::cos(az));
      p.y = static_cast<float>(range * std::cos(el) * std::sin(az));
      p.z = static_cast<float>(range * std::sin(el));
      p.intensity = static_cast<float>(r * 3 + c);
      p.ring = static_cast<std::uint16_t>(ring_down ? m.rings - 1 - r : r);
      pts.push_back(p);
    }
  return pts;
}

sensor_msgs::PointField field(const char* n, std::uint32_t off, std::uint8_t type) {
  sensor_msgs::PointField f;
  f.name = n;
  f.offset = off;
  f.datatype = type;
  f.count = 1;
  return f;
}

template <typename T>
void put(std::vector<std::uint8_t>& b, std::size_t at, T v, bool be) {
  std::uint8_t raw[sizeof(T)];
  std::memcpy(raw, &v, sizeof(T));
  for (std::size_t i = 0; i < sizeof(T); ++i) b[at + i] = be ? raw[sizeof(T) - 1 - i] : raw[i];
}

/// velodyne_pointcloud's XYZIRT: x y z intensity float32, ring uint16, time float32; 22 bytes.
sensor_msgs::PointCloud2 velodyne_cloud(const std::vector<Pt>& pts, double stamp, bool be, bool with_z = true) {
  sensor_msgs::PointCloud2 c;
  c.header.stamp = ros::Time(stamp);
  c.header.frame_id = "velodyne";
  using PF = sensor_msgs::PointField;
  c.fields = {field("x", 0, PF::FLOAT32),          field("y", 4, PF::FLOAT32),    field("z", 8, PF::FLOAT32),
              field("intensity", 12, PF::FLOAT32), field("ring", 16, PF::UINT16), field("time", 18, PF::FLOAT32)};
  if (!with_z) c.fields.erase(c.fields.begin() + 2);
  c.height = 1;
  c.width = static_cast<std::uint32_t>(pts.size());
  c.point_step = 22;
  c.row_step = 22 * c.width;
  c.is_bigendian = be;
  c.is_dense = true;
  c.data.assign(c.row_step, 0);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const std::size_t o = i * 22;
    put(c.data, o, pts[i].x, be);
    put(c.data, o + 4, pts[i].y, be);
    put(c.data, o + 8, pts[i].z, be);
    put(c.data, o + 12, pts[i].intensity, be);
    put(c.data, o + 16, pts[i].ring, be);
    put(c.data, o + 18, static_cast<float>(i) * 1e-5f, be);
  }
  return c;
}

/// Ouster's organised PointOS cloud: rows = beams (row 0 = top beam = ring 0), 48-byte points, ring uint8, t uint32
/// ns; beams without a return are all-zero points. `pts` is in sweep() order (column-major, ring numbering down).
sensor_msgs::PointCloud2 ouster_cloud(const std::vector<Pt>& pts, int rings, double stamp,
                                      std::vector<Eigen::Vector3f>& kept, std::vector<std::uint16_t>& kept_ring) {
  sensor_msgs::PointCloud2 c;
  c.header.stamp = ros::Time(stamp);
  c.header.frame_id = "os_sensor";
  using PF = sensor_msgs::PointField;
  c.fields = {
      field("x", 0, PF::FLOAT32),          field("y", 4, PF::FLOAT32),       field("z", 8, PF::FLOAT32),
      field("intensity", 16, PF::FLOAT32), field("t", 20, PF::UINT32),       field("reflectivity", 24, PF::UINT16),
      field("ring", 26, PF::UINT8),        field("ambient", 28, PF::UINT16), field("range", 32, PF::UINT32)};
  const int cols = static_cast<int>(pts.size()) / rings;
  c.height = static_cast<std::uint32_t>(rings);
  c.width = static_cast<std::uint32_t>(cols);
  c.point_step = 48;
  c.row_step = 48 * c.width;
  c.is_bigendian = false;
  c.is_dense = false;
  c.data.assign(static_cast<std::size_t>(c.row_step) * c.height, 0);
  kept.clear();
  kept_ring.clear();
  for (int row = 0; row < rings; ++row)
    for (int col = 0; col < cols; ++col) {
      const Pt& p = pts[static_cast<std::size_t>(col * rings + (rings - 1 - row))];  // sweep(): r up, ring down
      const std::size_t o = static_cast<std::size_t>(row) * c.row_step + static_cast<std::size_t>(col) * 48;
      c.data[o + 26] = static_cast<std::uint8_t>(row);
      put(c.data, o + 20, static_cast<std::uint32_t>(col * 97656), false);
      if ((row * 7 + col) % 11 == 0) continue;  // no return: zeros
      put(c.data, o, p.x, false);
      put(c.data, o + 4, p.y, false);
      put(c.data, o + 8, p.z, false);
      put(c.data, o + 16, p.intensity, false);
      kept.emplace_back(p.x, p.y, p.z);
      kept_ring.push_back(static_cast<std::uint16_t>(rings - 1 - row));  // radiomap: 0 = lowest
    }
  return c;
}

void set_pose(geometry_msgs::Pose& p, const Eigen::Isometry3d& T) {
  const Eigen::Quaterniond q(T.rotation());
  p.position.x = T.translation().x();
  p.position.y = T.translation().y();
  p.position.z = T.translation().z();
  p.orientation.x = q.x();
  p.orientation.y = q.y();
  p.orientation.z = q.z();
  p.orientation.w = q.w();
}

/// The Wi-Fi messages: scan s has 3 records at 100.2 + 1.1 s + 0.1 j.
std::string wifi_message(int s) {
  std::string m;
  for (int j = 0; j < 3; ++j) {
    char line[128];
    std::snprintf(line, sizeof line, "%.6f,%d,02:4c:54:00:00:%02d,%d,%d,\"net-%d\"", 100.2 + 1.1 * s + 0.1 * j, s,
                  s * 3 + j + 1, -40 - 5 * j - s, 1 + 5 * j, j);
    m += std::string(j ? "\n" : "") + line;
  }
  return m;
}

struct BagSpec {
  ::rosbag::compression::CompressionType compression = ::rosbag::compression::Uncompressed;
  bool ouster = false;      ///< Ouster organised clouds + PoseStamped trajectory, else Velodyne + Odometry
  bool big_endian = false;  ///< Velodyne clouds big-endian
  int clouds = 5;
  int no_z_at = -1;             ///< this cloud lacks its z field
  int odom_backwards_at = -1;   ///< this odometry message is stamped before the previous one
  int cloud_backwards_at = -1;  ///< this cloud's stamp repeats the previous one
  int bad_wifi_at = -1;         ///< this Wi-Fi message has a malformed line
  bool second_cloud_topic = false;
  bool ground_truth = false;
};

struct Written {
  std::vector<std::vector<Eigen::Vector3f>> points;
  std::vector<std::vector<std::uint16_t>> rings;  ///< radiomap numbering
  std::vector<std::vector<float>> intensity;
  std::vector<double> cloud_stamps;
  Trajectory poses;
};

Written write_bag(const fs::path& path, const BagSpec& spec) {
  Written w;
  const LidarModel model = spec.ouster ? LidarModel::os1_32() : LidarModel::vlp16_hires();
  ::rosbag::Bag bag;
  bag.open(path.string(), ::rosbag::bagmode::Write);
  bag.setCompression(spec.compression);
  bag.setChunkThreshold(64 * 1024);  // several chunks
  for (int i = 0; i <= 60; ++i) {    // 20 Hz odometry over 3 s
    double t = 100.0 + 0.05 * i;
    if (i == spec.odom_backwards_at) t -= 0.075;
    const Eigen::Isometry3d T = pose_at(t);
    if (spec.ouster) {
      geometry_msgs::PoseStamped p;
      p.header.stamp = ros::Time(t);
      p.header.frame_id = "map";
      set_pose(p.pose, T);
      bag.write("/dlo/pose", ros::Time(100.0 + 0.05 * i), p);
    } else {
      nav_msgs::Odometry o;
      o.header.stamp = ros::Time(t);
      o.header.frame_id = "odom";
      o.child_frame_id = "base_link";
      set_pose(o.pose.pose, T);
      bag.write("/dlo/odom", ros::Time(100.0 + 0.05 * i), o);
    }
    if (spec.ground_truth) {
      geometry_msgs::PoseStamped g;
      g.header.stamp = ros::Time(t);
      g.header.frame_id = "map";
      Eigen::Isometry3d Tg = T;
      Tg.translation().y() += 0.5;
      set_pose(g.pose, Tg);
      bag.write("/truth", ros::Time(100.0 + 0.05 * i), g);
    }
    w.poses.push_back({ros::Time(t).toSec(), T});
  }
  for (int k = 0; k < spec.clouds; ++k) {
    double t = 100.1 + 0.5 * k;
    if (k == spec.cloud_backwards_at) t = w.cloud_stamps.back();
    const auto pts = sweep(model, k, spec.ouster);
    sensor_msgs::PointCloud2 c;
    std::vector<Eigen::Vector3f> kept;
    std::vector<std::uint16_t> kept_ring;
    std::vector<float> kept_int;
    if (spec.ouster) {
      c = ouster_cloud(pts, model.rings, t, kept, kept_ring);
      // intensity in the same order as kept: recompute from the cloud
      for (std::uint32_t row = 0; row < c.height; ++row)
        for (std::uint32_t col = 0; col < c.width; ++col) {
          const std::size_t o = row * c.row_step + col * 48;
          float x, y, z, in;
          std::memcpy(&x, &c.data[o], 4);
          std::memcpy(&y, &c.data[o + 4], 4);
          std::memcpy(&z, &c.data[o + 8], 4);
          std::memcpy(&in, &c.data[o + 16], 4);
          if (x != 0 || y != 0 || z != 0) kept_int.push_back(in);
        }
    } else {
      c = velodyne_cloud(pts, t, spec.big_endian, k != spec.no_z_at);
      for (const auto& p : pts) {
        kept.emplace_back(p.x, p.y, p.z);
        kept_ring.push_back(p.ring);
        kept_int.push_back(p.intensity);
      }
    }
    bag.write(spec.ouster ? "/os_cloud_node/points" : "/velodyne_points", ros::Time(100.1 + 0.5 * k), c);
    if (spec.second_cloud_topic) bag.write("/other_points", ros::Time(100.1 + 0.5 * k), c);
    w.points.push_back(kept);
    w.rings.push_back(kept_ring);
    w.intensity.push_back(kept_int);
    w.cloud_stamps.push_back(ros::Time(t).toSec());
  }
  for (int s = 0; s < 2; ++s) {
    std_msgs::String m;
    m.data = wifi_message(s);
    if (s == spec.bad_wifi_at) m.data += "\n101.9,1,not-a-mac,-50,3,\"x\"";
    bag.write("/esp32/wifi", ros::Time(100.5 + 1.1 * s), m);
  }
  bag.close();
  return w;
}

/// Checks a run directory against what was written.
void expect_run_equals(const fs::path& run, const Written& w, const std::string& model_name) {
  const auto lines = io::read_lines((run / "lidar" / "times.txt").string());
  ASSERT_EQ(lines.size(), w.points.size());
  for (std::size_t k = 0; k < w.points.size(); ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "%06zu.pcd", k);
    const LidarScan s = io::read_pcd((run / "lidar" / name).string());
    ASSERT_EQ(s.points.size(), w.points[k].size()) << name;
    for (std::size_t i = 0; i < s.points.size(); ++i) {
      ASSERT_EQ(s.points[i], w.points[k][i]) << name << " point " << i;
      ASSERT_EQ(s.ring[i], w.rings[k][i]) << name << " point " << i;
      ASSERT_EQ(s.intensity[i], w.intensity[k][i]) << name << " point " << i;
    }
    EXPECT_NEAR(std::stod(lines[k]), w.cloud_stamps[k], 1e-9);
  }
  const Trajectory t = io::read_tum((run / "trajectory_estimate.tum").string());
  ASSERT_EQ(t.size(), w.poses.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_NEAR(t[i].stamp, w.poses[i].stamp, 1e-9);
    EXPECT_LT((t[i].T_map_robot.translation() - w.poses[i].T_map_robot.translation()).norm(), 2e-6);
    EXPECT_LT((t[i].T_map_robot.linear() - w.poses[i].T_map_robot.linear()).norm(), 1e-7);
  }
  const auto scans = io::read_esp32_log((run / "wifi.log").string());
  ASSERT_EQ(scans.size(), 2u);
  for (int s = 0; s < 2; ++s) {
    ASSERT_EQ(scans[static_cast<std::size_t>(s)].readings.size(), 3u);
    EXPECT_NEAR(scans[static_cast<std::size_t>(s)].stamp, 100.3 + 1.1 * s, 1e-6);
    EXPECT_EQ(scans[static_cast<std::size_t>(s)].readings[2].rssi_dbm, -50 - s);
    EXPECT_EQ(scans[static_cast<std::size_t>(s)].readings[1].ssid, "net-1");
  }
  const auto j = nlohmann::json::parse(io::read_file((run / "run.json").string()));
  EXPECT_EQ(j["lidar_model"], model_name);
  EXPECT_EQ(j["frames"], w.points.size());
}

bool nothing_left(const fs::path& out) {
  if (fs::exists(out)) return false;
  for (const auto& e : fs::directory_iterator(out.parent_path()))
    if (e.path().filename().string().rfind("." + out.filename().string() + ".tmp", 0) == 0) return false;
  return true;
}

}  // namespace

TEST(BagImport, VelodyneOdometryUncompressedReadsBackEqual) {
  const fs::path bag = root() / "velodyne.bag";
  const Written w = write_bag(bag, {});
  const fs::path out = root() / "velodyne_run";
  const auto r = run("import bag " + bag.string() + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  expect_run_equals(out, w, "vlp16-hires");  // recognised: 16 rings over -10..+10 deg
  const auto j = nlohmann::json::parse(io::read_file((out / "run.json").string()));
  EXPECT_EQ(j["topics"]["odometry"]["topic"], "/dlo/odom");
  EXPECT_EQ(j["frames_named"]["map"], "odom");
  EXPECT_EQ(j["frames_named"]["robot"], "base_link");
  EXPECT_EQ(j["point_time_field"], "time");
  EXPECT_EQ(j["ring_order"], "up");
  EXPECT_FALSE(fs::exists(out / "trajectory_gt.tum"));
  // The topics are listed by --list.
  const auto l = run("import bag " + bag.string() + " --list");
  EXPECT_NE(l.out.find("/velodyne_points"), std::string::npos);
  EXPECT_NE(l.out.find("sensor_msgs/PointCloud2"), std::string::npos);
  // Same bag, same bytes.
  const fs::path again = root() / "again" / "velodyne_run";
  ASSERT_EQ(run("import bag " + bag.string() + " --out " + again.string()).code, 0);
  for (const char* f : {"trajectory_estimate.tum", "wifi.log", "lidar/times.txt", "lidar/000003.pcd", "run.json"})
    EXPECT_EQ(io::read_file((out / f).string()), io::read_file((again / f).string())) << f;
}

TEST(BagImport, BigEndianBz2AndLz4ChunksGiveTheSameRun) {
  const fs::path plain = root() / "plain.bag";
  const Written w = write_bag(plain, {});
  const fs::path plain_run = root() / "plain_run";
  ASSERT_EQ(run("import bag " + plain.string() + " --out " + plain_run.string()).code, 0);
  BagSpec bz2;
  bz2.compression = ::rosbag::compression::BZ2;
  BagSpec lz4;
  lz4.compression = ::rosbag::compression::LZ4;
  lz4.big_endian = true;
  for (const auto& [name, spec] : {std::pair<std::string, BagSpec>{"bz2", bz2}, {"lz4_be", lz4}}) {
    const fs::path bag = root() / (name + ".bag");
    const Written w2 = write_bag(bag, spec);
    EXPECT_LT(fs::file_size(bag), fs::file_size(plain)) << name << ": not compressed?";
    const fs::path out = root() / (name + "_run");
    const auto r = run("import bag " + bag.string() + " --out " + out.string());
    ASSERT_EQ(r.code, 0) << name << ": " << r.out;
    expect_run_equals(out, w2, "vlp16-hires");
    for (const char* f :
         {"trajectory_estimate.tum", "wifi.log", "lidar/times.txt", "lidar/000000.pcd", "lidar/000004.pcd"})
      EXPECT_EQ(io::read_file((out / f).string()), io::read_file((plain_run / f).string())) << name << " " << f;
  }
  (void)w;
}

TEST(BagImport, OusterOrganisedPoseStampedLz4) {
  const fs::path bag = root() / "ouster.bag";
  BagSpec spec;
  spec.ouster = true;
  spec.compression = ::rosbag::compression::LZ4;
  const Written w = write_bag(bag, spec);
  const fs::path out = root() / "ouster_run";
  const auto r = run("import bag " + bag.string() + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  // Recognised from 32 rings over -22.5..+22.5, renumbered from Ouster's top-first rings; zero points dropped.
  expect_run_equals(out, w, "os1-32");
  const auto j = nlohmann::json::parse(io::read_file((out / "run.json").string()));
  EXPECT_EQ(j["topics"]["odometry"]["type"], "geometry_msgs/PoseStamped");
  EXPECT_EQ(j["point_time_field"], "t");
  EXPECT_NE(j["ring_order"].get<std::string>().find("down"), std::string::npos);
  EXPECT_GT(j["points_dropped_invalid"].get<int>(), 0);
  // --ring-order up contradicts the data: rings are then taken as numbered, and the model is not recognised.
  const auto bad = run("import bag " + bag.string() + " --out " + (root() / "ouster_up").string() + " --ring-order up");
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_NE(bad.out.find("no known LiDAR"), std::string::npos) << bad.out;
}

TEST(BagImport, GroundTruthTopicGivesTheFilesEvalNeeds) {
  const fs::path bag = root() / "gt.bag";
  BagSpec spec;
  spec.ground_truth = true;
  write_bag(bag, spec);
  const fs::path out = root() / "gt_run";
  const auto r = run("import bag " + bag.string() + " --out " + out.string() + " --gt-topic /truth");
  ASSERT_EQ(r.code, 0) << r.out;
  const Trajectory gt = io::read_tum((out / "trajectory_gt.tum").string());
  ASSERT_EQ(gt.size(), 61u);
  EXPECT_NEAR(gt[10].T_map_robot.translation().y(), pose_at(100.5).translation().y() + 0.5, 1e-6);
  const Trajectory wgt = io::read_tum((out / "wifi_gt.tum").string());
  ASSERT_EQ(wgt.size(), 2u);
  EXPECT_NEAR(wgt[1].stamp, 101.4, 1e-6);
  EXPECT_NEAR(wgt[1].T_map_robot.translation().x(), 1.5 * 1.4, 1e-5);  // interpolated on the truth
}

TEST(BagImport, GivenModelAndItsRingCheck) {
  const fs::path bag = root() / "given.bag";
  const Written w = write_bag(bag, {});
  // A model with fewer rings than the clouds use is refused, naming the first cloud with a ring beyond it.
  const fs::path out = root() / "given_run";
  const auto r = run("import bag " + bag.string() + " --out " + out.string() + " --lidar-model planar-360");
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("topic '/velodyne_points' message 0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("ring"), std::string::npos) << r.out;
  EXPECT_TRUE(nothing_left(out));
  // The right one is taken as given (and the stride keeps every 2nd cloud: files named by message index).
  const auto ok =
      run("import bag " + bag.string() + " --out " + out.string() + " --lidar-model vlp16-hires --lidar-stride 2");
  ASSERT_EQ(ok.code, 0) << ok.out;
  EXPECT_TRUE(fs::exists(out / "lidar" / "000002.pcd"));
  EXPECT_FALSE(fs::exists(out / "lidar" / "000001.pcd"));
  EXPECT_EQ(io::read_pcd((out / "lidar" / "000004.pcd").string()).points, w.points[4]);
  const auto j = nlohmann::json::parse(io::read_file((out / "run.json").string()));
  EXPECT_EQ(j["lidar_model_source"], "option");
  // An existing run directory is refused without --force.
  EXPECT_EQ(run("import bag " + bag.string() + " --out " + out.string()).code, 2);
}

TEST(BagImport, BadBagsExit3NamingBagTopicAndMessageAndLeaveNothing) {
  const fs::path good = root() / "good.bag";
  write_bag(good, {});
  struct Case {
    std::string name;
    BagSpec spec;
    std::string extra;
    std::vector<std::string> expect;
  };
  std::vector<Case> cases;
  {
    Case c{"no_z", {}, "", {"topic '/velodyne_points' message 2", "no x, y and z"}};
    c.spec.no_z_at = 2;
    cases.push_back(c);
  }
  {
    Case c{"odom_backwards", {}, "", {"topic '/dlo/odom' message 7", "not after the previous"}};
    c.spec.odom_backwards_at = 7;
    cases.push_back(c);
  }
  {
    Case c{"cloud_backwards", {}, "", {"topic '/velodyne_points' message 3", "header.stamp"}};
    c.spec.cloud_backwards_at = 3;
    cases.push_back(c);
  }
  {
    Case c{"bad_wifi", {}, "", {"topic '/esp32/wifi' message 1", "mac"}};
    c.spec.bad_wifi_at = 1;
    cases.push_back(c);
  }
  cases.push_back(
      {"wrong_type", {}, "--cloud-topic /esp32/wifi", {"topic '/esp32/wifi' message 0", "std_msgs/String"}});
  cases.push_back({"missing_topic", {}, "--odom-topic /nope", {"no topic '/nope'", "/dlo/odom (nav_msgs/Odometry)"}});
  for (const auto& c : cases) {
    const fs::path bag = root() / (c.name + ".bag");
    write_bag(bag, c.spec);
    const fs::path out = root() / (c.name + "_run");
    const auto r = run("import bag " + bag.string() + " --out " + out.string() + " " + c.extra);
    EXPECT_EQ(r.code, 3) << c.name << ": " << r.out;
    EXPECT_NE(r.out.find(bag.string()), std::string::npos) << c.name << ": " << r.out;
    for (const auto& e : c.expect) EXPECT_NE(r.out.find(e), std::string::npos) << c.name << ": " << r.out;
    EXPECT_TRUE(nothing_left(out)) << c.name;
  }
  // A truncated bag (the recording's end cut off) and an unindexed one (index_pos = 0: rosbag record killed).
  const std::string bytes = io::read_file(good.string());
  const fs::path truncated = root() / "truncated.bag";
  std::ofstream(truncated, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size() * 6 / 10));
  std::string patched = bytes;
  const std::size_t k = patched.find("index_pos=");
  ASSERT_NE(k, std::string::npos);
  std::memset(&patched[k + 10], 0, 8);
  const fs::path unindexed = root() / "unindexed.bag";
  std::ofstream(unindexed, std::ios::binary).write(patched.data(), static_cast<std::streamsize>(patched.size()));
  // What each still holds, by what this test wrote: the unindexed bag all of it (61 odometry messages, 5
  // clouds, 2 Wi-Fi messages, in that order); the truncated one is checked against python3-rosbag's reindex
  // below (DamagedBagsNameTopicAndMessage).
  const std::vector<std::pair<fs::path, std::vector<std::string>>> damaged = {
      {truncated, {"truncated", "inside chunk", "topic '/velodyne_points' message"}},
      {unindexed,
       {"not indexed", "no index was written", "61 messages on '/dlo/odom' (nav_msgs/Odometry)",
        "5 messages on '/velodyne_points' (sensor_msgs/PointCloud2)", "2 messages on '/esp32/wifi'",
        "the last complete message is topic '/esp32/wifi' message 1"}}};
  for (const auto& [bag, expect] : damaged) {
    const fs::path out = root() / (bag.stem().string() + "_run");
    const auto r = run("import bag " + bag.string() + " --out " + out.string());
    EXPECT_EQ(r.code, 3) << r.out;
    EXPECT_NE(r.out.find(bag.string()), std::string::npos) << r.out;
    for (const auto& e : expect) EXPECT_NE(r.out.find(e), std::string::npos) << e << "\n" << r.out;
    EXPECT_TRUE(nothing_left(out));
  }
  // Several candidates: a usage error listing them, with the option to choose.
  BagSpec two;
  two.second_cloud_topic = true;
  const fs::path twobag = root() / "two.bag";
  write_bag(twobag, two);
  const auto r2 = run("import bag " + twobag.string() + " --out " + (root() / "two_run").string());
  EXPECT_EQ(r2.code, 2) << r2.out;
  EXPECT_NE(r2.out.find("/other_points"), std::string::npos) << r2.out;
  EXPECT_NE(r2.out.find("/velodyne_points"), std::string::npos) << r2.out;
  EXPECT_NE(r2.out.find("--cloud-topic"), std::string::npos) << r2.out;
  EXPECT_EQ(
      run("import bag " + twobag.string() + " --out " + (root() / "two_run").string() + " --cloud-topic /other_points")
          .code,
      0);
  // A failed --force import leaves the existing run directory as it was.
  const fs::path kept = root() / "kept_run";
  fs::create_directories(kept);
  std::ofstream(kept / "marker") << "old";
  EXPECT_EQ(run("import bag " + truncated.string() + " --out " + kept.string() + " --force").code, 3);
  EXPECT_EQ(io::read_file((kept / "marker").string()), "old");
}

namespace {

/// "N messages on 'TOPIC'" pairs of an error message.
std::map<std::string, std::size_t> readable_counts(const std::string& text) {
  std::map<std::string, std::size_t> counts;
  const std::regex re(R"((\d+) messages? on '([^']+)')");
  for (std::sregex_iterator it(text.begin(), text.end(), re), end; it != end; ++it)
    counts[(*it)[2]] = static_cast<std::size_t>(std::stoul((*it)[1]));
  return counts;
}

}  // namespace

// Bags cut short at several points, each compression: the error names the bag, the chunk the file ends in, the
// topic and index of the last complete message, and the messages still readable per topic, which must equal what
// python3-rosbag's reindex (Debian's peer implementation, run on a copy) recovers from the same file.
TEST(BagImport, DamagedBagsNameTopicAndMessageAsPythonRosbagReindexFindsThem) {
  if (std::system("/usr/bin/python3 -c 'import rosbag' > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "Debian's python3-rosbag is not installed (/usr/bin/python3 cannot import rosbag)";
  const fs::path script = root() / "reindex.py";
  std::ofstream(script) << R"(import sys, shutil, rosbag
shutil.copy(sys.argv[1], sys.argv[2])
b = rosbag.Bag(sys.argv[2], 'a', allow_unindexed=True)
try:
    for _ in b.reindex():
        pass
finally:
    b.close()
for t, v in sorted(rosbag.Bag(sys.argv[2]).get_type_and_topic_info().topics.items()):
    print(t, v.message_count)
)";
  const std::vector<std::pair<::rosbag::compression::CompressionType, std::string>> codecs = {
      {::rosbag::compression::Uncompressed, "none"},
      {::rosbag::compression::BZ2, "bz2"},
      {::rosbag::compression::LZ4, "lz4"}};
  for (const auto& [codec, name] : codecs) {
    BagSpec spec;
    spec.compression = codec;
    spec.clouds = 8;
    const fs::path whole = root() / ("whole_" + name + ".bag");
    write_bag(whole, spec);
    const std::string bytes = io::read_file(whole.string());
    int cuts_with_messages = 0;  // a cut early enough can leave nothing a reindex keeps; most must not
    for (const int percent : {35, 60, 85}) {
      const std::string tag = name + " cut at " + std::to_string(percent) + " %";
      const fs::path cut = root() / ("cut_" + name + "_" + std::to_string(percent) + ".bag");
      std::ofstream(cut, std::ios::binary)
          .write(bytes.data(), static_cast<std::streamsize>(bytes.size() * percent / 100));
      const fs::path out = root() / "cut_run";
      const auto r = run("import bag " + cut.string() + " --out " + out.string());
      EXPECT_EQ(r.code, 3) << tag << ": " << r.out;
      EXPECT_NE(r.out.find(cut.string()), std::string::npos) << tag << ": " << r.out;
      EXPECT_NE(r.out.find("truncated: the file ends ("), std::string::npos) << tag << ": " << r.out;
      EXPECT_NE(r.out.find("the last complete message is topic '"), std::string::npos) << tag << ": " << r.out;
      EXPECT_TRUE(nothing_left(out)) << tag;
      // The reference: python3-rosbag's reindex of a copy.
      const fs::path log = root() / "reindex.log";
      const std::string cmd = "/usr/bin/python3 " + script.string() + " " + cut.string() + " " +
                              (root() / "reindexed.bag").string() + " > " + log.string() + " 2>&1";
      ASSERT_EQ(std::system(cmd.c_str()), 0) << tag << ": " << io::read_file(log.string());
      std::map<std::string, std::size_t> expected;
      std::istringstream py(io::read_file(log.string()));
      for (std::string topic, n; py >> topic >> n;) expected[topic] = static_cast<std::size_t>(std::stoul(n));
      std::map<std::string, std::size_t> got = readable_counts(r.out);
      for (auto it = got.begin(); it != got.end();) it = it->second == 0 ? got.erase(it) : std::next(it);
      for (auto it = expected.begin(); it != expected.end();) it = it->second == 0 ? expected.erase(it) : std::next(it);
      if (!expected.empty()) ++cuts_with_messages;
      EXPECT_EQ(got, expected) << tag << ": " << r.out;
    }
    EXPECT_GE(cuts_with_messages, 2) << name;
  }
}

// The damage walk reads untrusted bytes: on every prefix of a bag and on bags with bytes overwritten at random it
// must return (no crash, no exception, no runaway allocation) and never call a cut bag sound.
TEST(BagDamage, EveryPrefixAndRandomCorruptionIsDescribedNotTrusted) {
  BagSpec spec;
  spec.compression = ::rosbag::compression::LZ4;
  const fs::path whole = root() / "walk_whole.bag";
  write_bag(whole, spec);
  const std::string bytes = io::read_file(whole.string());
  const auto sound = radiomap::rosbag::locate_bag_damage(whole.string());
  EXPECT_FALSE(sound.truncated);
  EXPECT_FALSE(sound.index_missing);
  EXPECT_TRUE(sound.problem.empty()) << sound.problem;
  ASSERT_EQ(sound.topics.size(), 3u);
  EXPECT_EQ(sound.topics[0].messages, 61u);  // what write_bag wrote: 61 odometry, 5 clouds, 2 Wi-Fi messages
  EXPECT_EQ(sound.topics[1].messages, 5u);
  EXPECT_EQ(sound.topics[2].messages, 2u);
  const fs::path f = root() / "walk_mutated.bag";
  for (std::size_t n = 0; n < bytes.size(); n += 37) {
    std::ofstream(f, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(n));
    const auto d = radiomap::rosbag::locate_bag_damage(f.string());
    EXPECT_TRUE(d.truncated || d.index_missing || !d.problem.empty() || !d.version2) << "prefix of " << n << " bytes";
    EXPECT_FALSE(d.describe().empty());
  }
  std::mt19937 rng(11);
  for (int trial = 0; trial < 300; ++trial) {
    std::string m = bytes;
    std::uniform_int_distribution<std::size_t> at(0, m.size() - 1);
    for (int k = 0; k < 1 + trial % 8; ++k) m[at(rng)] = static_cast<char>(rng());
    std::ofstream(f, std::ios::binary).write(m.data(), static_cast<std::streamsize>(m.size()));
    EXPECT_NO_THROW(radiomap::rosbag::locate_bag_damage(f.string()).describe()) << "trial " << trial;
  }
}
