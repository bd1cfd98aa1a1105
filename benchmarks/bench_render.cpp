// Time of each `radiomap render` kind on the mine site (examples/sites/mine.json): the simulator's run0 gives the
// survey trajectory and the Wi-Fi fingerprints (positions = ground truth at each scan); the map cloud is the site's
// walls sampled every 0.1 m along and 0.1 m up from floor to ceiling (about the density of a 0.1 m voxel map).
// Memory: run one benchmark per process and read the peak RSS (docs/benchmarks/render.md has the commands).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "radiomap/render/views.hpp"
#include "radiomap/sim/geometry.hpp"
#include "radiomap/sim/simulate.hpp"
#include "radiomap/sim/site.hpp"

using namespace radiomap;
using namespace radiomap::render;

namespace {

struct MineData {
  SiteData site;  // free space empty: computed from the cloud by the heatmap benchmarks that include it
  FreeSpaceGrid free_space;
  std::string out_dir;
  std::string eval_json;
  std::string query_json;
};

const MineData& mine() {
  static const MineData data = [] {
    MineData d;
    const sim::Site site = sim::load_site(std::string(RADIOMAP_SOURCE_DIR) + "/examples/sites/mine.json");
    const sim::SiteSimulator simulator(site, 1);
    const sim::RunTracks tracks = simulator.tracks(0);
    d.site.name = "mine";
    d.site.trajectory = tracks.ground_truth;
    for (std::size_t k = 0; k < tracks.wifi.size(); ++k) {
      Fingerprint f;
      f.stamp = tracks.wifi[k].scan.stamp;
      f.position_map = tracks.wifi_ground_truth[k].T_map_robot.translation();
      f.readings = tracks.wifi[k].scan.readings;
      d.site.fingerprints.push_back(f);
    }
    const auto& walls = simulator.caster().geometry().walls;
    for (const auto& w : walls) {
      const double len = (w.b - w.a).norm();
      for (double s = 0; s <= len; s += 0.1) {
        const Eigen::Vector2d p = w.a + (w.b - w.a) * (len > 0 ? s / len : 0.0);
        for (double z = 0; z <= 5.0; z += 0.1) d.site.map_cloud.emplace_back(p.x(), p.y(), z);
      }
    }
    for (const auto& ap : site.access_points) {
      ApMarker m;
      m.mac = ap.mac;
      m.label = ap.ssid;
      m.position_map = ap.position;
      d.site.aps.push_back(m);
    }
    FreeSpaceConfig fc;
    d.free_space = free_space_from_cloud(d.site.map_cloud, d.site.trajectory, fc);
    d.out_dir = (std::filesystem::temp_directory_path() / "radiomap_bench_render").string();
    std::filesystem::create_directories(d.out_dir);
    // An evaluation document: queries every 10th fingerprint, alternating correct / wrong, synthetic curves.
    nlohmann::json e;
    for (const char* m : {"lidar", "wifi", "fused"}) {
      nlohmann::json rec = nlohmann::json::array(), err = nlohmann::json::array();
      for (int n = 1; n <= 25; ++n) rec.push_back(0.8 + 0.007 * n);
      for (int k = 1; k <= 10; ++k)
        err.push_back({{"rank", k}, {"mean", 3.0 * k}, {"std", 2.0}, {"min", 0.3}, {"max", 9.0 * k}});
      e["modes"][m] = {{"recall_at", rec}, {"rank_error", err}};
    }
    e["queries"] = nlohmann::json::array();
    for (std::size_t k = 0; k < d.site.fingerprints.size(); k += 10) {
      const auto& p = d.site.fingerprints[k].position_map;
      e["queries"].push_back({{"gt_position", {p.x(), p.y(), p.z()}},
                              {"fused", {{"position", {p.x(), p.y(), p.z()}}, {"correct", (k / 10) % 7 != 0}}}});
    }
    d.eval_json = d.out_dir + "/eval.json";
    std::ofstream(d.eval_json) << e.dump();
    const auto& p = d.site.fingerprints[d.site.fingerprints.size() / 2].position_map;
    nlohmann::json q = e["queries"][0];
    q["gt_position"] = {p.x(), p.y(), p.z()};
    q["lidar_candidates"] = nlohmann::json::array();
    q["wifi_candidates"] = nlohmann::json::array();
    for (int k = 0; k < 10; ++k) {
      q["lidar_candidates"].push_back({{"keyframe", k}, {"position", {p.x() + 3 * k, p.y(), p.z()}}, {"score", 1.0}});
      q["wifi_candidates"].push_back({{"fingerprint", k}, {"position", {p.x() - 2 * k, p.y(), p.z()}}, {"score", 1.0}});
    }
    q["fused"] = {{"position", {p.x() + 0.5, p.y(), p.z()}}, {"branch", "intersection"}, {"correct", true}};
    d.query_json = q.dump();
    return d;
  }();
  return data;
}

SiteData with_free_space() {
  SiteData s = mine().site;
  s.free_space = mine().free_space;
  return s;
}

void counters(benchmark::State& state, const ViewResult& r) {
  state.counters["width_px"] = r.width;
  state.counters["height_px"] = r.height;
}

void BM_FreeSpaceFromCloud(benchmark::State& state) {
  const auto& m = mine();
  for (auto _ : state) {
    FreeSpaceConfig fc;
    auto g = free_space_from_cloud(m.site.map_cloud, m.site.trajectory, fc);
    benchmark::DoNotOptimize(g.cells.data());
    state.counters["cells"] = static_cast<double>(g.geometry.size());
    state.counters["free_cells"] = static_cast<double>(g.free_count());
  }
  state.counters["cloud_points"] = static_cast<double>(m.site.map_cloud.size());
  state.counters["fingerprints"] = static_cast<double>(m.site.fingerprints.size());
}

// The whole heatmap from the map cloud: free-space carving + interpolation + drawing + PNG.
void BM_HeatmapFromCloud(benchmark::State& state) {
  const SiteData s = mine().site;
  HeatmapOptions o;
  o.layer.interpolation.method = state.range(0) ? InterpolationMethod::Gp : InterpolationMethod::Idw;
  for (auto _ : state) counters(state, render_heatmap(s, o, mine().out_dir + "/heatmap_cloud.png"));
}

void BM_Heatmap(benchmark::State& state) {
  const SiteData s = with_free_space();
  HeatmapOptions o;
  o.layer.mode = static_cast<HeatmapMode>(state.range(0));
  o.layer.interpolation.method = state.range(1) ? InterpolationMethod::Gp : InterpolationMethod::Idw;
  o.layer.ap = "mine-net";
  for (auto _ : state) counters(state, render_heatmap(s, o, mine().out_dir + "/heatmap.png"));
}

void BM_Gaps(benchmark::State& state) {
  const SiteData s = with_free_space();
  GapOptions o;
  for (auto _ : state) counters(state, render_coverage_gaps(s, o, mine().out_dir + "/gaps.png"));
}

void BM_View3D(benchmark::State& state) {
  const SiteData s = mine().site;
  View3DOptions o;
  o.width = static_cast<int>(state.range(0));
  o.height = static_cast<int>(state.range(1));
  o.preset = static_cast<CameraPreset>(state.range(2));
  for (auto _ : state) counters(state, render_3d_view(s, o, mine().out_dir + "/view3d.png"));
  state.counters["points"] = static_cast<double>(s.map_cloud.size());
}

void BM_Overlay(benchmark::State& state) {
  const SiteData s = with_free_space();
  for (auto _ : state) counters(state, render_query_overlay(s, mine().query_json, mine().out_dir + "/overlay.png"));
}

void BM_EvalTrajectory(benchmark::State& state) {
  const SiteData s = with_free_space();
  for (auto _ : state) counters(state, render_eval_trajectory(s, mine().eval_json, mine().out_dir + "/traj.png"));
}

void BM_RecallChart(benchmark::State& state) {
  for (auto _ : state) counters(state, render_recall_chart(mine().eval_json, mine().out_dir + "/recall.png"));
}

void BM_ErrorChart(benchmark::State& state) {
  for (auto _ : state) counters(state, render_error_chart(mine().eval_json, mine().out_dir + "/errors.png"));
}

void BM_Correlation(benchmark::State& state) {
  const auto& fps = mine().site.fingerprints;
  WifiScan q;
  q.readings = fps[fps.size() / 3].readings;
  for (auto _ : state) {
    const std::size_t k = best_correlated_fingerprint(q, fps);
    counters(state, render_correlation_matrix(q, fps[k], {}, mine().out_dir + "/corr.png"));
  }
}

}  // namespace

BENCHMARK(BM_FreeSpaceFromCloud)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_HeatmapFromCloud)->ArgNames({"gp"})->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_Heatmap)
    ->ArgNames({"mode", "gp"})
    ->Args({int(HeatmapMode::Strongest), 0})
    ->Args({int(HeatmapMode::Strongest), 1})
    ->Args({int(HeatmapMode::Ap), 0})
    ->Args({int(HeatmapMode::Second), 0})
    ->Args({int(HeatmapMode::Count), 0})
    ->Args({int(HeatmapMode::Coverage), 0})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);
BENCHMARK(BM_Gaps)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_View3D)
    ->ArgNames({"w", "h", "preset"})
    ->Args({1920, 1080, int(CameraPreset::Oblique)})
    ->Args({1920, 1080, int(CameraPreset::Top)})
    ->Args({1920, 1080, int(CameraPreset::Follow)})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);
BENCHMARK(BM_Overlay)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_EvalTrajectory)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_RecallChart)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK(BM_ErrorChart)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK(BM_Correlation)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK_MAIN();
