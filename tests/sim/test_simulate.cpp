// End to end: simulate_site on a small site; files read back by their readers (PCL for PCD, our TUM/ESP32
// readers), scan period, Wi-Fi ground truth at the reader's stamps, determinism byte for byte, atomic output.
#include <gtest/gtest.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/test_util.hpp"
#include "radiomap/error.hpp"
#include "radiomap/io/esp32_log.hpp"
#include "radiomap/io/tum.hpp"
#include "radiomap/sim/simulate.hpp"

namespace fs = std::filesystem;
using namespace radiomap;
using namespace radiomap::sim;

namespace {
// One scratch folder per process (emptied once): the cached survey and the later tests share it.
const fs::path& tmpdir() {
  static const fs::path d = test_util::fresh_dir("sim");
  return d;
}
// A 40 m L-shaped corridor with a glass window run, 13 APs (one per channel, one hidden, one temporary), two
// short runs in opposite directions.
const char* kSite = R"({
  "format": "radiomap-site v1", "name": "small",
  "geometry": {"ceiling_z_m": 2.8, "spaces": [
     {"corridor": [[0, 0], [25, 0], [25, 15]], "width_m": 2.4, "wall": "drywall",
      "features": [{"kind": "door", "every_m": 6, "offset_m": 2, "sides": "left"},
                   {"kind": "window", "every_m": 4, "offset_m": 1, "width_m": 2, "sides": "right"}]}]},
  "access_points": [
    {"mac": "02:00:00:00:00:01", "ssid": "n1", "channel": 1, "position": [2, 0, 2.5]},
    {"mac": "02:00:00:00:00:02", "ssid": "n2", "channel": 2, "position": [4, 0, 2.5]},
    {"mac": "02:00:00:00:00:03", "ssid": "n3", "channel": 3, "position": [6, 0, 2.5]},
    {"mac": "02:00:00:00:00:04", "ssid": "n4", "channel": 4, "position": [8, 0, 2.5], "hidden": true},
    {"mac": "02:00:00:00:00:05", "ssid": "n5", "channel": 5, "position": [10, 0, 2.5]},
    {"mac": "02:00:00:00:00:06", "ssid": "n6", "channel": 6, "position": [12, 0, 2.5]},
    {"mac": "02:00:00:00:00:07", "ssid": "n7", "channel": 7, "position": [14, 0, 2.5]},
    {"mac": "02:00:00:00:00:08", "ssid": "n8", "channel": 8, "position": [16, 0, 2.5]},
    {"mac": "02:00:00:00:00:09", "ssid": "n9", "channel": 9, "position": [18, 0, 2.5]},
    {"mac": "02:00:00:00:00:0a", "ssid": "n10", "channel": 10, "position": [20, 0, 2.5]},
    {"mac": "02:00:00:00:00:0b", "ssid": "n11", "channel": 11, "position": [22, 0, 2.5]},
    {"mac": "02:00:00:00:00:0c", "ssid": "n12", "channel": 12, "position": [25, 5, 2.5]},
    {"mac": "02:00:00:00:00:0d", "ssid": "n13", "channel": 13, "position": [25, 10, 2.5], "runs": ["back"]}],
  "radio": {"miss_base_p": 0.0, "sensitivity_dbm": -110},
  "runs": [
    {"name": "there", "waypoints": [[1, 0], [25, 0], [25, 14]], "speed_mps": 2.5, "lidar_model": "vlp16-hires",
     "start_time_s": 100},
    {"name": "back", "waypoints": [[25, 14], [25, 0], [5, 0]], "speed_mps": 3.0, "sensor_height_m": 1.5,
     "lidar_model": "os1-32", "start_time_s": 500, "platform": "vehicle"}]
})";

Site small_site() { return parse_site(kSite, "small.json"); }

std::map<std::string, std::string> all_files(const fs::path& root) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file()) out[fs::relative(e.path(), root).string()] = test_util::read_bytes(e.path());
  return out;
}

struct Simulated {
  fs::path dir;
  SimulationResult result;
};

const Simulated& simulated() {
  static const Simulated s = [] {
    Simulated r;
    r.dir = tmpdir() / "survey";
    fs::remove_all(r.dir);
    SimulationOptions opt;
    opt.seed = 5;
    opt.lidar_stride = 4;
    opt.threads = 2;
    r.result = simulate_site(small_site(), r.dir.string(), opt);
    return r;
  }();
  return s;
}
}  // namespace

TEST(Simulate, WritesTheContractLayout) {
  const auto& s = simulated();
  EXPECT_EQ(test_util::read_bytes(s.dir / "site.json"), std::string(kSite));
  for (const char* run : {"there", "back"}) {
    for (const char* f :
         {"run.json", "trajectory_gt.tum", "trajectory_estimate.tum", "lidar/times.txt", "wifi.log", "wifi_gt.tum"})
      EXPECT_TRUE(fs::is_regular_file(s.dir / run / f)) << run << "/" << f;
    const auto j = nlohmann::json::parse(test_util::read_bytes(s.dir / run / "run.json"));
    EXPECT_EQ(j["run"], run);
    EXPECT_EQ(j["lidar_model"], std::string(run) == "there" ? "vlp16-hires" : "os1-32");
    EXPECT_EQ(j["seed"], 5);
    const Trajectory gt = io::read_tum((s.dir / run / "trajectory_gt.tum").string());
    const Trajectory est = io::read_tum((s.dir / run / "trajectory_estimate.tum").string());
    ASSERT_EQ(gt.size(), est.size());
    EXPECT_EQ(j["poses"], gt.size());
    // Every 4th frame is written, named by its 10 Hz frame index, times.txt in file order.
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(s.dir / run / "lidar"))
      if (e.path().extension() == ".pcd") names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    ASSERT_EQ(names.size(), (gt.size() + 3) / 4);
    EXPECT_EQ(j["frames"], names.size());
    std::ifstream times(s.dir / run / "lidar" / "times.txt");
    for (std::size_t i = 0; i < names.size(); ++i) {
      char expect[32];
      std::snprintf(expect, sizeof expect, "%06zu.pcd", 4 * i);
      EXPECT_EQ(names[i], expect);
      double t = 0;
      ASSERT_TRUE(times >> t);
      EXPECT_NEAR(t, gt[4 * i].stamp, 1e-9);
    }
    // The sensor height and speed of the run.
    EXPECT_NEAR(gt[0].T_map_robot.translation().z(), j["sensor_height_m"].get<double>(), 0.03);
    EXPECT_NEAR(j["length_m"].get<double>() / j["duration_s"].get<double>(), j["speed_mps"].get<double>(), 0.25);
  }
}

TEST(Simulate, PcdFilesAreReadByPclWithTheSamePoints) {
  const auto& s = simulated();
  // The in-memory scan of frame 8 of "there", by the library, against PCL's reading of the written file.
  const Site site = small_site();
  const SiteSimulator sim(site, 5);
  const RunTracks tr = sim.tracks(0);
  const LidarScan scan = sim.frame(0, tr.ground_truth[8], 8);
  ASSERT_GT(scan.points.size(), 10000u);
  pcl::PCLPointCloud2 blob;
  ASSERT_EQ(pcl::io::loadPCDFile((s.dir / "there" / "lidar" / "000008.pcd").string(), blob), 0);
  ASSERT_EQ(blob.width * blob.height, scan.points.size());
  std::vector<std::string> names;
  for (const auto& f : blob.fields) names.push_back(f.name);
  EXPECT_EQ(names, (std::vector<std::string>{"x", "y", "z", "intensity", "ring"}));
  EXPECT_EQ(blob.fields[4].datatype, pcl::PCLPointField::UINT16);
  pcl::PointCloud<pcl::PointXYZI> cloud;
  pcl::fromPCLPointCloud2(blob, cloud);
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    ASSERT_EQ(cloud[i].x, scan.points[i].x());
    ASSERT_EQ(cloud[i].y, scan.points[i].y());
    ASSERT_EQ(cloud[i].z, scan.points[i].z());
    ASSERT_EQ(cloud[i].intensity, scan.intensity[i]);
    std::uint16_t ring;
    std::memcpy(&ring, blob.data.data() + i * blob.point_step + blob.fields[4].offset, 2);
    ASSERT_EQ(ring, scan.ring[i]);
  }
}

TEST(Simulate, KittiBinFormatOnRequest) {
  const fs::path dir = tmpdir() / "survey_bin";
  fs::remove_all(dir);
  SimulationOptions opt;
  opt.seed = 5;
  opt.lidar_stride = 50;
  opt.runs = {"back"};
  opt.lidar_format = LidarFileFormat::kKittiBin;
  simulate_site(small_site(), dir.string(), opt);
  EXPECT_TRUE(fs::exists(dir / "back" / "lidar" / "000000.bin"));
  EXPECT_FALSE(fs::exists(dir / "there"));
  // Same points as the PCD of the same frame (same seed, same run index).
  const auto bin = test_util::read_bytes(dir / "back" / "lidar" / "000000.bin");
  pcl::PointCloud<pcl::PointXYZI> cloud;
  ASSERT_EQ(pcl::io::loadPCDFile((simulated().dir / "back" / "lidar" / "000000.pcd").string(), cloud), 0);
  ASSERT_EQ(bin.size(), cloud.size() * 16);
  float first[4];
  std::memcpy(first, bin.data(), 16);
  EXPECT_EQ(first[0], cloud[0].x);
  EXPECT_EQ(first[3], cloud[0].intensity);
}

TEST(Simulate, ScanPeriodIsWithinFivePercentOf1445ms) {
  const auto& s = simulated();
  const auto scans = io::read_esp32_log((s.dir / "there" / "wifi.log").string());
  ASSERT_GE(scans.size(), 5u);
  double sum = 0;
  for (std::size_t i = 1; i < scans.size(); ++i) {
    const double dt = scans[i].stamp - scans[i - 1].stamp;
    EXPECT_NEAR(dt, 1.445, 0.05 * 1.445) << "scan " << i;
    sum += dt;
  }
  EXPECT_NEAR(sum / (scans.size() - 1), 1.445, 0.05 * 1.445);
  // Records of one channel in consecutive scans are exactly one scan period apart.
  std::ifstream log(s.dir / "there" / "wifi.log");
  std::string line;
  std::map<int, std::vector<double>> by_channel;
  while (std::getline(log, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string tok;
    while (std::getline(ss, tok, ',')) f.push_back(tok);
    by_channel[std::stoi(f[4])].push_back(std::stod(f[0]));
  }
  for (const auto& [ch, ts] : by_channel)
    for (std::size_t i = 1; i < ts.size(); ++i) EXPECT_NEAR(ts[i] - ts[i - 1], 1.445, 2e-6) << "channel " << ch;
  // Channel 13's AP is temporary: on in "back" only. Channel 4's is hidden.
  EXPECT_EQ(by_channel.count(13), 0u);
  bool hidden_seen = false;
  for (const auto& sc : scans)
    for (const auto& r : sc.readings)
      if (r.channel == 4) {
        EXPECT_EQ(r.ssid, "");
        hidden_seen = true;
      }
  EXPECT_TRUE(hidden_seen);
  bool temp_seen = false;
  for (const auto& sc : io::read_esp32_log((s.dir / "back" / "wifi.log").string()))
    for (const auto& r : sc.readings) temp_seen |= r.channel == 13;
  EXPECT_TRUE(temp_seen);
}

TEST(Simulate, WifiGroundTruthIsTheTrajectoryAtTheReadersScanStamps) {
  const auto& s = simulated();
  for (const char* run : {"there", "back"}) {
    const auto scans = io::read_esp32_log((s.dir / run / "wifi.log").string());
    const Trajectory wgt = io::read_tum((s.dir / run / "wifi_gt.tum").string());
    const Trajectory gt = io::read_tum((s.dir / run / "trajectory_gt.tum").string());
    ASSERT_EQ(wgt.size(), scans.size());
    for (std::size_t i = 0; i < scans.size(); ++i) {
      EXPECT_NEAR(wgt[i].stamp, scans[i].stamp, 1e-9);
      // Between the two neighbouring 10 Hz ground-truth poses.
      std::size_t k = 0;
      while (k + 1 < gt.size() && gt[k + 1].stamp < wgt[i].stamp) ++k;
      const double f = (wgt[i].stamp - gt[k].stamp) / (gt[k + 1].stamp - gt[k].stamp);
      const Eigen::Vector3d expect =
          (1 - f) * gt[k].T_map_robot.translation() + f * gt[k + 1].T_map_robot.translation();
      EXPECT_NEAR((wgt[i].T_map_robot.translation() - expect).norm(), 0.0, 1e-5);
    }
  }
}

TEST(Simulate, SameSeedGivesByteIdenticalFilesWhateverTheThreads) {
  const auto& s = simulated();
  const fs::path again = tmpdir() / "survey_again";
  fs::remove_all(again);
  SimulationOptions opt;
  opt.seed = 5;
  opt.lidar_stride = 4;
  opt.threads = 1;
  simulate_site(small_site(), again.string(), opt);
  const auto a = all_files(s.dir), b = all_files(again);
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, content] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    EXPECT_TRUE(content == b.at(name)) << name << " differs";
  }
  // Another seed changes the noisy outputs (but not the site copy).
  const fs::path other = tmpdir() / "survey_seed6";
  fs::remove_all(other);
  opt.seed = 6;
  simulate_site(small_site(), other.string(), opt);
  const auto c = all_files(other);
  EXPECT_EQ(c.at("site.json"), a.at("site.json"));
  EXPECT_NE(c.at("there/wifi.log"), a.at("there/wifi.log"));
  EXPECT_NE(c.at("there/lidar/000000.pcd"), a.at("there/lidar/000000.pcd"));
}

TEST(Simulate, RefusesAnExistingFolderAndLeavesNothingPartial) {
  const fs::path dir = tmpdir() / "exists";
  fs::create_directories(dir);
  std::ofstream(dir / "keep.txt") << "mine";
  SimulationOptions opt;
  opt.lidar_stride = 100;
  EXPECT_THROW(simulate_site(small_site(), dir.string(), opt), IoError);
  EXPECT_EQ(test_util::read_bytes(dir / "keep.txt"), "mine");
  opt.runs = {"nope"};
  const fs::path fresh = tmpdir() / "fresh";
  fs::remove_all(fresh);
  EXPECT_THROW(simulate_site(small_site(), fresh.string(), opt), UsageError);
  EXPECT_FALSE(fs::exists(fresh));
  // With force the folder is replaced.
  opt.runs = {"back"};
  opt.force = true;
  simulate_site(small_site(), dir.string(), opt);
  EXPECT_FALSE(fs::exists(dir / "keep.txt"));
  EXPECT_TRUE(fs::exists(dir / "back" / "wifi.log"));
  for (const auto& e : fs::directory_iterator(tmpdir()))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
}

TEST(Simulate, CliWritesASurveyAndRejectsBadInput) {
  const fs::path dir = tmpdir() / "cli";
  fs::remove_all(dir);
  const fs::path site = tmpdir() / "small.json";
  std::ofstream(site) << kSite;
  const std::string exe = RADIOMAP_EXE;
  const std::string cmd = exe + " --quiet simulate " + site.string() + " --out " + dir.string() +
                          " --seed 5 --lidar-stride 4 --runs back > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(test_util::read_bytes(dir / "back" / "wifi.log"),
            test_util::read_bytes(simulated().dir / "back" / "wifi.log"));
  EXPECT_FALSE(fs::exists(dir / "there"));
  // Existing output: exit 3. Unknown run: exit 2.
  EXPECT_EQ(WEXITSTATUS(std::system(
                (exe + " --quiet simulate " + site.string() + " --out " + dir.string() + " 2> /dev/null").c_str())),
            3);
  EXPECT_EQ(WEXITSTATUS(std::system(
                (exe + " --quiet simulate " + site.string() + " --out " + dir.string() + "x --runs nope 2> /dev/null")
                    .c_str())),
            2);
}
