// radiomap build: author a map store from a survey (maps/build.hpp). Argument parsing only.
#include <cstdio>
#include <filesystem>
#include <memory>

#include "cli.hpp"
#include "radiomap/error.hpp"
#include "radiomap/io/text.hpp"
#include "radiomap/maps/build.hpp"

namespace radiomap::cli {

void register_build(CLI::App& app, Registry& reg) {
  auto* sub = app.add_subcommand(
      "build",
      "Build a map store from a survey: poses of every LiDAR frame and Wi-Fi scan by SE(3) interpolation on the\n"
      "trajectory, keyframes, the global map (voxel cloud + OctoMap), descriptors and the radio layer.\n"
      "Published atomically; an existing store is replaced only with --force. --append adds a survey session\n"
      "to a store as a new version. Without --scans the store is Wi-Fi-only; without --trajectory every --wifi\n"
      "must be an ILC path file (its TYPE_WAYPOINT lines are its trajectory). Formats: docs/store.md.");
  struct Opts {
    maps::SurveyInput in;
    std::string run, out, config, lidar_model, append;
    bool force = false, skip_non_monotonic = false, no_wait = false;
    double lock_timeout_s = -1.0;
    unsigned threads = 0;
  };
  auto o = std::make_shared<Opts>();
  auto* run_opt = sub->add_option(
      "--run", o->run,
      "A run directory (simulate, import): its trajectory_estimate.tum, lidar/ and wifi.log where present, and "
      "its build.json as --config unless one is given");
  auto* traj_opt = sub->add_option("--trajectory", o->in.trajectory,
                                   "Trajectory: TUM, KITTI 3x4 poses (+ times.txt) or ILC path file");
  sub->add_option("--trajectory-format", o->in.trajectory_format, "auto, tum, kitti or ilc")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "tum", "kitti", "ilc"}));
  sub->add_option("--trajectory-times", o->in.trajectory_times,
                  "KITTI poses: the times file (default: times.txt beside)");
  auto* scans_opt = sub->add_option("--scans", o->in.scans_dir, "Directory of LiDAR scans (.pcd, .ply, KITTI .bin)");
  sub->add_option("--scan-times", o->in.scans_times,
                  "Times file of the scans (default: DIR/times.txt, DIR/../times.txt, else the file names)");
  auto* wifi_opt =
      sub->add_option("--wifi", o->in.wifi, "Wi-Fi inputs: ESP32 logs, WiGLE CSVs, ILC path files (repeatable)");
  run_opt->excludes(traj_opt)->excludes(scans_opt)->excludes(wifi_opt);
  sub->add_option("--out", o->out, "The store directory to publish (default with --append: the appended store)");
  sub->add_option("--config", o->config, "JSON with build parameters (docs/store.md); not with --append");
  sub->add_option("--lidar-model", o->lidar_model,
                  "vlp16-hires, os1-32 or planar-<beams>[-<fov_deg>[-<max_range_m>]] (default: run.json)");
  sub->add_flag("--force", o->force, "Replace an existing store at --out");
  sub->add_flag("--skip-non-monotonic", o->skip_non_monotonic,
                "Drop (and count) poses / scans whose stamp is not after the previous one in KITTI or scan times "
                "files, instead of failing (config: skip_non_monotonic_stamps)");
  sub->add_option("--append", o->append, "Add this survey as a new session of STORE (a new published version)");
  sub->add_flag("--no-wait", o->no_wait,
                "When another radiomap is writing the store, fail at once (exit 3) instead of waiting for it");
  sub->add_option("--lock-timeout", o->lock_timeout_s,
                  "Wait at most this many seconds for another radiomap writing the store, then fail (exit 3)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--threads", o->threads,
                  "Threads for the LiDAR stages (0 = all cores; 1 = one after another); the store is the same bytes "
                  "for any number");
  reg.add(sub, [o, &reg]() {
    maps::BuildRequest req;
    req.input = o->in;
    std::string config = o->config;
    if (!o->run.empty()) {
      namespace fs = std::filesystem;
      const fs::path run(o->run);
      if (!fs::is_directory(run)) throw InputError(o->run, "not a directory (expected a run directory)");
      req.input.trajectory = (run / "trajectory_estimate.tum").string();
      if (!fs::exists(req.input.trajectory))
        throw InputError(req.input.trajectory, "missing (the run's trajectory for the map)");
      if (fs::is_directory(run / "lidar")) req.input.scans_dir = (run / "lidar").string();
      if (fs::exists(run / "wifi.log")) req.input.wifi = {(run / "wifi.log").string()};
      if (config.empty() && o->append.empty() && fs::exists(run / "build.json")) {
        config = (run / "build.json").string();
        say("using the run's build parameters " + config);
      }
    }
    req.out_dir = o->out;
    req.force = o->force;
    req.threads = static_cast<int>(o->threads);
    req.append_to = o->append;
    if (req.out_dir.empty() && req.append_to.empty()) throw UsageError("build: --out STORE is required");
    if (!config.empty()) {
      if (!o->append.empty())
        throw UsageError(
            "build: --config cannot be used with --append (the store's own "
            "parameters are used)");
      req.config = maps::BuildConfig::from_json(io::read_file(config), config);
    }
    if (o->skip_non_monotonic) {
      if (!o->append.empty()) throw UsageError("build: --skip-non-monotonic cannot be used with --append");
      req.config.skip_non_monotonic_stamps = true;
    }
    if (!o->lidar_model.empty()) req.input.lidar_model = LidarModel::by_name(o->lidar_model);
    req.progress = stderr_progress(reg);
    req.lock.timeout_s = o->no_wait ? 0.0 : o->lock_timeout_s;
    req.lock.on_wait = [](const std::string& m) { say(m); };
    const maps::BuildResult r = maps::build_store(req);
    std::printf(
        "store %s version %d (session %u): %zu keyframes (+%zu), %zu map points, %zu fingerprints, %zu APs "
        "(%zu with a position)\n",
        r.store_dir.c_str(), r.store_version, r.session, r.keyframes_total, r.keyframes_added, r.map_points,
        r.fingerprints_total, r.aps_total, r.aps_with_position);
    std::printf("frames: %zu, %zu in the trajectory's span, %zu outside, %zu empty; Wi-Fi scans: %zu, %zu outside\n",
                r.frames_total, r.frames_in_span, r.frames_outside_span, r.frames_empty_skipped, r.wifi_scans_total,
                r.wifi_scans_outside_span);
    if (!reg.quiet)
      for (const auto& n : r.notes) say("note: " + n);
    if (!reg.quiet) {
      std::string t = "stage times:";
      for (const auto& [name, s] : r.stage_seconds) {
        char buf[96];
        std::snprintf(buf, sizeof buf, " %s %.2fs", name.c_str(), s);
        t += buf;
      }
      say(t);
    }
    return kOk;
  });
}

}  // namespace radiomap::cli
