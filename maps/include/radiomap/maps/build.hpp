#pragma once
/// @file build.hpp
/// The write side of the map store: `radiomap build` (a fresh store) and `radiomap build --append` (a new
/// published version with one more survey session). Layout and formats: docs/store.md.
///
/// Pipeline (maps/src/build.cpp strings the stages together; each is a struct with its config and result in
/// maps/src/stages.hpp, in this order):
///   0. inputs (inputs.hpp): every input read and checked before anything is written;
///   1. frame poses (FramePoses): the pose of every LiDAR frame by SE(3) interpolation on the trajectory
///      (radiomap/interpolate.hpp); records outside the trajectory's time span are counted, never extrapolated;
///   2. keyframes (KeyframeSelector): a frame becomes a keyframe when the robot travelled >= min_distance_m or
///      turned >= min_yaw_deg since the last keyframe (the first frame in the span always is one);
///   3. the global map (MapBuilder): every frame_stride-th frame transformed to the map frame and accumulated in
///      a voxel grid (our own hashing: no PCL VoxelGrid and its int32 overflow); an OctoMap with ray-cast free
///      space from the keyframes (sensor origin = the keyframe's pose), pruned;
///   4. descriptors (DescriptorStage): per keyframe the (q, w) of make_extractor(name, lidar model, params);
///   5. the radio layer (RadioLayer): one fingerprint per Wi-Fi scan inside the span, and the AP inventory;
///   6. the store writer (store_writer.hpp): temporary directory, layers, checksums, manifest (manifest.hpp, the
///      one reader and writer of manifest.json), publish.
/// The store is written to a temporary sibling directory and published by an atomic rename (an existing store
/// is swapped atomically with renameat2(RENAME_EXCHANGE)); on any error the temporary directory is removed and
/// the previous store, if any, is untouched. The store's lock (store_lock.hpp) is held from before the previous
/// version is read until it is published, and publishing is refused (IoError) when the store it would replace is
/// not the one the build started from. A killed build leaves only a `.NAME.tmp-PID` sibling, which the next
/// build of the same store removes.
///
/// Thread safety: build_store() may run concurrently for different output directories.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "radiomap/lidar_model.hpp"
#include "radiomap/maps/store_lock.hpp"
#include "radiomap/progress.hpp"

namespace radiomap::maps {

/// Parameters of a build, stored in the manifest ("parameters"); `--config C.json` overrides any subset.
struct BuildConfig {
  struct Keyframes {
    double min_distance_m = 1.0;  ///< [m] travelled distance since the last keyframe that makes a new one
    double min_yaw_deg = 15.0;    ///< [deg] heading change since the last keyframe that makes a new one
  } keyframes;
  struct MapCloud {
    double voxel_m = 0.10;  ///< [m] edge of the map cloud's voxels (centroid per voxel); > 0
    int frame_stride = 1;   ///< every n-th frame inside the span goes into the map cloud (keyframes always do)
  } map;
  struct Octo {
    double resolution_m = 0.20;  ///< [m] OctoMap leaf size; > 0
    double max_range_m = 30.0;   ///< [m] rays longer than this are cut (free space up to it, no endpoint)
  } octomap;
  struct Radio {
    int ap_min_fingerprints = 3;  ///< an AP heard in fewer fingerprints gets no position estimate
    int ap_strongest_n = 10;      ///< its position: RSSI-power-weighted centroid of its n strongest fingerprints
    double ilc_max_age_s = 2.0;   ///< [s] ILC readings older than this (phone cache) are dropped; < 0 keeps all
    /// [s] an ILC file's Bluetooth LE advertisers heard within this before a Wi-Fi scan join it (io::add_ble_readings,
    /// channel 0); 0 = Wi-Fi only. Chosen on the five ILC floors (docs/evaluation.md).
    double ilc_ble_window_s = 10.0;
  } radio;
  struct Descriptors {
    std::string extractor = "fourier";  ///< make_extractor() name
    std::string params_json;            ///< its parameters as a JSON object; "" = its defaults
  } descriptors;
  bool skip_empty_scans = true;  ///< an empty LiDAR scan file is a counted skip (false: an error)
  /// A stamp not after the previous one in a KITTI times file or a scan times file: false = an error naming
  /// file and line; true = that pose / scan is dropped and counted (the real Intel log has one). TUM trajectories
  /// and Wi-Fi logs are always strict.
  bool skip_non_monotonic_stamps = false;

  /// Parses a config JSON (every key optional; unknown keys are errors). Throws InputError(source, field, ...).
  static BuildConfig from_json(const std::string& json_text, const std::string& source);
  /// The full config as a JSON object (what the manifest stores; from_json(to_json()) == *this).
  std::string to_json() const;
};

/// One survey session's inputs.
struct SurveyInput {
  /// TUM ("t x y z qx qy qz qw"), KITTI 3x4 poses (12 numbers a line; stamps from trajectory_times), or an ILC path
  /// file (its TYPE_WAYPOINT lines). Empty: only valid when every Wi-Fi input is an ILC path file, each of which
  /// then supplies its own waypoints (one run per file, Wi-Fi-only store).
  std::string trajectory;
  std::string trajectory_format = "auto";  ///< "auto" (by content), "tum", "kitti", "ilc"
  std::string trajectory_times;            ///< KITTI: the times file; "" = times.txt next to the poses file
  std::string scans_dir;                   ///< LiDAR scans (.pcd, .ply, .bin); "" = Wi-Fi-only store (no LiDAR layers)
  std::string scans_times;        ///< "" = io::list_scans() rules (DIR/times.txt, DIR/../times.txt, file names)
  std::vector<std::string> wifi;  ///< ESP32 logs, WiGLE CSVs or ILC path files (detected by content)
  /// The sensor model; unset = "lidar_model" of a run.json next to the scans dir (or inside it); error if none.
  std::optional<LidarModel> lidar_model;
};

struct BuildRequest {
  SurveyInput input;
  std::string out_dir;    ///< the store to publish
  bool force = false;     ///< replace an existing out_dir (fresh build only)
  std::string append_to;  ///< "" = fresh build; else the store to extend (out_dir may equal it)
  BuildConfig config;     ///< ignored for --append: the store's own parameters are used
  ProgressFn progress;    ///< progress of the long stages (may be empty)
  int threads = 0;        ///< threads of the LiDAR stages (0 = the machine's; 1: one after another; more: reading,
                          ///< the map cloud and the keyframes side by side); the store's bytes do not depend on
                          ///< it (not a parameter, not in the manifest)
  LockOptions lock;       ///< waiting for another writer of out_dir (store_lock.hpp): by default as long as it takes
};

struct BuildResult {
  std::string store_dir;
  int store_version = 0;
  std::uint32_t session = 0;  ///< the session this build added
  std::size_t runs = 0;
  std::size_t frames_total = 0, frames_in_span = 0, frames_outside_span = 0, frames_empty_skipped = 0;
  std::size_t non_monotonic_skipped = 0;  ///< poses + scan files dropped for a non-increasing stamp
  std::size_t keyframes_added = 0, keyframes_total = 0;
  std::size_t map_points = 0;
  std::size_t octomap_leaves = 0;
  std::size_t wifi_scans_total = 0, wifi_scans_in_span = 0, wifi_scans_outside_span = 0;
  std::size_t wifi_stale_readings_dropped = 0;
  std::size_t fingerprints_total = 0, aps_total = 0, aps_with_position = 0;
  bool descriptors_written = false;
  std::string extractor_name;                                 ///< "" when no descriptor layer
  std::vector<std::pair<std::string, double>> stage_seconds;  ///< per stage, in pipeline order (also in manifest)
  std::vector<std::string> notes;                             ///< human-readable remarks (skips, absent layers)
};

/// Builds (or appends to) a store. Throws InputError (bad input: file, line, field), UsageError (bad request:
/// out_dir exists without force, append store missing), IoError. Nothing is published on a throw.
BuildResult build_store(const BuildRequest& request);

}  // namespace radiomap::maps
