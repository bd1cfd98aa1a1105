#pragma once
// Internal to radiomap_maps: the stages of build_store() (maps/build.hpp), each a struct with its config and its
// result, in pipeline order. build.cpp strings them together; store_writer.hpp writes and publishes.
#include <Eigen/Geometry>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "inputs.hpp"
#include "radiomap/descriptor.hpp"
#include "radiomap/maps/build.hpp"
#include "radiomap/maps/octomap_insert.hpp"
#include "radiomap/maps/store.hpp"
#include "radiomap/voxel.hpp"

namespace octomap {
class OcTree;
}

namespace radiomap::maps::detail {

/// Seconds per stage, in the order the stages first ran (BuildResult::stage_seconds, the manifest's "timing").
/// add() may be called from several threads (the LiDAR stages' lanes): a stage's seconds are then its own busy
/// time, and stages that ran side by side add up to more than the wall time.
class StageClock {
 public:
  explicit StageClock(std::vector<std::pair<std::string, double>>& out) : out_(out) {}
  /// Adds the seconds since the last call (or construction) to `stage`.
  void lap(const std::string& stage) {
    const auto now = std::chrono::steady_clock::now();
    add(stage, std::chrono::duration<double>(now - last_).count());
    last_ = now;
  }
  void add(const std::string& stage, double seconds) {
    const std::lock_guard<std::mutex> lock(mutex_);
    for (auto& [name, s] : out_)
      if (name == stage) {
        s += seconds;
        return;
      }
    out_.emplace_back(stage, seconds);
  }
  void reset() { last_ = std::chrono::steady_clock::now(); }

 private:
  std::vector<std::pair<std::string, double>>& out_;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
  std::mutex mutex_;
};

struct ScopedTimer {
  StageClock& clock;
  std::string stage;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  ~ScopedTimer() { clock.add(stage, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()); }
};

// ---- The LiDAR stages' threads ----------------------------------------------------------------------------------

/// Tasks run one after another in the order they were posted: on a thread of the lane's own (`threaded`; post()
/// waits while `max_waiting` tasks wait) or at once on the caller's. So a stage fed in frame order sees the frames
/// in that order whatever the thread count, and its result is the same. A task that throws stops the lane: its
/// exception is kept with the order key it was posted with (the caller reports the failure a one-thread run would
/// meet first), later tasks are dropped.
class SerialLane {
 public:
  SerialLane(bool threaded, std::size_t max_waiting);
  ~SerialLane();  ///< finish()
  SerialLane(const SerialLane&) = delete;
  SerialLane& operator=(const SerialLane&) = delete;
  void post(std::uint64_t order, std::function<void()> task);
  /// Waits until every task posted ran or was dropped; joins the thread.
  void finish();
  bool failed() const;
  struct Failure {
    std::uint64_t order = 0;
    std::exception_ptr error;  ///< nullptr: no task failed
  };
  Failure failure() const;  ///< after finish()

 private:
  void run();
  std::size_t max_waiting_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<std::pair<std::uint64_t, std::function<void()>>> waiting_;
  bool closed_ = false;
  Failure failure_;
  std::thread thread_;
};

// ---- Stage 1: frame poses --------------------------------------------------------------------------------------

/// The pose of every LiDAR frame of a run by SE(3) interpolation on its trajectory (radiomap/interpolate.hpp);
/// frames outside the trajectory's time span are counted, never extrapolated.
struct FramePoses {
  struct Frame {
    std::size_t index = 0;  ///< in run.scans
    const io::ScanFile* file = nullptr;
    Eigen::Isometry3d T_map_robot = Eigen::Isometry3d::Identity();
  };
  struct Result {
    std::vector<Frame> in_span;  ///< in time order
    std::size_t total = 0, outside_span = 0;
  };
  static Result of(const Run& run);
};

// ---- Stage 2: keyframes ----------------------------------------------------------------------------------------

/// A frame becomes a keyframe when the robot travelled >= min_distance_m or turned >= min_yaw_deg since the last
/// keyframe; the first frame of a run always is one. Fed the in-span frames of one run in order.
struct KeyframeSelector {
  BuildConfig::Keyframes config;
  bool have_last = false;
  Eigen::Vector3d last_position = Eigen::Vector3d::Zero();  ///< previous in-span frame
  double travelled_m = 0.0;                                 ///< [m] since the last keyframe
  double keyframe_yaw = 0.0;                                ///< [rad]

  /// Feeds the next in-span frame; true when it should become a keyframe.
  bool offer(const Eigen::Isometry3d& T_map_robot);
  /// The frame offered last became a keyframe.
  void accept(const Eigen::Isometry3d& T_map_robot);
};

// ---- Stage 3: map accumulation + OctoMap -----------------------------------------------------------------------

/// The global map: every frame_stride-th in-span frame (and every keyframe) accumulated in a voxel grid (one
/// centroid per voxel, radiomap/voxel.hpp), and an OctoMap with ray-cast free space from the keyframes (sensor origin
/// = the keyframe's pose), pruned at the end. An --append starts from the previous version's map.
class MapBuilder {
 public:
  struct Config {
    BuildConfig::MapCloud map;
    BuildConfig::Octo octomap;
    int threads = 0;  ///< ray-casting threads of the OctoMap insertion (0 = the machine's; same result for any)
  };
  struct Result {
    std::vector<Eigen::Vector3f> map_cloud;  ///< [m] map frame, sorted by voxel (z, then y, then x)
    std::size_t octomap_leaves = 0;          ///< after pruning
  };
  /// Starts empty, or from `previous`'s map cloud and OctoMap (timed as "carry_previous").
  MapBuilder(const Config& cfg, const Store* previous, StageClock& clock);
  ~MapBuilder();
  bool on_stride(std::size_t in_span_index) const;
  /// A frame's points in the map frame into the voxel grid ("map_accumulate").
  void add_frame(const std::vector<Eigen::Vector3f>& points_map);
  /// The OctoMap cells of a keyframe's points, rays from `origin_map` ("octomap_rays"). Reads no OctoMap node, so it
  /// may run beside add_keyframe_cells() (one call at a time).
  void keyframe_cells(const std::vector<Eigen::Vector3f>& points_map, const Eigen::Vector3d& origin_map,
                      ScanInserter::Cells& out);
  /// Those cells into the OctoMap ("octomap_insert"), keyframe after keyframe.
  void add_keyframe_cells(const ScanInserter::Cells& cells);
  /// The map cloud (written by the caller), then the pruned OctoMap written to `octomap_path`.
  std::vector<Eigen::Vector3f> map_cloud() const;
  std::size_t write_octomap(const std::string& octomap_path);

 private:
  Config cfg_;
  StageClock& clock_;
  std::unique_ptr<VoxelGrid> grid_;
  std::unique_ptr<octomap::OcTree> tree_;
  std::unique_ptr<octomap::OcTree> key_tree_;  ///< empty, tree_'s resolution: the keys of the rays
  std::unique_ptr<ScanInserter> inserter_;
};

// ---- Stage 4: descriptors --------------------------------------------------------------------------------------

/// Per keyframe the (q, w) of make_extractor(name, LiDAR model, params) (descriptor.hpp). An --append keeps the
/// store's extractor and parameters.
struct DescriptorStage {
  struct Config {
    std::string extractor;    ///< make_extractor() name
    std::string params_json;  ///< its parameters; "" = defaults
  };
  /// The extractor of a build: the store's when appending to one that has descriptors, else `cfg`'s.
  static Config config_for(const BuildConfig::Descriptors& cfg, const Store* previous);
  DescriptorStage(const Config& cfg, const LidarModel& model);
  Descriptor extract(const LidarScan& scan) const { return extractor->extract(scan); }
  std::unique_ptr<DescriptorExtractor> extractor;
  std::string name, params_json;  ///< as the extractor reports them (what the manifest records)
};

// ---- Stage 5: the radio layer ----------------------------------------------------------------------------------

/// One fingerprint per Wi-Fi scan inside its run's trajectory span (position by SE(3) interpolation; scans
/// outside are counted), then the AP inventory over every fingerprint of the store (RSSI-power-weighted centroid
/// of each AP's strongest fingerprints).
struct RadioLayer {
  struct Result {
    std::size_t scans_total = 0, scans_in_span = 0, scans_outside_span = 0;
    std::vector<ApInfo> aps;
    std::size_t aps_with_position = 0;
  };
  /// Appends the new fingerprints to `fingerprints` (the previous version's, if any). Throws InputError for a
  /// Wi-Fi input with no scan inside its trajectory's span.
  static Result build(const std::vector<Run>& runs, std::uint32_t session, const BuildConfig::Radio& cfg,
                      std::vector<Fingerprint>& fingerprints);
  static std::vector<ApInfo> ap_inventory(const std::vector<Fingerprint>& fps, const BuildConfig::Radio& cfg);
};

}  // namespace radiomap::maps::detail
