#pragma once
/// @file simulate.hpp
/// The survey simulator: a site + a seed -> surveys in the file formats real surveys come in.
///
/// Output layout of simulate_site(site, DIR, options) (docs/simulator.md has the details):
///   DIR/site.json                      copy of the site file
///   DIR/<run>/run.json                 summary of the run (model, height, speed, counts, seed, lengths, drift)
///   DIR/<run>/trajectory_gt.tum        ground truth T_map_robot at every LiDAR frame time
///   DIR/<run>/trajectory_estimate.tum  DLO-like estimate, same stamps
///   DIR/<run>/lidar/NNNNNN.pcd         binary PCD (x y z intensity ring), sensor frame; NNNNNN = frame index
///   DIR/<run>/lidar/times.txt          one stamp per written frame, in file order
///   DIR/<run>/wifi.log                 ESP32 log (radiomap-esp32-log v1), per-record channel-dwell times
///   DIR/<run>/wifi_gt.tum              ground-truth pose at each Wi-Fi scan's stamp, one line per scan
/// Everything is written under a temporary sibling directory and renamed to DIR at the end, so a failure
/// leaves no partial DIR. Same site + seed + options -> byte-identical files (whatever the thread count).
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "radiomap/progress.hpp"
#include "radiomap/sim/geometry.hpp"
#include "radiomap/sim/site.hpp"
#include "radiomap/sim/trajectory.hpp"
#include "radiomap/sim/wifi.hpp"
#include "radiomap/types.hpp"

namespace radiomap::sim {

enum class LidarFileFormat { kPcd, kKittiBin };

struct SimulationOptions {
  std::uint64_t seed = 1;         ///< survey seed (noise, shadowing, drift, gait phases)
  int lidar_stride = 1;           ///< write every K-th 10 Hz frame (>= 1); trajectories keep every frame
  std::vector<std::string> runs;  ///< runs to simulate by name; empty = all
  bool force = false;             ///< replace an existing output directory
  unsigned threads = 0;           ///< worker threads for the LiDAR frames; 0 = hardware concurrency
  LidarFileFormat lidar_format = LidarFileFormat::kPcd;
  ProgressFn progress;  ///< called from the calling thread only
};

/// What was simulated for one run.
struct RunSummary {
  std::string name;
  std::size_t poses = 0;                ///< frames in the trajectories (every 10 Hz frame)
  std::size_t frames_written = 0;       ///< LiDAR files written
  std::size_t points_written = 0;       ///< LiDAR points in those files
  std::size_t wifi_scans = 0;           ///< scans in wifi.log (scans that heard nothing are not printed)
  std::size_t wifi_records = 0;         ///< lines of wifi.log
  double length_m = 0.0;                ///< [m] ground-truth path length
  double duration_s = 0.0;              ///< [s]
  double estimate_final_error_m = 0.0;  ///< [m] |t_est - t_gt| at the last frame
  double estimate_max_error_m = 0.0;    ///< [m] max over frames
};

struct SimulationResult {
  std::string out_dir;
  std::size_t walls = 0;  ///< wall segments of the built geometry
  std::vector<RunSummary> runs;
};

/// Everything of one run except the LiDAR frames (cheap; computed sequentially).
struct RunTracks {
  Trajectory ground_truth;        ///< every 10 Hz frame
  Trajectory estimate;            ///< same stamps
  std::vector<ScanRecords> wifi;  ///< scans that heard at least one AP, in time order
  Trajectory wifi_ground_truth;   ///< one pose per wifi scan at scan.stamp
  double length_m = 0.0;
};

/// A site ready to simulate: geometry, ray caster and radio model built once. Immutable; thread-safe.
class SiteSimulator {
 public:
  SiteSimulator(Site site, std::uint64_t seed);
  const Site& site() const { return site_; }
  /// The ray caster of the site's permanent geometry (what the radio model sees).
  const RayCaster& caster() const { return *caster_; }
  /// The ray caster of run `run`: the permanent geometry plus the obstacles that are there in that run only.
  const RayCaster& caster(std::size_t run) const;
  const RadioModel& radio() const { return *radio_; }
  std::uint64_t seed() const { return seed_; }

  /// Trajectories and Wi-Fi scans of run `run` (index into site().runs).
  RunTracks tracks(std::size_t run) const;
  /// LiDAR frame `frame` of run `run` at the given ground-truth pose (stamp = pose.stamp).
  LidarScan frame(std::size_t run, const StampedPose& pose, std::size_t frame) const;
  /// Simulates frames 0, stride, 2 stride, ... of `ground_truth` on `threads` threads (0 = hardware) and hands
  /// each to `sink(frame_index, scan)`, which is called concurrently from the worker threads (in no fixed
  /// order). Exceptions from the sink stop the work and are rethrown.
  void frames(std::size_t run, const Trajectory& ground_truth, int stride, unsigned threads,
              const std::function<void(std::size_t, const LidarScan&)>& sink) const;

 private:
  Site site_;
  std::uint64_t seed_;
  std::unique_ptr<RayCaster> caster_;
  std::vector<std::unique_ptr<RayCaster>> run_casters_;  ///< per run; null where the run has no obstacles of its own
  std::unique_ptr<RadioModel> radio_;
};

/// Simulates the selected runs of `site` into `out_dir` (layout above). Throws UsageError for an unknown run
/// name or a stride < 1, IoError when out_dir exists (and not options.force) or writing fails.
SimulationResult simulate_site(const Site& site, const std::string& out_dir, const SimulationOptions& options);

}  // namespace radiomap::sim
