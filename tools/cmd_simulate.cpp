// radiomap simulate: a site file -> survey folders in the formats real surveys come in (argument parsing only).
#include <cstdio>
#include <sstream>

#include "cli.hpp"
#include "radiomap/error.hpp"
#include "radiomap/sim/simulate.hpp"

namespace radiomap::cli {

void register_simulate(CLI::App& app, Registry& reg) {
  auto* sub = app.add_subcommand(
      "simulate",
      "Simulate surveys of a site file: every run's ground-truth and DLO-like estimated trajectories (TUM), "
      "10 Hz LiDAR frames (binary PCD or KITTI .bin) and ESP32 Wi-Fi logs, written to a new folder "
      "(layout: docs/simulator.md). Same site + seed = byte-identical output.");
  struct Args {
    std::string site;
    std::string out;
    std::uint64_t seed = 1;
    int stride = 1;
    std::vector<std::string> runs;
    bool force = false;
    unsigned threads = 0;
    std::string format = "pcd";
  };
  auto a = std::make_shared<Args>();
  sub->add_option("site", a->site, "Site file (JSON, see docs/simulator.md)")->required()->check(CLI::ExistingFile);
  sub->add_option("--out", a->out, "Output folder (must not exist unless --force)")->required();
  sub->add_option("--seed", a->seed, "Survey seed (noise, shadowing, drift)")->capture_default_str();
  sub->add_option("--lidar-stride", a->stride, "Write every K-th 10 Hz LiDAR frame (trajectories keep all)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_option("--runs", a->runs, "Runs to simulate, comma-separated (default: all)")->delimiter(',');
  sub->add_flag("--force", a->force, "Replace the output folder if it exists");
  sub->add_option("--threads", a->threads, "Worker threads for the LiDAR frames (0 = all cores)")
      ->capture_default_str();
  sub->add_option("--lidar-format", a->format, "LiDAR file format: pcd (binary PCD) or bin (KITTI)")
      ->capture_default_str()
      ->check(CLI::IsMember({"pcd", "bin"}));
  reg.add(sub, [a, &reg]() {
    const sim::Site site = sim::load_site(a->site);
    sim::SimulationOptions opt;
    opt.seed = a->seed;
    opt.lidar_stride = a->stride;
    opt.runs = a->runs;
    opt.force = a->force;
    opt.threads = a->threads;
    opt.lidar_format = a->format == "bin" ? sim::LidarFileFormat::kKittiBin : sim::LidarFileFormat::kPcd;
    opt.progress = stderr_progress(reg);
    const sim::SimulationResult res = sim::simulate_site(site, a->out, opt);
    std::printf("simulated site '%s' (%zu wall segments, %zu access points) into %s\n", site.name.c_str(), res.walls,
                site.access_points.size(), res.out_dir.c_str());
    for (const auto& r : res.runs)
      std::printf(
          "  %-8s %8.1f m %7.1f s  %6zu poses  %6zu LiDAR files  %5zu Wi-Fi scans  estimate drift %.2f m (max %.2f "
          "m)\n",
          r.name.c_str(), r.length_m, r.duration_s, r.poses, r.frames_written, r.wifi_scans, r.estimate_final_error_m,
          r.estimate_max_error_m);
    return kOk;
  });
}

}  // namespace radiomap::cli
