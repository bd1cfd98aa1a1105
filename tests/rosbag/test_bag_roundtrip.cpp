// Round trips through ROS 1 bags on the corridors example site, and eval's results for robotics tools:
// - simulate --bag -> import bag -> build gives the same store layers (SHA-256 of every layer) as building from
//   the simulated files, and eval on the imported query run gives the same statistics as on the files;
// - python3-rosbag (Debian's, a peer implementation in Python) reads the bag radiomap wrote;
// - estimates.tum / ground_truth.tum read by a TUM reader written here equal eval.json's poses; queries.csv agrees
//   with eval.json; query --tum appends the pose query --json prints.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/test_util.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const std::string kExe = RADIOMAP_EXE;
const std::string kSrc = RADIOMAP_SOURCE_DIR;

const fs::path& root() { return test_util::suite_dir("bag_roundtrip"); }

using test_util::CmdResult;
std::string slurp(const fs::path& p) { return test_util::read_bytes(p); }
CmdResult sh(const std::string& cmd) { return test_util::run_logged(cmd, root() / "cmd.log"); }

CmdResult run(const std::string& args) { return sh(kExe + " -q " + args); }

/// The corridors site simulated once (both runs, every 50th frame, lz4 bags), and run0 imported from its bag.
struct Fixture {
  fs::path sim, imported0, imported1;
  bool ok = false;
  std::string log;
};

const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture x;
    x.sim = root() / "sim";
    x.imported0 = root() / "run0_from_bag";
    x.imported1 = root() / "run1_from_bag";
    auto r = run("simulate " + kSrc + "/examples/sites/corridors.json --out " + x.sim.string() +
                 " --lidar-stride 50 --bag --bag-compression lz4");
    x.log += r.out;
    if (r.code != 0) return x;
    r = run("import bag " + (x.sim / "run0.bag").string() + " --out " + x.imported0.string());
    x.log += r.out;
    if (r.code != 0) return x;
    r = run("import bag " + (x.sim / "run1.bag").string() + " --out " + x.imported1.string() +
            " --gt-topic /ground_truth");
    x.log += r.out;
    x.ok = r.code == 0;
    return x;
  }();
  return f;
}

std::vector<std::string> data_lines(const fs::path& p) {
  std::vector<std::string> out;
  std::istringstream s(slurp(p));
  for (std::string l; std::getline(s, l);)
    if (!l.empty() && l[0] != '#') out.push_back(l);
  return out;
}

json manifest(const fs::path& store) { return json::parse(slurp(store / "manifest.json")); }

// ---- An independent TUM reader: "stamp tx ty tz qx qy qz qw", quaternion -> rotation by the textbook formula. ----
struct TumPose {
  double t;
  double p[3];
  double R[3][3];
};

std::vector<TumPose> read_tum_independently(const fs::path& path) {
  std::vector<TumPose> out;
  std::ifstream f(path);
  for (std::string line; std::getline(f, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    TumPose tp;
    double qx, qy, qz, qw;
    s >> tp.t >> tp.p[0] >> tp.p[1] >> tp.p[2] >> qx >> qy >> qz >> qw;
    EXPECT_FALSE(s.fail()) << path << ": " << line;
    const double n = std::sqrt(qx * qx + qy * qy + qz * qz + qw * qw);
    qx /= n, qy /= n, qz /= n, qw /= n;
    const double R[3][3] = {{1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)},
                            {2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)},
                            {2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)}};
    std::memcpy(tp.R, R, sizeof R);
    out.push_back(tp);
  }
  return out;
}

}  // namespace

TEST(BagRoundTrip, ImportedRunHasTheSimulatedFiles) {
  const Fixture& f = fixture();
  ASSERT_TRUE(f.ok) << f.log;
  const fs::path s = f.sim / "run0", b = f.imported0;
  EXPECT_EQ(data_lines(b / "trajectory_estimate.tum"), data_lines(s / "trajectory_estimate.tum"));
  EXPECT_EQ(slurp(b / "wifi.log"), slurp(s / "wifi.log"));
  EXPECT_EQ(slurp(b / "lidar" / "times.txt"), slurp(s / "lidar" / "times.txt"));
  // Frame files: the simulator names them by 10 Hz frame (000050.pcd), the import by message (000001.pcd); the
  // bytes are the same.
  std::vector<fs::path> sim_pcd, bag_pcd;
  for (const auto& e : fs::directory_iterator(s / "lidar"))
    if (e.path().extension() == ".pcd") sim_pcd.push_back(e.path());
  for (const auto& e : fs::directory_iterator(b / "lidar"))
    if (e.path().extension() == ".pcd") bag_pcd.push_back(e.path());
  std::sort(sim_pcd.begin(), sim_pcd.end());
  std::sort(bag_pcd.begin(), bag_pcd.end());
  ASSERT_EQ(sim_pcd.size(), bag_pcd.size());
  ASSERT_GT(sim_pcd.size(), 80u);
  for (std::size_t i = 0; i < sim_pcd.size(); ++i)
    ASSERT_EQ(slurp(sim_pcd[i]), slurp(bag_pcd[i])) << sim_pcd[i] << " vs " << bag_pcd[i];
  const json j = json::parse(slurp(b / "run.json"));
  EXPECT_EQ(j["lidar_model"], "vlp16-hires");  // recognised from the clouds
  EXPECT_EQ(j["topics"]["odometry"]["topic"], "/dlo/odom");
}

TEST(BagRoundTrip, BuildFromTheBagGivesTheSameStoreLayers) {
  const Fixture& f = fixture();
  ASSERT_TRUE(f.ok) << f.log;
  const fs::path a = root() / "from_files.store", b = root() / "from_bag.store";
  const fs::path s = f.sim / "run0", r = f.imported0;
  auto r1 = run("build --trajectory " + (s / "trajectory_estimate.tum").string() + " --scans " +
                (s / "lidar").string() + " --wifi " + (s / "wifi.log").string() + " --out " + a.string());
  ASSERT_EQ(r1.code, 0) << r1.out;
  auto r2 = run("build --trajectory " + (r / "trajectory_estimate.tum").string() + " --scans " +
                (r / "lidar").string() + " --wifi " + (r / "wifi.log").string() + " --out " + b.string());
  ASSERT_EQ(r2.code, 0) << r2.out;
  const json ma = manifest(a), mb = manifest(b);
  ASSERT_GT(ma["layers"].size(), 10u);
  ASSERT_EQ(ma["layers"].size(), mb["layers"].size());
  for (std::size_t i = 0; i < ma["layers"].size(); ++i) {
    const std::string name = ma["layers"][i]["name"];
    EXPECT_EQ(name, mb["layers"][i]["name"].get<std::string>());
    if (name.rfind("trajectory/", 0) == 0) {
      // Its header comment names the input file's path (docs/import.md); the poses must be the same.
      const std::string file = ma["layers"][i]["file"];
      EXPECT_EQ(data_lines(a / file), data_lines(b / file)) << name;
      EXPECT_GT(data_lines(a / file).size(), 4000u);
      continue;
    }
    EXPECT_EQ(ma["layers"][i]["sha256"], mb["layers"][i]["sha256"]) << name;
  }
  EXPECT_EQ(ma["counts"], mb["counts"]);
  EXPECT_EQ(ma["lidar_model"], mb["lidar_model"]);
  // The inputs differ only by path and by the trajectory file's header comment.
  EXPECT_EQ(ma["sessions"][0]["inputs"][2]["sha256"], mb["sessions"][0]["inputs"][2]["sha256"]);  // wifi.log
}

TEST(BagRoundTrip, PythonRosbagReadsTheBagRadiomapWrote) {
  const Fixture& f = fixture();
  ASSERT_TRUE(f.ok) << f.log;
  if (sh("/usr/bin/python3 -c 'import rosbag'").code != 0)
    GTEST_SKIP() << "Debian's python3-rosbag is not installed (/usr/bin/python3 cannot import rosbag)";
  const fs::path script = root() / "read_bag.py";
  std::ofstream(script) << R"(import sys, rosbag
b = rosbag.Bag(sys.argv[1])
info = b.get_type_and_topic_info()
print("compression", b.get_compression_info().compression)
for t, v in sorted(info.topics.items()):
    print("topic", t, v.msg_type, v.message_count)
for t, m, ts in b.read_messages(topics=["/velodyne_points"]):
    print("cloud", m.header.stamp.to_nsec(), m.width, m.point_step, " ".join("%s:%d:%d" % (f.name, f.offset, f.datatype) for f in m.fields))
    break
for t, m, ts in b.read_messages(topics=["/esp32/wifi"]):
    print("wifi", m.data.split("\n")[0])
    break
)";
  const auto r = sh("/usr/bin/python3 " + script.string() + " " + (f.sim / "run0.bag").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const json run0 = json::parse(slurp(f.sim / "run0" / "run.json"));
  EXPECT_NE(r.out.find("compression lz4"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("topic /velodyne_points sensor_msgs/PointCloud2 " + std::to_string(run0["frames"].get<int>())),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("topic /dlo/odom nav_msgs/Odometry " + std::to_string(run0["poses"].get<int>())),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("topic /ground_truth geometry_msgs/PoseStamped " + std::to_string(run0["poses"].get<int>())),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("topic /esp32/wifi std_msgs/String " + std::to_string(run0["wifi_scans"].get<int>())),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find(" 22 x:0:7 y:4:7 z:8:7 intensity:12:7 ring:16:4 time:18:7"), std::string::npos) << r.out;
  // The first Wi-Fi message starts with the log's first record.
  const std::string log = slurp(f.sim / "run0" / "wifi.log");
  std::istringstream ls(log);
  std::string first;
  while (std::getline(ls, first) && first[0] == '#') {
  }
  EXPECT_NE(r.out.find("wifi " + first), std::string::npos) << r.out;
}

TEST(BagRoundTrip, EvalTumFilesEqualEvalJsonAndTheImportedRunEvaluatesAlike) {
  const Fixture& f = fixture();
  ASSERT_TRUE(f.ok) << f.log;
  const fs::path store = root() / "eval.store", s = f.sim / "run0";
  ASSERT_EQ(run("build --trajectory " + (s / "trajectory_estimate.tum").string() + " --scans " +
                (s / "lidar").string() + " --wifi " + (s / "wifi.log").string() + " --out " + store.string())
                .code,
            0);
  const fs::path e_files = root() / "eval_files", e_bag = root() / "eval_bag";
  auto r = run("eval " + store.string() + " --queries " + (f.sim / "run1").string() + " --stride 8 --out " +
               e_files.string());
  ASSERT_EQ(r.code, 0) << r.out;
  r = run("eval " + store.string() + " --queries " + f.imported1.string() + " --stride 8 --out " + e_bag.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const json ef = json::parse(slurp(e_files / "eval.json")), eb = json::parse(slurp(e_bag / "eval.json"));
  EXPECT_EQ(ef["modes"], eb["modes"]);  // the imported query run is the simulated one
  EXPECT_EQ(ef["num_queries"], eb["num_queries"]);

  // estimates.tum / ground_truth.tum against eval.json, read independently.
  const auto est = read_tum_independently(e_files / "estimates.tum");
  const auto gt = read_tum_independently(e_files / "ground_truth.tum");
  const json& qs = ef["queries"];
  ASSERT_GT(qs.size(), 15u);
  std::size_t k = 0, g = 0;
  double last = -1;
  for (const auto& q : qs) {
    const double t = q["stamp"].get<double>();
    if (!(t > last)) continue;  // a repeated LiDAR frame is left out of the TUM files
    last = t;
    ASSERT_LT(g, gt.size());
    EXPECT_NEAR(gt[g].t, t, 1e-9);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(gt[g].p[a], q["gt_position"][a].get<double>(), 1e-6);
    ++g;
    if (q["registration"]["T_map_robot"].is_null()) continue;
    ASSERT_LT(k, est.size());
    EXPECT_NEAR(est[k].t, t, 1e-9);
    const json& T = q["registration"]["T_map_robot"];  // row-major 4x4
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(est[k].p[a], T[a * 4 + 3].get<double>(), 1e-6) << "query " << q["index"];
      for (int b = 0; b < 3; ++b)
        EXPECT_NEAR(est[k].R[a][b], T[a * 4 + b].get<double>(), 2e-8) << "query " << q["index"];
    }
    ++k;
  }
  EXPECT_EQ(k, est.size());
  EXPECT_EQ(g, gt.size());
  EXPECT_GT(k, qs.size() / 2);

  // queries.csv: one row per query, agreeing with eval.json.
  std::ifstream csv(e_files / "queries.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header,
            "index,stamp_s,branch,has_pose,correct,error_m,registration_error_m,yaw_error_deg,time_ms,degraded,"
            "on_map,scan_file");
  std::size_t rows = 0;
  for (std::string line; std::getline(csv, line); ++rows) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) c.push_back(x);
    ASSERT_GE(c.size(), 10u) << line;
    const json& q = qs[rows];
    EXPECT_EQ(std::stoul(c[0]), q["index"].get<std::size_t>());
    EXPECT_EQ(c[2], q["fused"]["branch"].get<std::string>());
    EXPECT_EQ(c[4] == "1", q["fused"]["correct"].get<bool>());
    if (!q["fused"]["error_m"].is_null()) {
      EXPECT_NEAR(std::stod(c[5]), q["fused"]["error_m"].get<double>(), 1e-6);
    }
    if (!q["registration"]["T_map_robot"].is_null()) {
      EXPECT_NEAR(std::stod(c[6]), q["registration"]["translation_error_m"].get<double>(), 1e-6);
    }
    EXPECT_NEAR(std::stod(c[8]), q["time_ms"].get<double>(), 1e-3);
    EXPECT_EQ(c[10] == "1", q["on_map"].get<bool>());
  }
  EXPECT_EQ(rows, qs.size());

  // query --tum appends the pose query --json reports.
  const fs::path tum = root() / "query.tum";
  fs::remove(tum);
  const std::string args = "query " + store.string() + " --scan " + (f.sim / "run1" / "lidar" / "000500.pcd").string() +
                           " --wifi " + (f.sim / "run1" / "wifi.log").string() + " --wifi-index 34 --tum " +
                           tum.string();
  const auto q1 = run(args + " --json --stamp 150.25");
  ASSERT_EQ(q1.code, 0) << q1.out;
  const json qj = json::parse(q1.out);
  ASSERT_FALSE(qj["registration"]["T_map_robot"].is_null());
  ASSERT_EQ(run(args + " --stamp 151.5").code, 0);
  const auto lines = read_tum_independently(tum);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_NEAR(lines[0].t, 150.25, 1e-9);
  EXPECT_NEAR(lines[1].t, 151.5, 1e-9);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(lines[0].p[a], qj["registration"]["T_map_robot"][a * 4 + 3].get<double>(), 1e-6);
    for (int b = 0; b < 3; ++b)
      EXPECT_NEAR(lines[0].R[a][b], qj["registration"]["T_map_robot"][a * 4 + b].get<double>(), 2e-8);
  }
}
