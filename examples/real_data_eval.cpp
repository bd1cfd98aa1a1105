// Real-data protocols of issue 5 (the data sets' READMEs), through the engine library:
//  - Wi-Fi-only on wifi-ilc-site2-f8: walks sorted by name, every third walk (0, 3, 6, ...) queries, the others
//    build the radio map; every scorer beside the plain weighted k-NN baseline (Euclidean, missing = -100 dBm).
//  - LiDAR-only on lidar2d-intel: every frame i with a true revisit (some j < i - 50 within 3 m) queries the
//    frames j < i - 50; every extractor (the "histogram" one is the plain range-histogram baseline).
// Prints Markdown tables: recall@1 within 3 m, mean and median error.
//
//   real_data_eval [SHARED_DATA_DIR]      (default: ../shared/data beside the source tree)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "radiomap/descriptor.hpp"
#include "radiomap/interpolate.hpp"
#include "radiomap/io/ilc.hpp"
#include "radiomap/io/kitti_bin.hpp"
#include "radiomap/io/text.hpp"
#include "radiomap/reloc/place_index.hpp"
#include "radiomap/reloc/wifi.hpp"

namespace fs = std::filesystem;
using namespace radiomap;

namespace {

struct Row {
  double recall = 0, mean = 0, median = 0;
  std::size_t n = 0;
};

Row summarize(std::vector<double> err) {
  Row r;
  r.n = err.size();
  if (err.empty()) return r;
  std::sort(err.begin(), err.end());
  double s = 0;
  for (double e : err) {
    s += e;
    r.recall += e <= 3.0;
  }
  r.recall /= static_cast<double>(err.size());
  r.mean = s / static_cast<double>(err.size());
  r.median = err.size() % 2 ? err[err.size() / 2] : 0.5 * (err[err.size() / 2 - 1] + err[err.size() / 2]);
  return r;
}

void print_row(const std::string& name, const Row& r) {
  std::printf("| %s | %.1f %% | %.2f m | %.2f m | %zu |\n", name.c_str(), 100 * r.recall, r.mean, r.median, r.n);
}

void wifi_ilc(const fs::path& dir) {
  std::vector<fs::path> walks;
  for (const auto& e : fs::directory_iterator(dir / "paths"))
    if (e.path().extension() == ".txt") walks.push_back(e.path());
  std::sort(walks.begin(), walks.end());
  std::vector<Fingerprint> map;
  struct Query {
    WifiScan scan;
    Eigen::Vector3d position;
  };
  std::vector<Query> queries;
  for (std::size_t w = 0; w < walks.size(); ++w) {
    const io::IlcPath path = io::read_ilc_path(walks[w].string());
    for (const auto& s : path.scans) {
      const auto pose = interpolate_pose(path.waypoints, s.stamp);
      if (!pose || s.readings.empty()) continue;
      if (w % 3 == 0) {
        queries.push_back({s, pose->translation()});
      } else {
        Fingerprint f;
        f.stamp = s.stamp;
        f.position_map = pose->translation();
        f.readings = s.readings;
        map.push_back(f);
      }
    }
  }
  std::printf("\n### Wi-Fi only, wifi-ilc-site2-f8 (%zu map fingerprints from %zu walks, %zu queries)\n\n", map.size(),
              walks.size() - (walks.size() + 2) / 3, queries.size());
  std::printf("| scorer | recall@1 (3 m) | mean error | median error | queries |\n|---|---|---|---|---|\n");
  for (const std::string scorer : {"paper", "wknn", "sorensen", "gaussian"}) {
    reloc::WifiConfig cfg;
    cfg.scorer = scorer;
    const reloc::WifiIndex index(map, cfg);
    for (std::size_t k : {std::size_t{1}, std::size_t{3}}) {
      std::vector<double> err;
      for (const auto& q : queries) {
        const auto m = index.query(q.scan, 10);
        const auto p = reloc::weighted_position(m, map, k, scorer);
        err.push_back(p ? (*p - q.position).norm() : 1e3);
      }
      print_row(scorer + (k == 1 ? " (top-1)" : " (weighted 3-NN)") + (scorer == "wknn" && k == 3 ? ": baseline" : ""),
                summarize(err));
    }
  }
}

void lidar_intel(const fs::path& dir) {
  // poses_tum.txt repeats some stamps (read_tum rejects that by contract): read x, y here, in file order.
  std::vector<StampedPose> poses;
  for (const auto& line : io::read_lines((dir / "poses_tum.txt").string())) {
    if (line.empty() || line[0] == '#') continue;
    const auto f = io::split_ws(line);
    if (f.size() != 8) continue;
    StampedPose p;
    p.stamp = std::stod(f[0]);
    p.T_map_robot.translation() = Eigen::Vector3d(std::stod(f[1]), std::stod(f[2]), 0.0);
    poses.push_back(p);
  }
  std::vector<fs::path> bins;
  for (const auto& e : fs::directory_iterator(dir / "velodyne"))
    if (e.path().extension() == ".bin") bins.push_back(e.path());
  std::sort(bins.begin(), bins.end());
  const std::size_t n = std::min(bins.size(), poses.size());
  std::vector<LidarScan> scans;
  for (std::size_t i = 0; i < n; ++i) scans.push_back(io::read_kitti_bin(bins[i].string()));
  const LidarModel model = LidarModel::planar(180, 180, 80);
  std::printf("\n### LiDAR only, lidar2d-intel (%zu scans, planar 180 deg)\n\n", n);
  std::printf("| extractor | recall@1 (3 m) | mean error | median error | queries |\n|---|---|---|---|---|\n");
  for (const std::string name : {"fourier", "scancontext", "histogram"}) {
    const auto ex = make_extractor(name, model);
    std::vector<DescriptorVector> q;
    for (const auto& s : scans) q.push_back(ex->extract(s).q);
    std::vector<double> err;
    for (std::size_t i = 51; i < n; ++i) {
      const Eigen::Vector3d pi = poses[i].T_map_robot.translation();
      bool revisit = false;
      for (std::size_t j = 0; j + 50 < i && !revisit; ++j)
        revisit = (poses[j].T_map_robot.translation() - pi).norm() <= 3.0;
      if (!revisit) continue;
      const std::vector<DescriptorVector> db(q.begin(), q.begin() + static_cast<std::ptrdiff_t>(i - 50));
      const auto m = reloc::brute_force_knn(db, q[i], 1);
      err.push_back((poses[m[0].index].T_map_robot.translation() - pi).norm());
    }
    print_row(name + (name == "histogram" ? " (range-histogram baseline)" : ""), summarize(err));
  }
}

}  // namespace

int main(int argc, char** argv) {
  const fs::path shared = argc > 1 ? fs::path(argv[1]) : fs::path(RADIOMAP_SOURCE_DIR) / ".." / "shared" / "data";
  try {
    wifi_ilc(shared / "wifi-ilc-site2-f8");
    lidar_intel(shared / "lidar2d-intel");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "real_data_eval: error: %s\n", e.what());
    return 3;
  }
  return 0;
}
