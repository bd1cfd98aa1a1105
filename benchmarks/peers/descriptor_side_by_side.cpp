// Side-by-side descriptor benchmark: radiomap's extractors against Scan Context (irapkaist/scancontext, its C++
// module, built from the peer's checkout outside the repository) on the same real-size scans.
// Get the peer outside the repository and point the build at it (nothing of it is committed here):
//   git clone https://github.com/irapkaist/scancontext /work/peers/scancontext   # measured at 856cdc7
//   cmake -S . -B build -DRADIOMAP_PEER_SCANCONTEXT=/work/peers/scancontext && cmake --build build --target
//   peer_descriptor
//
//   peer_descriptor MAP_RUN QUERY_RUN MODEL [--map-stride N] [--stride N] [--rounds R] [--extractors a,b,...]
//                   [--radius M] [--json FILE] [--fourier-params JSON] [--dump DIR]
//
// --fourier-params: the fourier extractor's parameters (e.g. '{"candidates":0}': one stage). --dump DIR appends, per
// scan (the map run's, then the query run's), the true position to DIR/pos.f64 (3 doubles) and each radiomap
// extractor's q, w and code to DIR/NAME_{q,w,code}.f32 (raw little-endian), for prototyping a second stage.
//
// MAP_RUN and QUERY_RUN are run directories (the simulator's layout, eval::load_queries): one scan per Wi-Fi
// scan, with its ground-truth pose. MODEL is the LiDAR model (vlp16-hires, os1-32, ...).
// Speed: every extractor (radiomap: projection + extraction from the raw scan; Scan Context:
// makeScancontext + ring key + sector key from the raw scan as a PCL cloud) on every scan of both runs, rounds
// interleaved (every method on scan i before scan i + 1, the order rotating each round), median per scan.
// Accuracy: LiDAR-only top-1 / top-5 recall within --radius of the query's true position (same world frame):
// radiomap's k-d tree over q; Scan Context's own two-stage search (k-d tree over the ring keys -> 10
// candidates -> column-shift distance, SEARCH_RATIO 0.1 around the sector-key alignment), all by the peer's
// functions.
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "Scancontext.h"  // the peer's header (its directory is on the include path)
#include "radiomap/descriptor.hpp"
#include "radiomap/eval/queries.hpp"
#include "radiomap/io/atomic_file.hpp"
#include "radiomap/lidar_model.hpp"
#include "radiomap/reloc/place_index.hpp"
#include "radiomap/statistics.hpp"

using namespace radiomap;
using Clock = std::chrono::steady_clock;

namespace {

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string x;
  while (std::getline(ss, x, ',')) out.push_back(x);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr,
                 "usage: %s MAP_RUN QUERY_RUN MODEL [--map-stride N] [--stride N] [--rounds R] "
                 "[--extractors fourier,scancontext,histogram] [--radius M] [--json FILE] [--fourier-params JSON] "
                 "[--dump DIR]\n",
                 argv[0]);
    return 2;
  }
  const std::string map_run = argv[1], query_run = argv[2], model_name = argv[3];
  int map_stride = 1, stride = 1, rounds = 5;
  double radius = 3.0;
  std::string json_out, dump_dir, fourier_params;
  std::vector<std::string> names = {"fourier", "scancontext", "histogram"};
  for (int i = 4; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
    if (a == "--map-stride")
      map_stride = std::stoi(next());
    else if (a == "--stride")
      stride = std::stoi(next());
    else if (a == "--rounds")
      rounds = std::stoi(next());
    else if (a == "--extractors")
      names = split(next());
    else if (a == "--radius")
      radius = std::stod(next());
    else if (a == "--json")
      json_out = next();
    else if (a == "--dump")
      dump_dir = next();
    else if (a == "--fourier-params")
      fourier_params = next();
    else {
      std::fprintf(stderr, "unknown option %s\n", a.c_str());
      return 2;
    }
  }
  const LidarModel model = LidarModel::by_name(model_name);
  const auto db = eval::load_queries(map_run, map_stride);
  const auto qs = eval::load_queries(query_run, stride);
  std::vector<const eval::EvalInput*> all;
  for (const auto& x : db) all.push_back(&x);
  for (const auto& x : qs) all.push_back(&x);
  std::vector<pcl::PointCloud<SCPointType>> pcl_scans(all.size());
  std::size_t points = 0;
  for (std::size_t i = 0; i < all.size(); ++i) {
    for (const auto& p : all[i]->scan.points) {
      SCPointType q;
      q.x = p.x();
      q.y = p.y();
      q.z = p.z();
      q.intensity = 0;
      pcl_scans[i].push_back(q);
    }
    points += all[i]->scan.points.size();
  }
  std::fprintf(stderr, "%zu map scans, %zu query scans, %.0f points per scan on average\n", db.size(), qs.size(),
               static_cast<double>(points) / static_cast<double>(all.size()));

  struct Method {
    std::string name;
    std::unique_ptr<DescriptorExtractor> ex;  // null: the peer
    std::vector<double> times_ms;
    std::vector<Descriptor> desc;              // radiomap, round 0
    std::vector<Eigen::MatrixXd> sc, ringkey;  // peer, round 0
  };
  std::vector<Method> methods;
  for (const auto& n : names)
    methods.push_back(
        {"radiomap " + n, make_extractor(n, model, n == "fourier" ? fourier_params : ""), {}, {}, {}, {}});
  methods.push_back({"Scan Context (irapkaist, C++ module)", nullptr, {}, {}, {}, {}});
  SCManager sc;

  for (int round = 0; round < rounds; ++round) {
    for (std::size_t i = 0; i < all.size(); ++i) {
      for (std::size_t k = 0; k < methods.size(); ++k) {
        Method& m = methods[(k + static_cast<std::size_t>(round)) % methods.size()];
        if (m.ex) {
          const auto t0 = Clock::now();
          Descriptor d = m.ex->extract(m.ex->project(all[i]->scan));
          m.times_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
          if (round == 0) m.desc.push_back(d);
        } else {
          const auto t0 = Clock::now();
          Eigen::MatrixXd desc = sc.makeScancontext(pcl_scans[i]);
          Eigen::MatrixXd ring = sc.makeRingkeyFromScancontext(desc);
          Eigen::MatrixXd sector = sc.makeSectorkeyFromScancontext(desc);
          m.times_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
          if (round == 0) {
            m.sc.push_back(desc);
            m.ringkey.push_back(ring);
          }
          (void)sector;
        }
      }
    }
    std::fprintf(stderr, "round %d/%d\n", round + 1, rounds);
  }

  if (!dump_dir.empty()) {
    auto wr = [&](const std::string& f, const void* p, std::size_t n) {
      const std::string path = dump_dir + "/" + f;
      FILE* fp = std::fopen(path.c_str(), "ab");
      const bool ok = fp != nullptr && std::fwrite(p, 1, n, fp) == n;
      if (fp == nullptr || std::fclose(fp) != 0 || !ok) {
        std::fprintf(stderr, "peer_descriptor: cannot append to %s\n", path.c_str());
        std::exit(3);
      }
    };
    for (const auto* x : all) {
      const Eigen::Vector3d t = x->T_map_robot_gt.translation();
      wr("pos.f64", t.data(), sizeof(double) * 3);
    }
    for (const Method& m : methods)
      if (m.ex) {
        for (const auto& d : m.desc) {
          wr(m.ex->name() + "_q.f32", d.q.data(), sizeof(float) * 64);
          wr(m.ex->name() + "_w.f32", d.w.data(), sizeof(float) * 64);
          if (!d.code.empty()) wr(m.ex->name() + "_code.f32", d.code.data(), sizeof(float) * d.code.size());
        }
      }
  }
  // Accuracy.
  auto correct = [&](std::size_t q, std::size_t d) {
    return (qs[q].T_map_robot_gt.translation() - db[d].T_map_robot_gt.translation()).head<2>().norm() <= radius;
  };
  nlohmann::json out = {{"map_run", map_run},
                        {"query_run", query_run},
                        {"model", model_name},
                        {"map_scans", db.size()},
                        {"query_scans", qs.size()},
                        {"rounds", rounds},
                        {"mean_points_per_scan", static_cast<double>(points) / static_cast<double>(all.size())},
                        {"methods", nlohmann::json::array()}};
  const double peer_ms = median(methods.back().times_ms, 0.0);
  std::printf("| method | median ms per scan | ratio (Scan Context / method) | top-1 recall | top-5 recall |\n");
  std::printf("|---|---|---|---|---|\n");
  for (Method& m : methods) {
    int top1 = 0, top5 = 0;
    if (m.ex) {
      std::vector<DescriptorVector> q;
      for (std::size_t d = 0; d < db.size(); ++d) q.push_back(m.desc[d].q);
      const reloc::PlaceIndex index(q);
      for (std::size_t i = 0; i < qs.size(); ++i) {
        // A two-stage extractor: the tree's first rerank_candidates() re-ranked by compare(), as the relocalizer.
        const Descriptor& qd = m.desc[db.size() + i];
        const std::size_t rk = m.ex->rerank_candidates();
        auto knn = index.knn(qd.q, std::max<std::size_t>(5, rk));
        if (rk > 0) {
          std::vector<std::pair<double, std::size_t>> ranked;
          for (std::size_t c = 0; c < std::min(rk, knn.size()); ++c)
            ranked.push_back({m.ex->rerank_distance(m.desc[knn[c].index], qd), knn[c].index});
          std::stable_sort(ranked.begin(), ranked.end(),
                           [](const auto& a, const auto& b) { return a.first < b.first; });
          for (std::size_t c = 0; c < ranked.size(); ++c) knn[c].index = ranked[c].second;
        }
        knn.resize(std::min<std::size_t>(5, knn.size()));
        top1 += !knn.empty() && correct(i, knn[0].index);
        bool any = false;
        for (const auto& c : knn) any = any || correct(i, c.index);
        top5 += any;
      }
    } else {
      // The peer's two-stage search with its own structures and functions.
      KeyMat keys;
      for (std::size_t d = 0; d < db.size(); ++d) keys.push_back(eig2stdvec(m.ringkey[d]));
      InvKeyTree tree(sc.PC_NUM_RING, keys, 10);
      const int nc = std::min<int>(sc.NUM_CANDIDATES_FROM_TREE, static_cast<int>(db.size()));
      for (std::size_t i = 0; i < qs.size(); ++i) {
        std::vector<float> key = eig2stdvec(m.ringkey[db.size() + i]);
        std::vector<std::size_t> idx(static_cast<std::size_t>(nc));
        std::vector<float> d2(static_cast<std::size_t>(nc));
        nanoflann::KNNResultSet<float> rs(static_cast<std::size_t>(nc));
        rs.init(idx.data(), d2.data());
        tree.index->findNeighbors(rs, key.data(), nanoflann::SearchParams(10));
        std::vector<std::pair<double, std::size_t>> ranked;
        for (int c = 0; c < nc; ++c)
          ranked.push_back(
              {sc.distanceBtnScanContext(m.sc[db.size() + i], m.sc[idx[static_cast<std::size_t>(c)]]).first,
               idx[static_cast<std::size_t>(c)]});
        std::sort(ranked.begin(), ranked.end());
        top1 += !ranked.empty() && correct(i, ranked[0].second);
        bool any = false;
        for (std::size_t c = 0; c < std::min<std::size_t>(5, ranked.size()); ++c)
          any = any || correct(i, ranked[c].second);
        top5 += any;
      }
    }
    const double med = median(m.times_ms, 0.0);
    const double r1 = static_cast<double>(top1) / static_cast<double>(qs.size());
    const double r5 = static_cast<double>(top5) / static_cast<double>(qs.size());
    std::printf("| %s | %.3f | %.2f | %.1f %% | %.1f %% |\n", m.name.c_str(), med, peer_ms / med, 100 * r1, 100 * r5);
    out["methods"].push_back({{"name", m.name},
                              {"median_ms", med},
                              {"ratio_peer_over_method", peer_ms / med},
                              {"top1_recall", r1},
                              {"top5_recall", r5}});
  }
  if (!json_out.empty()) io::write_file_atomic(json_out, out.dump(1));  // throws IoError naming the file
  return 0;
}
