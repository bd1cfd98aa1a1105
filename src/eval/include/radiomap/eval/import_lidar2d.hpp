#pragma once
/// @file import_lidar2d.hpp
/// `radiomap import lidar2d`: a Carmen-converted 2-D LiDAR log with corrected poses (the layout of
/// ../shared/data/lidar2d-*: velodyne/NNNNNN.bin KITTI scans in the laser frame, poses_tum.txt, times.txt) -> one
/// LiDAR-only run directory that `build --run` and `eval --queries` take, with the logs' place-recognition protocol
/// as RUN/protocol.json (queries.hpp): every frame i with a true revisit (a frame j < i - exclude_recent_frames
/// within revisit_radius_m) queries the part of the log before its window.
///
/// The run (docs/evaluation.md, "Real 2-D LiDAR"):
/// - lidar/NNNNNN.bin (the scans, copied), lidar/times.txt (the run's stamps, below);
/// - trajectory_gt.tum = trajectory_estimate.tum = the corrected poses (the map is built on the poses that are the
///   ground truth, as in the protocol: a frame is matched against the earlier frames at their true poses);
/// - run.json (the planar LiDAR model recognised from the scans' beam angles, the source, the stamps' origin);
/// - build.json (every frame a keyframe: the protocol's database is every earlier frame);
/// - protocol.json ("self_revisit").
/// Stamps: the log's times.txt when strictly increasing; else (the infinite-corridor log's clock wraps, intel's
/// steps back 4 times) frame i gets i * the median positive step of times.txt under 10 s (1 s when none), and
/// the result says so. The protocol only orders frames, so this changes no query.
///
/// Bad input: InputError naming the file, the line and what is wrong (a missing or malformed file, counts that
/// differ, a scan that does not read); nothing is written then. The run is written into a staging folder beside
/// `out_dir` and renamed onto it at the end.
#include <cstddef>
#include <string>
#include <vector>

#include "radiomap/lidar_model.hpp"

namespace radiomap::eval {

struct Lidar2dImportOptions {
  int exclude_recent_frames = 50;  ///< [frames] the protocol's window (README: j < i - 50), in [0, 1000000]
  double revisit_radius_m = 3.0;   ///< [m] a frame with an earlier frame (before its window) this close is a query
  std::string lidar_model;         ///< "" = recognised from the beam angles (planar-<beams>-<fov>-80); else a name
  bool force = false;              ///< replace an existing out_dir
};

struct Lidar2dImportResult {
  std::string log_dir, out_dir;
  std::size_t frames = 0, points = 0;
  std::size_t queries = 0;  ///< frames with a true revisit
  LidarModel lidar_model;
  std::string lidar_model_source;  ///< "beam angles" or "--lidar-model"
  std::string stamps_source;       ///< "times.txt" or how the frames were re-timed
  std::vector<std::string> notes;
};

Lidar2dImportResult import_lidar2d(const std::string& log_dir, const std::string& out_dir,
                                   const Lidar2dImportOptions& options = {});

}  // namespace radiomap::eval
