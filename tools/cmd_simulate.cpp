// radiomap simulate: a site file -> survey folders in the formats real surveys come in (argument parsing only).
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "cli.hpp"
#include "radiomap/check/output_dir.hpp"
#include "radiomap/error.hpp"
#include "radiomap/rosbag/export.hpp"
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
    bool bag = false;
    std::string bag_compression = "none";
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
  sub->add_flag("--bag", a->bag,
                "Also write each run as a ROS 1 bag, DIR/<run>.bag (PointCloud2, Odometry, ground-truth PoseStamped, "
                "ESP32 lines as std_msgs/String; docs/import.md), as `radiomap import bag` reads it back");
  sub->add_option("--bag-compression", a->bag_compression, "Chunk compression of the bags: none, bz2 or lz4")
      ->capture_default_str()
      ->check(CLI::IsMember({"none", "bz2", "lz4"}));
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
    sim::SimulationResult res;
    if (!a->bag) {
      res = sim::simulate_site(site, a->out, opt);
    } else {
      // The folder and its bags are published together: simulated into a staging folder, bags added, renamed.
      if (std::filesystem::exists(a->out) && !a->force)
        throw IoError(a->out + ": already exists (use --force to replace it)");
      check::StagedDir stage(a->out);
      opt.force = true;  // simulate_site replaces the (empty) staging folder
      res = sim::simulate_site(site, stage.path(), opt);
      rosbag::BagExportOptions bo;
      bo.compression = rosbag::bag_compression_from_name(a->bag_compression);
      bo.progress = opt.progress;
      for (const auto& r : res.runs) {
        const auto b = rosbag::export_run_bag(stage.path() + "/" + r.name, stage.path() + "/" + r.name + ".bag", bo);
        std::printf("  %s.bag: %zu clouds, %zu poses, %zu Wi-Fi scans, %.1f MB\n", r.name.c_str(), b.clouds, b.poses,
                    b.wifi_scans, static_cast<double>(b.bytes) / 1e6);
      }
      stage.commit();
      res.out_dir = stage.final_path();
    }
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
