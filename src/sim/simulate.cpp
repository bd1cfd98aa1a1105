// simulate_site: a site + a seed -> survey folders (trajectories, LiDAR frames, ESP32 logs, ground truth).
#include "radiomap/sim/simulate.hpp"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "radiomap/error.hpp"
#include "radiomap/io/cloud_write.hpp"
#include "radiomap/io/esp32_log.hpp"
#include "radiomap/io/file_writer.hpp"
#include "radiomap/io/kitti_bin.hpp"
#include "radiomap/io/staged_dir.hpp"
#include "radiomap/io/tum.hpp"
#include "radiomap/sim/random.hpp"

namespace fs = std::filesystem;

namespace radiomap::sim {

SiteSimulator::SiteSimulator(Site site, std::uint64_t seed) : site_(std::move(site)), seed_(seed) {
  caster_ = std::make_unique<RayCaster>(build_geometry(site_));
  for (const RunSpec& run : site_.runs) {
    bool own = false;
    for (const Obstacle& o : site_.obstacles) own = own || (!o.runs.empty() && o.present_in(run.name));
    run_casters_.push_back(own ? std::make_unique<RayCaster>(build_geometry(site_, run.name)) : nullptr);
  }
  radio_ = std::make_unique<RadioModel>(site_.access_points, site_.radio, caster_->geometry(), caster_->grid(), seed_);
}

const RayCaster& SiteSimulator::caster(std::size_t run) const {
  const auto& own = run_casters_.at(run);
  return own ? *own : *caster_;
}

RunTracks SiteSimulator::tracks(std::size_t run) const {
  const RunSpec& spec = site_.runs.at(run);
  RunTracks out;
  out.ground_truth =
      generate_ground_truth(spec, site_.floor_z_m, spec.lidar.rate_hz, derive_seed(seed_, kStreamGait, run));
  out.estimate = generate_estimate(out.ground_truth, spec.drift, derive_seed(seed_, kStreamDrift, run));
  out.length_m = trajectory_length_m(out.ground_truth);
  // Back-to-back ESP32 scans from the start offset until the run ends.
  const Esp32Scanner scanner(*radio_);
  const auto& gt = out.ground_truth;
  auto position_at = [&gt](double t) { return Eigen::Vector3d(interpolate_pose(gt, t).T_map_robot.translation()); };
  double t = gt.front().stamp + spec.wifi_start_offset_s;
  for (std::uint64_t k = 0; t + scanner.config().scan_duration_s() <= gt.back().stamp; ++k) {
    Rng rng(derive_seed(seed_, kStreamWifiScan, run, k));
    ScanRecords rec = scanner.scan(t, position_at, spec.name, rng);
    t = rec.end_s + scanner.config().gap_s;
    if (rec.scan.readings.empty()) continue;
    StampedPose p = interpolate_pose(gt, rec.scan.stamp);
    out.wifi_ground_truth.push_back(p);
    out.wifi.push_back(std::move(rec));
  }
  return out;
}

LidarScan SiteSimulator::frame(std::size_t run, const StampedPose& pose, std::size_t frame) const {
  const RunSpec& spec = site_.runs.at(run);
  return caster(run).sweep(pose.T_map_robot, spec.lidar, site_.lidar_noise,
                           derive_seed(seed_, kStreamLidar, run, frame), pose.stamp);
}

void SiteSimulator::frames(std::size_t run, const Trajectory& gt, int stride, unsigned threads,
                           const std::function<void(std::size_t, const LidarScan&)>& sink) const {
  if (stride < 1) throw UsageError("SiteSimulator::frames: stride must be >= 1");
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t count = (gt.size() + static_cast<std::size_t>(stride) - 1) / static_cast<std::size_t>(stride);
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&]() {
    for (;;) {
      if (failed.load()) return;
      const std::size_t i = next.fetch_add(1);
      if (i >= count) return;
      const std::size_t f = i * static_cast<std::size_t>(stride);
      try {
        const LidarScan scan = frame(run, gt[f], f);
        sink(f, scan);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        failed = true;
        return;
      }
    }
  };
  std::vector<std::thread> pool;
  for (unsigned k = 1; k < threads; ++k) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
}

namespace {

void write_text_file(const fs::path& p, const std::string& text) { io::write_file(p.string(), text); }

double round6(double v) { return std::round(v * 1e6) / 1e6; }

}  // namespace

SimulationResult simulate_site(const Site& site, const std::string& out_dir, const SimulationOptions& options) {
  if (options.lidar_stride < 1) throw UsageError("simulate: --lidar-stride must be >= 1");
  std::vector<std::size_t> selected;
  if (options.runs.empty()) {
    for (std::size_t i = 0; i < site.runs.size(); ++i) selected.push_back(i);
  } else {
    for (const auto& name : options.runs) {
      const int idx = site.run_index(name);
      if (idx < 0) {
        std::string known;
        for (const auto& r : site.runs) known += (known.empty() ? "" : ", ") + r.name;
        throw UsageError("simulate: no run named '" + name + "' in the site (runs: " + known + ")");
      }
      if (std::find(selected.begin(), selected.end(), static_cast<std::size_t>(idx)) == selected.end())
        selected.push_back(static_cast<std::size_t>(idx));
    }
    std::sort(selected.begin(), selected.end());
  }
  const fs::path out = fs::absolute(fs::path(out_dir)).lexically_normal();
  const fs::path final_out = out.filename().empty() ? out.parent_path() : out;
  std::error_code ec;
  if (fs::exists(final_out, ec) && !options.force)
    throw IoError(final_out.string() + ": already exists (use --force to replace it)");
  io::StagedDirectory stage(final_out.string(), options.force);  // removed unless published
  const fs::path tmp(stage.path());

  SimulationResult result;
  result.out_dir = final_out.string();
  try {
    write_text_file(tmp / "site.json", site.source_text);
    const SiteSimulator sim(site, options.seed);
    result.walls = sim.caster().geometry().walls.size();
    for (std::size_t ri : selected) {
      const RunSpec& spec = site.runs[ri];
      const fs::path dir = tmp / spec.name;
      fs::create_directories(dir / "lidar");
      report_progress(options.progress, spec.name + ": trajectories and Wi-Fi", 0, 1);
      const RunTracks tr = sim.tracks(ri);
      report_progress(options.progress, spec.name + ": trajectories and Wi-Fi", 1, 1);
      const std::string what = "site " + site.name + ", run " + spec.name + ", seed " + std::to_string(options.seed);
      io::write_tum((dir / "trajectory_gt.tum").string(), tr.ground_truth,
                    "radiomap simulate: ground truth T_map_robot, " + what);
      io::write_tum((dir / "trajectory_estimate.tum").string(), tr.estimate,
                    "radiomap simulate: DLO-like estimate T_map_robot (drifting), " + what);

      // LiDAR frames, in parallel; every file's content depends only on (seed, run, frame).
      const std::size_t stride = static_cast<std::size_t>(options.lidar_stride);
      const std::size_t count = (tr.ground_truth.size() + stride - 1) / stride;
      std::vector<std::size_t> points(count, 0);
      std::atomic<std::size_t> done{0};
      const bool pcd = options.lidar_format == LidarFileFormat::kPcd;
      const fs::path lidar_dir = dir / "lidar";
      std::atomic<bool> finished{false};
      std::thread reporter;
      const std::string stage = spec.name + ": LiDAR frames";
      std::mutex m;
      std::condition_variable cv;
      auto sink = [&](std::size_t f, const LidarScan& scan) {
        char name[32];
        std::snprintf(name, sizeof name, "%06zu.%s", f, pcd ? "pcd" : "bin");
        const std::string path = (lidar_dir / name).string();
        if (pcd)
          io::write_pcd_binary(path, scan, io::PcdFields{true, true});  // a fixed layout, empty scans too
        else
          io::write_kitti_bin(path, scan);
        points[f / stride] = scan.points.size();
        ++done;
      };
      if (options.progress) {
        // The progress callback runs on this thread only; the workers run on their own.
        std::exception_ptr err;
        std::thread work([&]() {
          try {
            sim.frames(ri, tr.ground_truth, options.lidar_stride, options.threads, sink);
          } catch (...) {
            err = std::current_exception();
          }
          std::lock_guard<std::mutex> lock(m);
          finished = true;
          cv.notify_all();
        });
        {
          std::unique_lock<std::mutex> lock(m);
          while (!finished) {
            cv.wait_for(lock, std::chrono::milliseconds(250));
            lock.unlock();
            report_progress(options.progress, stage, done.load(), count);
            lock.lock();
          }
        }
        work.join();
        if (err) std::rethrow_exception(err);
        report_progress(options.progress, stage, count, count);
      } else {
        sim.frames(ri, tr.ground_truth, options.lidar_stride, options.threads, sink);
      }
      std::string times;
      char line[64];
      for (std::size_t i = 0; i < count; ++i) {
        std::snprintf(line, sizeof line, "%.9f\n", tr.ground_truth[i * stride].stamp);
        times += line;
      }
      write_text_file(lidar_dir / "times.txt", times);

      std::vector<WifiScan> scans;
      std::vector<std::vector<double>> stamps;
      std::size_t records = 0;
      for (const auto& rec : tr.wifi) {
        scans.push_back(rec.scan);
        stamps.push_back(rec.record_stamps);
        records += rec.record_stamps.size();
      }
      io::write_esp32_log((dir / "wifi.log").string(), scans, stamps);
      io::write_tum(
          (dir / "wifi_gt.tum").string(), tr.wifi_ground_truth,
          "radiomap simulate: ground truth T_map_robot at each Wi-Fi scan stamp (mean of its record times), " + what);

      RunSummary sum;
      sum.name = spec.name;
      sum.poses = tr.ground_truth.size();
      sum.frames_written = count;
      for (std::size_t p : points) sum.points_written += p;
      sum.wifi_scans = scans.size();
      sum.wifi_records = records;
      sum.length_m = tr.length_m;
      sum.duration_s = tr.ground_truth.back().stamp - tr.ground_truth.front().stamp;
      for (std::size_t k = 0; k < tr.ground_truth.size(); ++k) {
        const double e =
            (tr.estimate[k].T_map_robot.translation() - tr.ground_truth[k].T_map_robot.translation()).norm();
        sum.estimate_max_error_m = std::max(sum.estimate_max_error_m, e);
        sum.estimate_final_error_m = e;
      }
      std::size_t present = 0;
      for (const auto& ap : site.access_points) present += ap.present_in(spec.name) ? 1 : 0;

      nlohmann::ordered_json j;
      j["format"] = "radiomap-run v1";
      j["run"] = spec.name;
      j["site"] = site.name;
      j["seed"] = options.seed;
      j["platform"] = spec.platform;
      j["lidar_model"] = spec.lidar.name;
      j["lidar_rate_hz"] = spec.lidar.rate_hz;
      j["lidar_format"] = pcd ? "pcd" : "kitti-bin";
      j["lidar_stride"] = options.lidar_stride;
      j["sensor_height_m"] = spec.sensor_height_m;
      j["speed_mps"] = spec.speed_mps;
      j["start_time_s"] = round6(tr.ground_truth.front().stamp);
      j["end_time_s"] = round6(tr.ground_truth.back().stamp);
      j["duration_s"] = round6(sum.duration_s);
      j["length_m"] = round6(sum.length_m);
      j["poses"] = sum.poses;
      j["frames"] = sum.frames_written;
      j["points"] = sum.points_written;
      j["wifi_scans"] = sum.wifi_scans;
      j["wifi_records"] = sum.wifi_records;
      j["wifi_scan_period_s"] = round6(Esp32ScanConfig{}.scan_duration_s());
      j["access_points_on"] = present;
      j["estimate_final_error_m"] = round6(sum.estimate_final_error_m);
      j["estimate_max_error_m"] = round6(sum.estimate_max_error_m);
      j["files"] = {{"trajectory_gt", "trajectory_gt.tum"},
                    {"trajectory_estimate", "trajectory_estimate.tum"},
                    {"lidar_dir", "lidar"},
                    {"lidar_times", "lidar/times.txt"},
                    {"wifi_log", "wifi.log"},
                    {"wifi_gt", "wifi_gt.tum"}};
      write_text_file(dir / "run.json", j.dump(2) + "\n");
      result.runs.push_back(sum);
    }
    stage.publish();  // rename into place (an old folder replaced only with force)
  } catch (const fs::filesystem_error& e) {
    throw IoError(std::string("simulate: ") + e.what());
  }
  return result;
}

}  // namespace radiomap::sim
