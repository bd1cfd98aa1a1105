// Real-data protocols of issue 5 (the data sets' READMEs), through the engine library:
//  - Wi-Fi-only on wifi-ilc-site2-f8: walks sorted by name, every third walk (0, 3, 6, ...) queries, the others
//    build the radio map; every scorer beside the plain weighted k-NN baseline (Euclidean, missing = -100 dBm).
// (The LiDAR-only protocol of the lidar2d-* logs runs through the product now: radiomap import lidar2d, build
// --run, eval; docs/evaluation.md "Real 2-D LiDAR".)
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
#include "radiomap/io/text.hpp"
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

}  // namespace

int main(int argc, char** argv) {
  const fs::path shared = argc > 1 ? fs::path(argv[1]) : fs::path(RADIOMAP_SOURCE_DIR) / ".." / "shared" / "data";
  try {
    wifi_ilc(shared / "wifi-ilc-site2-f8");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "real_data_eval: error: %s\n", e.what());
    return 3;
  }
  return 0;
}
