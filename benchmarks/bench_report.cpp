// Cost of writing the survey report (HTML + PDF + JSON) and of the check's threshold logic and JUnit XML, on
// synthetic inputs of realistic size: 500 APs, 10 figures of 1280x720, and evaluations of 100 .. 10000 queries.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "radiomap/check/check.hpp"
#include "radiomap/maps/store.hpp"
#include "radiomap/render/offscreen.hpp"
#include "radiomap/report/report.hpp"

namespace fs = std::filesystem;
using namespace radiomap;

namespace {

fs::path bench_dir() {
  static const fs::path d = [] {
    const fs::path p = fs::temp_directory_path() / ("radiomap_bench_report_" + std::to_string(::getpid()));
    fs::create_directories(p);
    return p;
  }();
  return d;
}

std::string png(const std::string& name, int w, int h) {
  render::Image img;
  img.width = w;
  img.height = h;
  img.pixels.resize(std::size_t(w) * h * 3);
  for (std::size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = std::uint8_t((i * 7) % 251);
  const std::string p = (bench_dir() / name).string();
  render::write_png(p, img);
  return p;
}

nlohmann::json eval_doc(int n) {
  nlohmann::json q = nlohmann::json::array();
  for (int i = 0; i < n; ++i)
    q.push_back({{"index", i},
                 {"scan_file", "lidar/" + std::to_string(i) + ".pcd"},
                 {"fused", {{"error_m", (i % 7) * 1.3}, {"correct", i % 7 < 5}, {"branch", "intersection"}}},
                 {"registration", {{"converged", true}, {"translation_error_m", 0.1}, {"yaw_error_deg", 0.4}}},
                 {"time_ms", 10.0 + i % 13}});
  nlohmann::json mode = {{"recall_at", nlohmann::json::array({0.7, 0.8})}, {"top1_recall", 0.7}, {"mean_error_m", 3.0}};
  return {{"modes", {{"lidar", mode}, {"wifi", mode}, {"fused", mode}}},
          {"registration", {{"converged_fraction", 1.0}}},
          {"queries", q}};
}

void BM_WriteReportFiles(benchmark::State& state) {
  report::SurveySummary s;
  std::vector<maps::ApInfo> aps(std::size_t(state.range(0)));
  for (std::size_t i = 0; i < aps.size(); ++i) {
    aps[i].mac = 0x020000000000ULL + i;
    aps[i].ssid = "net-" + std::to_string(i % 40);
    aps[i].strongest_rssi_dbm = -40 - int(i % 50);
    aps[i].position_valid = true;
  }
  report::ReportFigures f;
  for (int i = 0; i < 10; ++i) f.heatmaps.push_back({png("f" + std::to_string(i) + ".png", 1280, 720), "figure"});
  f.gaps_listed = true;
  const auto doc = report::build_report_document(s, aps, nullptr, f, report::ReportConfig{});
  const fs::path out = bench_dir() / "out";
  fs::create_directories(out);
  int pages = 0;
  for (auto _ : state) pages = report::write_report_files(doc, out.string()).pdf_pages;
  state.counters["pdf_pages"] = pages;
}
BENCHMARK(BM_WriteReportFiles)->Arg(50)->Arg(500)->Unit(benchmark::kMillisecond);

void BM_CheckAndJUnit(benchmark::State& state) {
  const auto doc = eval_doc(int(state.range(0)));
  const auto thr = check::parse_thresholds(
      R"({"min_recall_at_1": {"fused": 0.5}, "max_registration_error_m": 0.5, "max_query_time_ms": 100})", "t");
  for (auto _ : state) {
    const auto r = check::run_check(doc, thr, check::CheckConfig{}, "eval.json");
    benchmark::DoNotOptimize(check::to_junit_xml(r));
    benchmark::DoNotOptimize(check::to_summary_json(r));
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_CheckAndJUnit)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
