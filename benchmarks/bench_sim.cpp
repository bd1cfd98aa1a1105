// Seconds to simulate the example sites (issue 3 target: corridors, every 10 Hz frame of both runs, < 60 s on
// two cores), and the cost of one LiDAR sweep.
//   bench_sim --benchmark_filter=...   (results: docs/benchmarks/sim.md)
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <thread>

#include "radiomap/sim/simulate.hpp"

using namespace radiomap;
using namespace radiomap::sim;

namespace {
Site example(const std::string& name) {
  return load_site(std::string(RADIOMAP_SOURCE_DIR) + "/examples/sites/" + name + ".json");
}

void sweep(benchmark::State& state, const std::string& site_name) {
  const SiteSimulator sim(example(site_name), 1);
  const RunTracks tr = sim.tracks(0);
  std::size_t frame = 0, points = 0;
  for (auto _ : state) {
    frame = (frame + 37) % tr.ground_truth.size();
    const LidarScan scan = sim.frame(0, tr.ground_truth[frame], frame);
    points += scan.points.size();
    benchmark::DoNotOptimize(scan.points.data());
  }
  state.counters["rays/s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * sim.site().runs[0].lidar.rings * sim.site().runs[0].lidar.azimuth_bins,
      benchmark::Counter::kIsRate);
  state.counters["points/sweep"] = static_cast<double>(points) / static_cast<double>(state.iterations());
}

// Every 10 Hz frame of every run, in memory (the frames are cast and dropped), on `threads` threads.
void site_in_memory(benchmark::State& state, const std::string& site_name) {
  const Site site = example(site_name);
  const unsigned threads = static_cast<unsigned>(state.range(0));
  std::size_t frames = 0;
  for (auto _ : state) {
    const SiteSimulator sim(site, 1);
    std::atomic<std::size_t> points{0};
    for (std::size_t r = 0; r < site.runs.size(); ++r) {
      const RunTracks tr = sim.tracks(r);
      sim.frames(r, tr.ground_truth, 1, threads, [&](std::size_t, const LidarScan& s) { points += s.points.size(); });
      frames += tr.ground_truth.size();
    }
    benchmark::DoNotOptimize(points.load());
  }
  state.counters["frames"] = static_cast<double>(frames) / static_cast<double>(state.iterations());
}

// The whole `radiomap simulate` pipeline into a temporary folder (PCD files), every `stride`-th frame.
void site_to_disk(benchmark::State& state, const std::string& site_name) {
  const Site site = example(site_name);
  const auto dir = std::filesystem::temp_directory_path() / ("radiomap_bench_sim_" + std::to_string(::getpid()));
  std::size_t files = 0;
  for (auto _ : state) {
    std::filesystem::remove_all(dir);
    SimulationOptions opt;
    opt.seed = 1;
    opt.lidar_stride = static_cast<int>(state.range(0));
    const SimulationResult res = simulate_site(site, dir.string(), opt);
    for (const auto& r : res.runs) files += r.frames_written;
  }
  std::filesystem::remove_all(dir);
  state.counters["files"] = static_cast<double>(files) / static_cast<double>(state.iterations());
}
}  // namespace

BENCHMARK_CAPTURE(sweep, corridors_vlp16, std::string("corridors"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(sweep, mine_os1, std::string("mine"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(site_in_memory, corridors, std::string("corridors"))
    ->Arg(1)
    ->Arg(2)
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kSecond);
BENCHMARK_CAPTURE(site_in_memory, mine, std::string("mine"))
    ->Arg(2)
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kSecond);
BENCHMARK_CAPTURE(site_to_disk, corridors, std::string("corridors"))
    ->Arg(1)
    ->Arg(5)
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kSecond);
BENCHMARK_CAPTURE(site_to_disk, mine, std::string("mine"))
    ->Arg(1)
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kSecond);

BENCHMARK_MAIN();
