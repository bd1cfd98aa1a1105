#pragma once
// Internal to radiomap_maps: stage 0 of the build, the survey's inputs read and checked before anything is
// written (maps/build.hpp, docs/store.md).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "radiomap/io/scan_dir.hpp"
#include "radiomap/lidar_model.hpp"
#include "radiomap/maps/build.hpp"
#include "radiomap/progress.hpp"
#include "radiomap/types.hpp"

namespace radiomap::maps::detail {

struct WifiInput {
  std::string path;
  std::vector<WifiScan> scans;
};

/// One run of a session: a trajectory and the sensor records on it.
struct Run {
  Trajectory trajectory;
  std::string trajectory_source;
  std::vector<io::ScanFile> scans;
  std::vector<WifiInput> wifi;
};

/// One input file (or scans directory) with its checksum, recorded in the manifest.
struct InputRecord {
  std::string role, path, sha256;
  std::uint64_t bytes = 0;
  std::size_t files = 0;  ///< for a scans directory
};

struct SessionInputs {
  std::vector<Run> runs;
  std::vector<InputRecord> records;
  std::string scans_times_source;
  std::size_t stale_dropped = 0;
  std::size_t non_monotonic_skipped = 0;
  bool has_lidar = false;
  std::vector<std::string> notes;  ///< remarks on the inputs (rows skipped)
};

/// Reads and checks every input of a session: the trajectory (TUM, KITTI or ILC, detected by content unless
/// given), the scans directory (listed and hashed, not read), the Wi-Fi logs (ESP32, WiGLE or ILC, detected by
/// content). The scans are hashed `threads` at a time (the records do not depend on it). Throws InputError naming
/// the file and line, UsageError for an impossible request.
SessionInputs read_inputs(const SurveyInput& in, const BuildConfig& cfg, const ProgressFn& progress, int threads);

/// The LiDAR model of a run.json next to (or above) the scans directory, if there is one.
std::optional<LidarModel> model_from_run_json(const std::string& scans_dir);

}  // namespace radiomap::maps::detail
