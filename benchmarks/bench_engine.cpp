// Engine benchmarks (issue 5): descriptor extraction (16 / 32 rings), Wi-Fi query (inverted index vs the paper's
// dense scorer) at 1k..1M fingerprints, GICP, one whole query. Fixtures are synthetic and seeded.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <memory>
#include <random>

#include "../tests/engine/synthetic.hpp"
#include "radiomap/angles.hpp"
#include "radiomap/descriptor.hpp"
#include "radiomap/reloc/registration.hpp"
#include "radiomap/reloc/relocalizer.hpp"
#include "radiomap/reloc/wifi.hpp"
#include "radiomap/voxel.hpp"

namespace {

using namespace radiomap;

using test::pose;

void BM_Descriptor(benchmark::State& state, LidarModel model) {
  const test::Scene scene;
  const LidarScan scan = test::cast_scan(scene, model, 1.0, 0.5, 0.3);
  const auto ex = make_extractor("fourier", model);
  for (auto _ : state) benchmark::DoNotOptimize(ex->extract(scan));
  state.counters["points"] = static_cast<double>(scan.points.size());
}
BENCHMARK_CAPTURE(BM_Descriptor, vlp16_1800cols, LidarModel::vlp16_hires())->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Descriptor, os1_32_1024cols, LidarModel::os1_32())->Unit(benchmark::kMicrosecond);

// The fourier descriptor's second stage: compare() of one query against 80 keyframes (one query's re-ranking), on
// the profiles of scans cast 1 m apart in the synthetic scene.
void BM_FourierRerank80(benchmark::State& state) {
  const LidarModel model = LidarModel::vlp16_hires();
  const test::Scene scene;
  const auto ex = make_extractor("fourier", model);
  std::vector<Descriptor> refs;
  for (int i = 0; i < 80; ++i)
    refs.push_back(ex->extract(test::cast_scan(scene, model, -10.0 + 0.3 * i, 0.5, 0.1 * i)));
  const Descriptor q = ex->extract(test::cast_scan(scene, model, 1.0, 0.5, 0.3));
  for (auto _ : state) {
    double sum = 0.0;
    for (const auto& r : refs) sum += ex->rerank_distance(r, q);
    benchmark::DoNotOptimize(sum);
  }
}
BENCHMARK(BM_FourierRerank80)->Unit(benchmark::kMicrosecond);

// A radio map of n fingerprints, one per 4 m^2 on a square site, APs on a 25 m grid; each fingerprint hears the
// 9 APs of its 3x3 grid neighbourhood (log-distance path loss + 4 dB noise).
struct Radio {
  std::vector<Fingerprint> fps;
  std::vector<WifiScan> queries;
};
const Radio& radio(std::size_t n) {
  static std::map<std::size_t, std::unique_ptr<Radio>> cache;
  auto& r = cache[n];
  if (r) return *r;
  r = std::make_unique<Radio>();
  std::mt19937_64 rng(42);
  const double side = std::sqrt(4.0 * static_cast<double>(n));
  const long grid = static_cast<long>(side / 25.0) + 2;
  auto scan_at = [&](double x, double y) {
    WifiScan s;
    const long gx = static_cast<long>(x / 25.0), gy = static_cast<long>(y / 25.0);
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy) {
        const long ax = gx + dx, ay = gy + dy;
        if (ax < 0 || ay < 0) continue;
        const double d = std::max(1.0, std::hypot(x - 25.0 * ax, y - 25.0 * ay));
        ApReading a;
        a.mac = static_cast<Mac>(ax * grid + ay + 1);
        a.rssi_dbm = static_cast<int>(-30 - 25 * std::log10(d) + static_cast<double>(rng() % 9) - 4.0);
        s.readings.push_back(a);
      }
    return s;
  };
  r->fps.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double x = static_cast<double>(rng() % 1000000) / 1e6 * side,
                 y = static_cast<double>(rng() % 1000000) / 1e6 * side;
    Fingerprint f;
    f.position_map = Eigen::Vector3d(x, y, 0);
    f.readings = scan_at(x, y).readings;
    r->fps.push_back(std::move(f));
  }
  for (int q = 0; q < 64; ++q)
    r->queries.push_back(
        scan_at(static_cast<double>(rng() % 1000) / 1000 * side, static_cast<double>(rng() % 1000) / 1000 * side));
  return *r;
}

void BM_WifiQuery(benchmark::State& state, const std::string& scorer, bool dense) {
  const std::size_t n = static_cast<std::size_t>(state.range(0));
  const Radio& r = radio(n);
  reloc::WifiConfig cfg;
  cfg.scorer = scorer;
  const reloc::WifiIndex index(r.fps, cfg);
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& q = r.queries[i++ % r.queries.size()];
    benchmark::DoNotOptimize(dense ? index.query_dense(q, 10) : index.query(q, 10));
  }
}
BENCHMARK_CAPTURE(BM_WifiQuery, paper_inverted, "paper", false)
    ->RangeMultiplier(10)
    ->Range(1000, 1000000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_WifiQuery, paper_dense, "paper", true)
    ->RangeMultiplier(10)
    ->Range(1000, 1000000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_WifiQuery, sorensen_inverted, "sorensen", false)
    ->RangeMultiplier(10)
    ->Range(1000, 1000000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_WifiQuery, sorensen_dense, "sorensen", true)
    ->RangeMultiplier(10)
    ->Range(1000, 100000)
    ->Unit(benchmark::kMicrosecond);

struct World {
  test::Scene scene;
  LidarModel model = LidarModel::vlp16_hires();
  reloc::MapData map;
  World() {
    map.lidar_model = model;
    const auto ex = make_extractor("fourier", model);
    for (double x = -10; x <= 13.5; x += 1.5)
      for (double y : {-2.0, 2.0, 6.0}) {
        const Eigen::Isometry3d T = pose(x, y, 0.2 * x);
        const LidarScan s = test::cast_scan(scene, model, x, y, 0.2 * x);
        map.keyframe_poses.push_back(T);
        map.descriptors.push_back(ex->extract(s));
        for (std::size_t i = 0; i < s.points.size(); i += 2) map.map_cloud.push_back(T.cast<float>() * s.points[i]);
        Fingerprint f;
        f.position_map = T.translation();
        for (int a = 0; a < 6; ++a) {
          ApReading r;
          r.mac = static_cast<Mac>(a + 1);
          r.rssi_dbm = static_cast<int>(-40 - 2 * std::abs(x - 4 * a) - std::abs(y));
          f.readings.push_back(r);
        }
        map.fingerprints.push_back(f);
      }
  }
};

void BM_Gicp(benchmark::State& state) {
  const World w;
  const LidarScan scan = test::cast_scan(w.scene, w.model, 0.7, 1.8, 0.4);
  const reloc::RegistrationConfig cfg;
  const reloc::RegistrationTarget target(w.map.map_cloud, cfg);  // once per map, as the Relocalizer builds it
  const Eigen::Isometry3d guess = pose(0.7, 1.8, 0.4) * pose(0.5, 0, 10 * kPi / 180);
  for (auto _ : state) benchmark::DoNotOptimize(reloc::register_scan(scan.points, target, guess, cfg));
  state.counters["map_points"] = static_cast<double>(target.size());
  state.counters["scan_points"] = static_cast<double>(scan.points.size());
}
BENCHMARK(BM_Gicp)->Unit(benchmark::kMillisecond);

// The verification step alone: correlative scan matching around 5 candidates (keyframes 1.5-3 m from the query).
void BM_ScanMatchVerification(benchmark::State& state) {
  const World w;
  const reloc::ScanMatcher matcher(w.map.map_cloud, reloc::ScanMatchConfig{});
  const LidarScan scan = test::cast_scan(w.scene, w.model, 0.7, 1.8, 0.4);
  std::vector<reloc::ScanMatchSeed> seeds;
  for (const auto& [x, y] : std::vector<std::pair<double, double>>{{-0.5, 2}, {1, 2}, {2.5, 2}, {1, -2}, {-2, 2}})
    seeds.push_back({pose(x, y, 0.4 + 0.02)});
  reloc::ScanMatchResult r;
  for (auto _ : state) {
    r = matcher.match(scan.points, seeds);
    benchmark::DoNotOptimize(r);
  }
  state.counters["query_points"] = static_cast<double>(r.query_points);
  state.counters["poses_scored"] = static_cast<double>(r.poses_scored);
}
BENCHMARK(BM_ScanMatchVerification)->Unit(benchmark::kMillisecond);

void BM_WholeQuery(benchmark::State& state) {
  const World w;
  reloc::RelocConfig cfg;
  cfg.run_verification = state.range(0) != 0;
  const reloc::Relocalizer engine(w.map, cfg);
  const LidarScan scan = test::cast_scan(w.scene, w.model, 0.7, 1.8, 0.4);
  WifiScan wifi;
  wifi.readings = w.map.fingerprints[20].readings;
  for (auto _ : state) benchmark::DoNotOptimize(engine.query(scan, wifi));
}
BENCHMARK(BM_WholeQuery)->ArgName("verification")->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

// The verification's local radio term for one query: local_radio_disagreement_db() at 16 matched places (K_f's
// first 10 and the extra seeds), through the engine's FingerprintGrid (grid:1) or a pass over every fingerprint
// (grid:0), against a map of N fingerprints spread over a site scaled to keep one fingerprint
// per 20 m^2 (a scan every 3 m along aisles 6 m apart), 5 of 13 APs heard each; the query hears 4.
void BM_LocalRadio(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const bool use_grid = state.range(1) != 0;
  const double side = std::sqrt(20.0 * static_cast<double>(n));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> pos(0.0, side), rssi(-95.0, -35.0);
  std::uniform_int_distribution<int> ap(0, 12);
  std::vector<Fingerprint> fps(n);
  for (auto& f : fps) {
    f.position_map = {pos(rng), pos(rng), 0.0};
    for (int k = 0; k < 5; ++k) {
      ApReading a;
      a.mac = static_cast<Mac>(ap(rng));
      a.rssi_dbm = static_cast<int>(rssi(rng));
      f.readings.push_back(a);
    }
  }
  WifiScan scan;
  for (int k = 0; k < 4; ++k) {
    ApReading a;
    a.mac = static_cast<Mac>(k * 3);
    a.rssi_dbm = static_cast<int>(rssi(rng));
    scan.readings.push_back(a);
  }
  std::vector<Eigen::Vector3d> places;
  for (int i = 0; i < 16; ++i) places.emplace_back(pos(rng), pos(rng), 0.0);
  const reloc::FingerprintGrid grid(fps, 3.0);
  const double inf = std::numeric_limits<double>::infinity();
  std::size_t with = 0;
  for (auto _ : state) {
    with = 0;
    for (const auto& p : places)
      with += reloc::local_radio_disagreement_db(scan, fps, p, 3.0, 25.0, inf, use_grid ? &grid : nullptr).has_value();
    benchmark::DoNotOptimize(with);
  }
  state.counters["places_with_radio"] = static_cast<double>(with);
}
BENCHMARK(BM_LocalRadio)
    ->ArgNames({"fingerprints", "grid"})
    ->ArgsProduct({{1000, 10000, 100000, 1000000}, {0, 1}})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
