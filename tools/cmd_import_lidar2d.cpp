// radiomap import lidar2d: a Carmen-converted 2-D LiDAR log -> a LiDAR-only run with its self-revisit protocol
// (radiomap/eval/import_lidar2d.hpp). Argument parsing only.
#include <cstdio>
#include <memory>

#include "cli.hpp"
#include "radiomap/error.hpp"
#include "radiomap/eval/import_lidar2d.hpp"

namespace radiomap::cli {

void register_import_lidar2d(CLI::App& import, Registry& reg) {
  auto* sub = import.add_subcommand(
      "lidar2d",
      "A 2-D LiDAR log with corrected poses in the layout of ../shared/data/lidar2d-* (velodyne/NNNNNN.bin, "
      "poses_tum.txt, times.txt) -> one LiDAR-only run directory with the logs' place-recognition protocol "
      "(protocol.json: each frame with a true revisit queries the frames before its window). Then: radiomap build "
      "--run RUN --out STORE; radiomap eval STORE --queries RUN. Page: docs/evaluation.md (Real 2-D LiDAR).");
  struct Opts {
    std::string log, out;
    eval::Lidar2dImportOptions o;
  };
  auto a = std::make_shared<Opts>();
  sub->add_option("LOG_DIR", a->log, "The log directory (velodyne/, poses_tum.txt, times.txt)")->required();
  sub->add_option("--out", a->out, "The run directory to write (must not exist unless --force)")->required();
  sub->add_option("--exclude-recent", a->o.exclude_recent_frames,
                  "A frame queries only the frames more than this many before it")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000000));
  sub->add_option("--revisit-radius", a->o.revisit_radius_m,
                  "[m] a frame is a query when an earlier frame (before its window) is this close")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_option("--lidar-model", a->o.lidar_model,
                  "planar-<beams>[-<fov_deg>[-<max_range_m>]] (default: recognised from the beam angles)");
  sub->add_flag("--force", a->o.force, "Replace the run directory if it exists");
  reg.add(sub, [a]() {
    const eval::Lidar2dImportResult r = eval::import_lidar2d(a->log, a->out, a->o);
    std::printf("imported %s into %s\n", r.log_dir.c_str(), r.out_dir.c_str());
    std::printf("  LiDAR   %zu frames, %zu points, model %s [%s]\n", r.frames, r.points, r.lidar_model.name.c_str(),
                r.lidar_model_source.c_str());
    std::printf("  stamps  %s\n", r.stamps_source.c_str());
    std::printf("  queries %zu frames with a true revisit (protocol.json)\n", r.queries);
    for (const auto& n : r.notes) say("note: " + n);
    return kOk;
  });
}

}  // namespace radiomap::cli
