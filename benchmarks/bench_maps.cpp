// Benchmarks of `radiomap build` (issue 4): wall time, per-stage times and peak memory (max RSS of a child process
// that runs exactly one build), on synthetic corridor surveys of growing length and, when RADIOMAP_BENCH_SURVEYS
// names simulated runs (colon-separated run directories of `radiomap simulate`), on those.
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../tests/maps/fixture.hpp"
#include "radiomap/io/text.hpp"
#include "radiomap/maps/build.hpp"

namespace fs = std::filesystem;

namespace {

fs::path bench_root() {
  static const fs::path d = [] {
    const fs::path p = fs::temp_directory_path() / ("radiomap_bench_maps_" + std::to_string(::getpid()));
    fs::create_directories(p);
    return p;
  }();
  return d;
}

/// Builds in a forked child; returns its max RSS [MiB] and fills the stage times from the manifest.
double build_in_child(const radiomap::maps::BuildRequest& req, benchmark::State& state) {
  fs::remove_all(req.out_dir);
  const pid_t pid = ::fork();
  if (pid == 0) {
    try {
      radiomap::maps::build_store(req);
      ::_exit(0);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "build failed: %s\n", e.what());
      ::_exit(1);
    }
  }
  int status = 0;
  struct rusage ru {};
  ::wait4(pid, &status, 0, &ru);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    state.SkipWithError("build failed");
    return 0;
  }
  const auto m = nlohmann::json::parse(radiomap::io::read_file(req.out_dir + "/manifest.json"));
  for (auto it = m["timing"]["session_0"].begin(); it != m["timing"]["session_0"].end(); ++it)
    state.counters["s_" + it.key()] = it.value().get<double>();
  state.counters["keyframes"] = m["counts"]["keyframes"].get<double>();
  state.counters["map_points"] = m["counts"]["map_points"].get<double>();
  return static_cast<double>(ru.ru_maxrss) / 1024.0;
}

void run_build(benchmark::State& state, const radiomap::maps::BuildRequest& req) {
  double peak = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    peak = std::max(peak, build_in_child(req, state));
    state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  state.counters["peak_MiB"] = peak;
}

// Synthetic corridor (tests/maps/fixture.hpp): 8 x 120 LiDAR, 1 m/s, 10 Hz; length = frames / 10 metres.
void BM_BuildSyntheticCorridor(benchmark::State& state) {
  const int frames = static_cast<int>(state.range(0));
  const fs::path dir = bench_root() / ("synthetic_" + std::to_string(frames));
  static std::map<int, fixture::Survey> surveys;
  if (!surveys.count(frames)) surveys[frames] = fixture::write_survey(dir.string(), frames);
  const auto& s = surveys[frames];
  radiomap::maps::BuildRequest req;
  req.input.trajectory = s.trajectory;
  req.input.scans_dir = s.scans;
  req.input.wifi = {s.wifi};
  req.out_dir = (dir / "store").string();
  run_build(state, req);
  state.counters["length_m"] = frames / 10.0;
}
BENCHMARK(BM_BuildSyntheticCorridor)
    ->Arg(500)
    ->Arg(1000)
    ->Arg(2000)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

// Simulated runs named in RADIOMAP_BENCH_SURVEYS (e.g. corridors/run0:corridors_half/run0).
void BM_BuildSimulatedRun(benchmark::State& state, std::string run_dir) {
  radiomap::maps::BuildRequest req;
  req.input.trajectory = run_dir + "/trajectory_estimate.tum";
  req.input.scans_dir = run_dir + "/lidar";
  req.input.wifi = {run_dir + "/wifi.log"};
  req.out_dir = (bench_root() / ("sim_" + std::to_string(std::hash<std::string>{}(run_dir)))).string();
  run_build(state, req);
}

const bool kRegistered = [] {
  const char* env = std::getenv("RADIOMAP_BENCH_SURVEYS");
  if (!env) return false;
  std::stringstream ss(env);
  std::string run;
  while (std::getline(ss, run, ':'))
    if (!run.empty())
      benchmark::RegisterBenchmark(("BM_BuildSimulatedRun/" + run).c_str(), BM_BuildSimulatedRun, run)
          ->UseManualTime()
          ->Unit(benchmark::kMillisecond)
          ->Iterations(1);
  return true;
}();

}  // namespace

BENCHMARK_MAIN();
