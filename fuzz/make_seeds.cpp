// make_seeds SOURCE_DIR OUT_DIR: the seed corpora of the fuzz targets, made from the examples (nothing binary is
// committed). OUT_DIR/<target>/ gets small valid inputs of each format; OUT_DIR/store is the small store the manifest
// target opens. Deterministic: the same source gives the same seeds.
//
// Sources: examples/sites/*.json and tests/report/small_site.json (site files), examples/ci/thresholds.json, the
// build config of docs/store.md, and a 14-frame survey of the test fixture's corridor (tests/maps/fixture.hpp) built
// into a store and evaluated against itself: its TUM, KITTI, PCD (ascii / binary / binary_compressed), KITTI .bin,
// PLY, ESP32, WiGLE and ILC files, its manifest and layers, its eval.json.
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "../tests/common/pcl_cloud.hpp"
#include "../tests/maps/fixture.hpp"
#include "radiomap/eval/eval.hpp"
#include "radiomap/eval/eval_json.hpp"
#include "radiomap/io/cloud.hpp"
#include "radiomap/io/kitti_bin.hpp"
#include "radiomap/io/kitti_poses.hpp"
#include "radiomap/io/text.hpp"
#include "radiomap/io/tum.hpp"
#include "radiomap/io/wigle.hpp"
#include "radiomap/maps/build.hpp"
#include "radiomap/maps/export.hpp"
#include "radiomap/maps/store.hpp"

namespace fs = std::filesystem;
using namespace radiomap;

namespace {

fs::path g_out;

void seed(const std::string& target, const std::string& name, const std::string& bytes) {
  const fs::path d = g_out / target;
  fs::create_directories(d);
  std::ofstream(d / name, std::ios::binary) << bytes;
}

void seed_file(const std::string& target, const std::string& name, const fs::path& from) {
  seed(target, name, io::read_file(from.string()));
}

/// The first `n` lines of a text.
std::string head(const std::string& text, std::size_t n) {
  std::size_t pos = 0;
  for (std::size_t i = 0; i < n && pos != std::string::npos; ++i) {
    pos = text.find('\n', pos);
    if (pos != std::string::npos) ++pos;
  }
  return pos == std::string::npos ? text : text.substr(0, pos);
}

pcl::PCLPointCloud2 cloud2(const LidarScan& s) { return test_util::pcl_cloud_of(s, true, true); }

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: make_seeds SOURCE_DIR OUT_DIR\n";
    return 2;
  }
  const fs::path src = argv[1];
  g_out = argv[2];
  fs::remove_all(g_out);
  fs::create_directories(g_out);
  const fs::path work = g_out / "work";

  // Site files, thresholds, build configs: the examples themselves.
  for (const auto& e : fs::directory_iterator(src / "examples/sites"))
    if (e.path().extension() == ".json") seed_file("site_json", e.path().filename().string(), e.path());
  seed_file("site_json", "small_site.json", src / "tests/report/small_site.json");
  seed_file("thresholds", "thresholds.json", src / "examples/ci/thresholds.json");
  seed("build_config", "docs.json",
       R"({"keyframes": {"min_distance_m": 1.0, "min_yaw_deg": 15.0}, "map": {"voxel_m": 0.10, "frame_stride": 1},
 "octomap": {"resolution_m": 0.20, "max_range_m": 30.0},
 "radio": {"ap_min_fingerprints": 3, "ap_strongest_n": 10, "ilc_max_age_s": 2.0},
 "descriptors": {"extractor": "fourier", "params": {}}, "skip_empty_scans": true, "skip_non_monotonic_stamps": false}
)");
  seed("build_config", "partial.json", "{\"map\": {\"voxel_m\": 0.2}, \"skip_empty_scans\": false}\n");
  seed("build_config", "model.json", lidar_model_to_json(fixture::model()));
  seed("build_config", "vlp16.json", lidar_model_to_json(LidarModel::by_name("vlp16-hires")));

  // A small survey, its store, its evaluation.
  const fixture::Survey s = fixture::write_survey((work / "survey").string(), 14, 100.0, 0.0);
  fs::copy_file(s.trajectory, work / "survey/trajectory_gt.tum");  // the fixture's estimate is its ground truth
  maps::BuildRequest req;
  req.input.trajectory = s.trajectory;
  req.input.scans_dir = s.scans;
  req.input.wifi = {s.wifi};
  req.out_dir = (g_out / "store").string();
  maps::build_store(req);
  const maps::Store store = maps::Store::open(req.out_dir);
  eval::EvalConfig ecfg;
  ecfg.query_stride = 1;
  const eval::EvalResult ev = eval::evaluate(store, (work / "survey").string(), ecfg);
  seed("eval_json", "eval.json", eval::eval_to_json(ev));

  // Trajectories: TUM, KITTI poses + times (NUL-separated), ILC.
  const Trajectory traj = io::read_tum(s.trajectory);
  seed("tum", "trajectory.tum", head(io::read_file(s.trajectory), 24));
  Trajectory short_traj(traj.begin(), traj.begin() + std::min<std::size_t>(traj.size(), 12));
  io::write_kitti_poses((work / "poses.txt").string(), short_traj);
  std::vector<double> stamps;
  for (const auto& p : short_traj) stamps.push_back(p.stamp);
  io::write_times((work / "times.txt").string(), stamps);
  seed("kitti_poses", "poses_times",
       io::read_file((work / "poses.txt").string()) + std::string(1, '\0') +
           io::read_file((work / "times.txt").string()));
  seed("kitti_poses", "times_only", std::string(1, '\0') + io::read_file((work / "times.txt").string()));
  {
    std::ostringstream ilc;
    for (const auto& p : short_traj) {
      const long long ms = std::llround(p.stamp * 1000);
      ilc << ms << "\tTYPE_WAYPOINT\t" << p.T_map_robot.translation().x() << "\t" << p.T_map_robot.translation().y()
          << "\n";
    }
    for (std::size_t k = 0; k < s.wifi_scans.size() && k < 3; ++k) {
      const long long ms = std::llround(s.wifi_scans[k].stamp * 1000);
      for (const auto& r : s.wifi_scans[k].readings)
        ilc << ms << "\tTYPE_WIFI\t" << r.ssid << "\t" << format_mac(r.mac) << "\t" << r.rssi_dbm << "\t"
            << (2407 + 5 * r.channel) << "\t" << (ms - 500) << "\n";
    }
    ilc << std::llround(short_traj.back().stamp * 1000) << "\tTYPE_BEACON\t-70\n";
    seed("ilc", "path.txt", ilc.str());
  }

  // Wi-Fi: ESP32, WiGLE (the store's export).
  seed("esp32_log", "wifi.log", head(io::read_file(s.wifi), 40));
  maps::export_wigle_csv(store, (work / "wigle.csv").string());
  seed("wigle_csv", "wigle.csv", head(io::read_file((work / "wigle.csv").string()), 30));

  // Clouds: a scan cut to 40 points in every PCD encoding PCL writes, KITTI .bin, PLY.
  LidarScan scan = io::read_pcd((fs::path(s.scans) / "000003.pcd").string());
  scan.points.resize(40);
  scan.intensity.resize(40);
  scan.ring.resize(40);
  const pcl::PCLPointCloud2 c = cloud2(scan);
  pcl::PCDWriter w;
  w.writeASCII((work / "a.pcd").string(), c, Eigen::Vector4f::Zero(), Eigen::Quaternionf::Identity(), 6);
  w.writeBinaryCompressed((work / "c.pcd").string(), c, Eigen::Vector4f::Zero(), Eigen::Quaternionf::Identity());
  io::write_pcd_binary((work / "b.pcd").string(), scan);
  std::vector<Eigen::Vector3f> xyz(scan.points.begin(), scan.points.begin() + 8);
  io::write_pcd_binary((work / "xyz.pcd").string(), xyz);
  for (const char* f : {"a.pcd", "b.pcd", "c.pcd", "xyz.pcd"}) seed_file("pcd", f, work / f);
  {
    // The binary seed without PCL's page padding (what other tools write): small enough for the fuzzer to mutate.
    const std::string b = io::read_file((work / "b.pcd").string());
    const std::size_t data = b.find("DATA binary\n") + 12;
    seed("pcd", "b_exact.pcd", b.substr(0, data + 40 * 18));
  }
  io::write_kitti_bin((work / "s.bin").string(), scan);
  seed_file("kitti_bin", "scan.bin", work / "s.bin");
  pcl::PLYWriter pw;
  pw.writeASCII((work / "a.ply").string(), c, Eigen::Vector4f::Zero(), Eigen::Quaternionf::Identity(), 8, false);
  pw.writeBinary((work / "b.ply").string(), c, Eigen::Vector4f::Zero(), Eigen::Quaternionf::Identity(), false);
  io::write_ply_binary((work / "xyz.ply").string(), xyz);
  for (const char* f : {"a.ply", "b.ply", "xyz.ply"}) seed_file("ply", f, work / f);

  // The store: its manifest and layers (cut to a few rows where they are long).
  const fs::path st = req.out_dir;
  seed_file("manifest", "manifest.json", st / "manifest.json");
  seed("store_keyframes", "keyframes.csv", head(io::read_file((st / "keyframes.csv").string()), 6));
  seed("store_fingerprints", "fingerprints.csv", head(io::read_file((st / "fingerprints.csv").string()), 12));
  seed("store_aps", "aps.csv", io::read_file((st / "aps.csv").string()));
  {
    // The store's own descriptors.npy cut to its first two rows (the shape in its header rewritten to match).
    const std::string full = io::read_file((st / "descriptors.npy").string());
    const std::size_t header = 10 + (static_cast<unsigned char>(full[8]) | (static_cast<unsigned char>(full[9]) << 8));
    std::string two = full.substr(0, header) + full.substr(header, 2 * 128 * 4);
    const std::string shape = "(" + std::to_string(store.descriptors().size()) + ", 128)";
    const std::size_t at = two.find(shape);
    if (at != std::string::npos) {
      std::string repl = "(2, 128)";
      repl.append(shape.size() - repl.size(), ' ');
      two.replace(at, shape.size(), repl);
    }
    seed("store_descriptors", "descriptors.npy", two);
  }
  seed_file("store_octomap", "octomap.bt", st / "octomap.bt");
  fs::remove_all(work);
  std::cout << "seeds in " << g_out.string() << "\n";
  return 0;
}
