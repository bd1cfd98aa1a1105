// The stages of build_store() (stages.hpp).
#include "stages.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "radiomap/angles.hpp"
#include "radiomap/error.hpp"
#include "radiomap/interpolate.hpp"
#include "radiomap/io/file_writer.hpp"
#include "radiomap/io/silence.hpp"
#include "radiomap/maps/octomap_file.hpp"

namespace radiomap::maps::detail {
namespace {

double wrap_pi(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}

}  // namespace

SerialLane::SerialLane(bool threaded, std::size_t max_waiting) : max_waiting_(std::max<std::size_t>(1, max_waiting)) {
  if (threaded) thread_ = std::thread([this] { run(); });
}

SerialLane::~SerialLane() { finish(); }

void SerialLane::post(std::uint64_t order, std::function<void()> task) {
  if (!thread_.joinable()) {  // no thread: at once
    if (failure_.error) return;
    try {
      task();
    } catch (...) {
      failure_ = {order, std::current_exception()};
    }
    return;
  }
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return waiting_.size() < max_waiting_ || failure_.error || closed_; });
  if (failure_.error || closed_) return;
  waiting_.emplace_back(order, std::move(task));
  changed_.notify_all();
}

void SerialLane::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    changed_.wait(lock, [&] { return !waiting_.empty() || closed_; });
    if (waiting_.empty()) return;
    auto [order, task] = std::move(waiting_.front());
    waiting_.pop_front();
    changed_.notify_all();
    if (failure_.error) continue;  // dropped
    lock.unlock();
    std::exception_ptr error;
    try {
      task();
    } catch (...) {
      error = std::current_exception();
    }
    task = nullptr;  // its captures released on this thread, outside the lock
    lock.lock();
    if (error) {
      failure_ = {order, error};
      changed_.notify_all();
    }
  }
}

void SerialLane::finish() {
  if (!thread_.joinable()) return;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    closed_ = true;
  }
  changed_.notify_all();
  thread_.join();
}

bool SerialLane::failed() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<bool>(failure_.error);
}

SerialLane::Failure SerialLane::failure() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return failure_;
}

FramePoses::Result FramePoses::of(const Run& run) {
  Result r;
  for (std::size_t i = 0; i < run.scans.size(); ++i) {
    ++r.total;
    const auto pose = interpolate_pose(run.trajectory, run.scans[i].stamp);
    if (!pose) {
      ++r.outside_span;
      continue;
    }
    r.in_span.push_back({i, &run.scans[i], *pose});
  }
  return r;
}

bool KeyframeSelector::offer(const Eigen::Isometry3d& T_map_robot) {
  const bool first = !have_last;
  if (have_last) travelled_m += (T_map_robot.translation() - last_position).norm();
  last_position = T_map_robot.translation();
  have_last = true;
  if (first) return true;
  const double dyaw = std::abs(wrap_pi(yaw_of(T_map_robot) - keyframe_yaw)) * 180.0 / kPi;
  return travelled_m >= config.min_distance_m || dyaw >= config.min_yaw_deg;
}

void KeyframeSelector::accept(const Eigen::Isometry3d& T_map_robot) {
  travelled_m = 0.0;
  keyframe_yaw = yaw_of(T_map_robot);
}

MapBuilder::MapBuilder(const Config& cfg, const Store* previous, StageClock& clock)
    : cfg_(cfg),
      clock_(clock),
      grid_(std::make_unique<VoxelGrid>(cfg.map.voxel_m)),
      tree_(std::make_unique<octomap::OcTree>(cfg.octomap.resolution_m)),
      key_tree_(std::make_unique<octomap::OcTree>(cfg.octomap.resolution_m)),
      inserter_(std::make_unique<ScanInserter>(cfg.threads)) {
  if (previous && !previous->map_cloud_path().empty()) {
    ScopedTimer t{clock_, "carry_previous"};
    for (const auto& p : previous->load_map_cloud()) grid_->add(p);
    check_octomap_file(previous->octomap_path());  // OcTree::readBinary trusts the file
    bool read_ok;
    {
      const io::SilenceStdStreams quiet;  // OctoMap's "Reading binary octree type" line
      read_ok = tree_->readBinary(previous->octomap_path());
    }
    if (!read_ok) throw InputError(previous->octomap_path(), "OctoMap could not read the previous version's .bt");
  }
}

MapBuilder::~MapBuilder() = default;

bool MapBuilder::on_stride(std::size_t in_span_index) const {
  return in_span_index % static_cast<std::size_t>(cfg_.map.frame_stride) == 0;
}

void MapBuilder::add_frame(const std::vector<Eigen::Vector3f>& points_map) {
  ScopedTimer t{clock_, "map_accumulate"};
  grid_->add(points_map);
}

void MapBuilder::keyframe_cells(const std::vector<Eigen::Vector3f>& points_map, const Eigen::Vector3d& o,
                                ScanInserter::Cells& out) {
  ScopedTimer t{clock_, "octomap_rays"};
  // with add_keyframe_cells(): = tree_->insertPointCloud(points, o, max_range_m, lazy_eval = true, discretize = true)
  inserter_->cells(*key_tree_, points_map, o, cfg_.octomap.max_range_m, out);
}

void MapBuilder::add_keyframe_cells(const ScanInserter::Cells& cells) {
  ScopedTimer t{clock_, "octomap_insert"};
  ScanInserter::apply(*tree_, cells);
}

std::vector<Eigen::Vector3f> MapBuilder::map_cloud() const { return grid_->centroids(VoxelOrder::kZyx); }

std::size_t MapBuilder::write_octomap(const std::string& octomap_path) {
  ScanInserter::finish(*tree_);  // inner nodes refreshed, pruned: the tree insertPointCloud + prune() gives
  const std::size_t leaves = tree_->getNumLeafNodes();
  // Serialised in memory, written by io::write_file (every write checked: a full disk is named as such).
  std::ostringstream bt(std::ios::binary);
  if (!tree_->writeBinary(bt)) throw IoError(octomap_path + ": OctoMap could not write it");
  io::write_file(octomap_path, bt.str());
  return leaves;
}

DescriptorStage::Config DescriptorStage::config_for(const BuildConfig::Descriptors& cfg, const Store* previous) {
  if (previous && !previous->extractor_name().empty())
    return {previous->extractor_name(), previous->extractor_params_json()};
  return {cfg.extractor, cfg.params_json};
}

DescriptorStage::DescriptorStage(const Config& cfg, const LidarModel& model)
    : extractor(make_extractor(cfg.extractor, model, cfg.params_json)),
      name(extractor->name()),
      params_json(extractor->params_json()) {}

RadioLayer::Result RadioLayer::build(const std::vector<Run>& runs, std::uint32_t session, const BuildConfig::Radio& cfg,
                                     std::vector<Fingerprint>& fingerprints) {
  Result r;
  for (const Run& run : runs)
    for (const WifiInput& w : run.wifi) {
      std::size_t inside = 0;
      for (const WifiScan& scan : w.scans) {
        ++r.scans_total;
        const auto pose = interpolate_pose(run.trajectory, scan.stamp);
        if (!pose) {
          ++r.scans_outside_span;
          continue;
        }
        Fingerprint fp;
        fp.stamp = scan.stamp;
        fp.position_map = pose->translation();
        fp.session = session;
        fp.readings = scan.readings;
        fingerprints.push_back(std::move(fp));
        ++inside;
      }
      r.scans_in_span += inside;
      if (inside == 0)
        throw InputError(
            w.path, "no Wi-Fi scan inside the trajectory's time span [" + std::to_string(run.trajectory.front().stamp) +
                        ", " + std::to_string(run.trajectory.back().stamp) + "] s (its " +
                        std::to_string(w.scans.size()) + " scans span [" + std::to_string(w.scans.front().stamp) +
                        ", " + std::to_string(w.scans.back().stamp) + "] s)");
    }
  r.aps = ap_inventory(fingerprints, cfg);
  for (const auto& a : r.aps) r.aps_with_position += a.position_valid ? 1 : 0;
  return r;
}

std::vector<ApInfo> RadioLayer::ap_inventory(const std::vector<Fingerprint>& fps, const BuildConfig::Radio& cfg) {
  struct Obs {
    int rssi;
    std::size_t fp;
    const ApReading* reading;
  };
  std::map<Mac, std::vector<Obs>> by_mac;
  for (std::size_t i = 0; i < fps.size(); ++i)
    for (const auto& r : fps[i].readings) by_mac[r.mac].push_back({r.rssi_dbm, i, &r});
  std::vector<ApInfo> out;
  for (auto& [mac, obs] : by_mac) {
    // Strongest first; ties by fingerprint order (deterministic).
    std::stable_sort(obs.begin(), obs.end(), [](const Obs& a, const Obs& b) { return a.rssi > b.rssi; });
    ApInfo a;
    a.mac = mac;
    a.ssid = obs.front().reading->ssid;
    a.channel = obs.front().reading->channel;
    a.times_heard = static_cast<std::uint32_t>(obs.size());
    a.strongest_rssi_dbm = obs.front().rssi;
    if (static_cast<int>(obs.size()) >= cfg.ap_min_fingerprints) {
      const std::size_t n = std::min<std::size_t>(obs.size(), static_cast<std::size_t>(cfg.ap_strongest_n));
      double wsum = 0;
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      std::vector<double> w(n);
      for (std::size_t i = 0; i < n; ++i) {
        w[i] = std::pow(10.0, (obs[i].rssi - a.strongest_rssi_dbm) / 10.0);  // received power relative to max
        c += w[i] * fps[obs[i].fp].position_map;
        wsum += w[i];
      }
      c /= wsum;
      double var = 0;
      for (std::size_t i = 0; i < n; ++i) var += w[i] * (fps[obs[i].fp].position_map - c).head<2>().squaredNorm();
      a.position_valid = true;
      a.position_map = c;
      a.position_sigma_m = std::sqrt(var / wsum);
    }
    out.push_back(std::move(a));
  }
  return out;
}

}  // namespace radiomap::maps::detail
