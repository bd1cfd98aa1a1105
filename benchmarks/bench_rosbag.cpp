// Import throughput of a ROS 1 bag beside the rate `cat BAG > /dev/null` reads it at (issue 13: >= 50 %).
// The bag: the corridors example site's run0 (seed 1, every 10th 10 Hz frame: 454 VLP-16 Hi-Res clouds, 4531
// odometry and ground-truth poses, 313 Wi-Fi scans, 258 MB uncompressed), made by simulate_site + export_run_bag
// (what `radiomap simulate --bag` does) once per process.
//   bench_rosbag --benchmark_enable_random_interleaving=true --benchmark_repetitions=5
// "cold" variants drop the page cache before each iteration (needs root: /proc/sys/vm/drop_caches; skipped
// otherwise), so that cat reads the disk, as the comparison means. Results: docs/benchmarks/rosbag.md.
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <system_error>
#include <vector>

#include "radiomap/rosbag/export.hpp"
#include "radiomap/rosbag/import.hpp"
#include "radiomap/sim/simulate.hpp"

namespace fs = std::filesystem;
using namespace radiomap;

namespace {

/// The benchmark's scratch folder (the simulated run, its bag, the import), removed when the process exits.
const fs::path& work() {
  struct Dir {
    fs::path path;
    ~Dir() {
      std::error_code ec;
      fs::remove_all(path, ec);
    }
  };
  static const Dir d{[] {
    const fs::path p = fs::temp_directory_path() / ("radiomap_bench_rosbag_" + std::to_string(::getpid()));
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
  }()};
  return d.path;
}

const fs::path& bag() {
  static const fs::path b = [] {
    const sim::Site site = sim::load_site(std::string(RADIOMAP_SOURCE_DIR) + "/examples/sites/corridors.json");
    sim::SimulationOptions o;
    o.runs = {"run0"};
    o.lidar_stride = 10;
    sim::simulate_site(site, (work() / "sim").string(), o);
    const fs::path p = work() / "run0.bag";
    rosbag::export_run_bag((work() / "sim" / "run0").string(), p.string());
    return p;
  }();
  return b;
}

bool drop_caches() {
  ::sync();
  std::ofstream f("/proc/sys/vm/drop_caches");
  if (!f) return false;
  f << "3\n";
  return static_cast<bool>(f.flush());
}

/// What `cat BAG > /dev/null` does: read(2) into a 128 KiB buffer to the end.
std::uint64_t cat(const fs::path& p) {
  const int fd = ::open(p.c_str(), O_RDONLY);
  std::vector<char> buf(128 * 1024);
  std::uint64_t n = 0;
  for (ssize_t r; (r = ::read(fd, buf.data(), buf.size())) > 0;) n += static_cast<std::uint64_t>(r);
  ::close(fd);
  return n;
}

void BM_Cat(benchmark::State& state) {
  const bool cold = state.range(0) != 0;
  const fs::path& b = bag();
  for (auto _ : state) {
    if (cold) {
      state.PauseTiming();
      if (!drop_caches()) {
        state.SkipWithError("cannot drop the page cache (not root?)");
        break;
      }
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(cat(b));
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * fs::file_size(b)));
}

void BM_Import(benchmark::State& state) {
  const bool cold = state.range(0) != 0;
  const fs::path& b = bag();
  const fs::path out = work() / "imported";
  rosbag::BagImportOptions o;
  o.force = true;
  for (auto _ : state) {
    state.PauseTiming();
    fs::remove_all(out);
    if (cold && !drop_caches()) {
      state.SkipWithError("cannot drop the page cache (not root?)");
      break;
    }
    state.ResumeTiming();
    const auto r = rosbag::import_bag(b.string(), out.string(), o);
    benchmark::DoNotOptimize(r.points);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * fs::file_size(b)));
}

// Both run warm (cold:0) and with the page cache dropped first (cold:1). CPU = the process's CPU time (both
// threads, user + system), a figure the machine's other load does not inflate.
void warm_and_cold(benchmark::internal::Benchmark* b) {
  b->ArgName("cold")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();
}

}  // namespace

BENCHMARK(BM_Cat)->Apply(warm_and_cold);
BENCHMARK(BM_Import)->Apply(warm_and_cold);
BENCHMARK_MAIN();
