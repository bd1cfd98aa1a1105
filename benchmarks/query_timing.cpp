// The whole query on a real store: every query of a run, R interleaved rounds, the median wall time of each
// stage (the engine's StageTimes) and the median CPU time of the whole query (this thread's CPU clock: on a
// shared machine the wall clock also counts the time other processes held the core).
//
//   query_timing STORE RUN [--stride N] [--rounds R]
//
// Same engine configuration as `radiomap eval` / `radiomap query` (RelocConfig defaults). The Relocalizer is
// built once (its construction time is printed separately).
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "radiomap/eval/queries.hpp"
#include "radiomap/eval/store_binding.hpp"
#include "radiomap/maps/store.hpp"
#include "radiomap/reloc/relocalizer.hpp"
#include "radiomap/statistics.hpp"

using namespace radiomap;

namespace {

double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s STORE RUN [--stride N] [--rounds R]\n", argv[0]);
    return 2;
  }
  int stride = 1, rounds = 5;
  for (int i = 3; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--stride") {
      stride = std::stoi(argv[i + 1]);
    } else if (a == "--rounds") {
      rounds = std::stoi(argv[i + 1]);
    } else {
      std::fprintf(stderr, "unknown option %s\n", a.c_str());
      return 2;
    }
  }
  const maps::Store store = maps::Store::open(argv[1]);
  const auto queries = eval::load_queries(argv[2], stride);
  const auto t0 = std::chrono::steady_clock::now();
  const reloc::Relocalizer engine(eval::map_data_from_store(store), reloc::RelocConfig());
  const double build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::vector<double> total, cpu, desc, lidar, wifi, sel, ver, reg;
  for (int round = 0; round < rounds; ++round)
    for (const auto& q : queries) {
      const double c0 = thread_cpu_ms();
      const reloc::QueryResult r = engine.query(q.scan, q.wifi);
      cpu.push_back(thread_cpu_ms() - c0);
      total.push_back(r.time_ms.total);
      desc.push_back(r.time_ms.descriptor);
      lidar.push_back(r.time_ms.lidar_search);
      wifi.push_back(r.time_ms.wifi_search);
      sel.push_back(r.time_ms.selection);
      ver.push_back(r.time_ms.verification);
      reg.push_back(r.time_ms.registration);
    }
  std::printf("%zu queries x %d rounds; Relocalizer built in %.0f ms\n", queries.size(), rounds, build_ms);
  std::printf(
      "| whole query (wall) | whole query (CPU) | descriptor | LiDAR search | Wi-Fi search | selection | "
      "verification | registration |\n|---|---|---|---|---|---|---|---|\n");
  std::printf("| %.2f ms | %.2f ms | %.2f | %.3f | %.3f | %.3f | %.2f | %.2f |\n", median(total, 0.0), median(cpu, 0.0),
              median(desc, 0.0), median(lidar, 0.0), median(wifi, 0.0), median(sel, 0.0), median(ver, 0.0),
              median(reg, 0.0));
  return 0;
}
