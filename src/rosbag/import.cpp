// radiomap import bag: a ROS 1 bag -> a run directory (import.hpp). The only file of the importer that includes
// ROS headers (rosbag_storage, roscpp serialization, the message packages).
#include "radiomap/rosbag/import.hpp"
#include "radiomap/angles.hpp"
#include "radiomap/rosbag/bag_damage.hpp"

#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/String.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cinttypes>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <exception>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "radiomap/error.hpp"
#include "radiomap/interpolate.hpp"
#include "radiomap/io/cloud.hpp"
#include "radiomap/io/esp32_log.hpp"
#include "radiomap/io/file_writer.hpp"
#include "radiomap/io/staged_dir.hpp"
#include "radiomap/io/tum.hpp"
#include "radiomap/lidar_model.hpp"
#include "radiomap/rosbag/pointcloud2.hpp"

namespace fs = std::filesystem;

namespace radiomap::rosbag {
namespace {

constexpr const char* kCloudType = "sensor_msgs/PointCloud2";
constexpr const char* kOdomType = "nav_msgs/Odometry";
constexpr const char* kPoseType = "geometry_msgs/PoseStamped";
constexpr const char* kStringType = "std_msgs/String";
constexpr std::size_t kProbeClouds = 10;  // clouds looked at to recognise the LiDAR and its ring order

std::string where(const std::string& bag, const std::string& topic, std::size_t index) {
  return bag + ": topic '" + topic + "' message " + std::to_string(index);
}

/// Deserialises messages into caller-owned objects through one reused buffer, so that a long bag does not allocate
/// (and page-fault in) a fresh cloud per message as MessageInstance::instantiate() does. Same checks as
/// instantiate(): the connection's MD5 sum must be the type's (or "*").
class MessageReader {
 public:
  template <class T>
  bool read(const ::rosbag::MessageInstance& m, T& msg) {
    const std::string& md5 = m.getMD5Sum();
    if (md5 != "*" && md5 != ros::message_traits::MD5Sum<T>::value()) return false;
    const std::uint32_t n = m.size();
    buf_.resize(n);
    ros::serialization::OStream os(buf_.data(), n);
    m.write(os);
    ros::serialization::IStream is(buf_.data(), n);
    ros::serialization::deserialize(is, msg);
    return true;
  }

 private:
  std::vector<std::uint8_t> buf_;
};

/// The kept clouds are decoded and written on a second thread while the calling thread reads the bag (rosbag's
/// chunk reads, decompression, deserialisation and the other topics). One worker takes the clouds in order, so the
/// output is what one thread would write. A worker error stops the pipeline and is rethrown on the caller's side.
class CloudPipeline {
 public:
  struct Job {
    sensor_msgs::PointCloud2 msg;
    std::size_t index = 0;
    std::string at;
  };

  CloudPipeline(std::function<void(Job&)> work, std::size_t slots) : work_(std::move(work)), jobs_(slots) {
    for (std::size_t i = 0; i < slots; ++i) free_.push_back(i);
    thread_ = std::thread([this] { run(); });
  }
  ~CloudPipeline() {
    {
      std::lock_guard<std::mutex> l(m_);
      stop_ = true;
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
  }
  /// A free job to fill (blocks while all are queued). Rethrows the worker's error.
  Job& acquire() {
    std::unique_lock<std::mutex> l(m_);
    cv_.wait(l, [&] { return !free_.empty() || error_; });
    if (error_) std::rethrow_exception(error_);
    current_ = free_.front();
    free_.pop_front();
    return jobs_[current_];
  }
  void submit() { hand(true); }
  void give_back() { hand(false); }
  /// Waits until every submitted job is done; rethrows the worker's error.
  void finish() {
    if (const auto e = drain()) std::rethrow_exception(e);
  }
  /// Waits until every submitted job is done or one failed; returns the worker's error (null if none). Every
  /// submitted cloud precedes, in the bag, the message the caller is at: its error is the first in bag order.
  std::exception_ptr drain() {
    std::unique_lock<std::mutex> l(m_);
    cv_.wait(l, [&] { return (ready_.empty() && !busy_) || error_; });
    return error_;
  }

 private:
  void hand(bool work) {
    {
      std::lock_guard<std::mutex> l(m_);
      (work ? ready_ : free_).push_back(current_);
    }
    cv_.notify_all();
  }
  void run() {
    for (;;) {
      std::size_t k;
      {
        std::unique_lock<std::mutex> l(m_);
        cv_.wait(l, [&] { return !ready_.empty() || stop_; });
        if (ready_.empty() || error_) return;
        k = ready_.front();
        ready_.pop_front();
        busy_ = true;
      }
      try {
        work_(jobs_[k]);
      } catch (...) {
        std::lock_guard<std::mutex> l(m_);
        error_ = std::current_exception();
      }
      {
        std::lock_guard<std::mutex> l(m_);
        busy_ = false;
        free_.push_back(k);
      }
      cv_.notify_all();
    }
  }

  std::function<void(Job&)> work_;
  std::vector<Job> jobs_;
  std::deque<std::size_t> free_, ready_;
  std::size_t current_ = 0;
  bool busy_ = false, stop_ = false;
  std::exception_ptr error_;
  std::mutex m_;
  std::condition_variable cv_;
  std::thread thread_;
};

std::string stamp_text(const ros::Time& t) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%" PRIu32 ".%09" PRIu32, t.sec, t.nsec);
  return buf;
}

/// Opens a bag for reading, turning rosbag's exceptions into InputError naming the bag.
void open_bag(::rosbag::Bag& bag, const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(path, "no such bag file");
  try {
    bag.open(path, ::rosbag::bagmode::Read);
  } catch (const ::rosbag::BagUnindexedException&) {
    // rosbag_storage reads nothing of a bag without its index: walk the records to say where it stops.
    throw InputError(path,
                     "the bag is not indexed (run 'rosbag reindex' on a copy): " + locate_bag_damage(path).describe());
  } catch (const ::rosbag::BagException& e) {
    throw InputError(path,
                     "cannot open the bag (" + std::string(e.what()) + "): " + locate_bag_damage(path).describe());
  }
}

std::string topic_list(const std::vector<TopicUse>& topics) {
  std::string s;
  for (const auto& t : topics) s += (s.empty() ? "" : ", ") + t.topic + " (" + t.type + ")";
  return s.empty() ? "none" : s;
}

/// The topic to read for one role: the named one (checked to exist with one of `types`), else the only topic of
/// types[0], else the only one of types[1], ... Returns an empty TopicUse when nothing fits and `required` is false.
TopicUse choose_topic(const std::string& bag, const std::vector<TopicUse>& topics, const std::string& named,
                      const std::vector<std::string>& types, const char* role, const char* option, bool required) {
  auto type_ok = [&](const std::string& t) { return std::find(types.begin(), types.end(), t) != types.end(); };
  std::string wanted;
  for (const auto& t : types) wanted += (wanted.empty() ? "" : " or ") + t;
  if (!named.empty()) {
    for (const auto& t : topics)
      if (t.topic == named) {
        if (!type_ok(t.type))
          throw InputError(where(bag, named, 0),
                           "the " + std::string(role) + " topic is " + t.type + ", expected " + wanted);
        return t;
      }
    throw InputError(bag, "no topic '" + named + "' (" + option + "); the bag has: " + topic_list(topics));
  }
  for (const auto& type : types) {
    std::vector<TopicUse> cands;
    for (const auto& t : topics)
      if (t.type == type) cands.push_back(t);
    if (cands.size() == 1) return cands[0];
    if (cands.size() > 1)
      throw UsageError(bag + ": several " + type + " topics could be the " + role + ": " + topic_list(cands) +
                       "; name one with " + option);
  }
  if (required)
    throw InputError(bag, std::string("no ") + wanted + " topic for the " + role + " (" + option +
                              "); the bag has: " + topic_list(topics));
  return {};
}

Eigen::Isometry3d pose_of(const geometry_msgs::Pose& p, const std::string& at) {
  const Eigen::Quaterniond q(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z);
  const Eigen::Vector3d t(p.position.x, p.position.y, p.position.z);
  const double n = q.norm();
  if (!t.allFinite() || !std::isfinite(n)) throw InputError(at, 0, "pose", "not finite");
  if (std::abs(n - 1.0) > 1e-3)
    throw InputError(at, 0, "pose.orientation", "quaternion is not unit (norm " + std::to_string(n) + ")");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = t;
  return T;
}

/// One TUM line's numbers as the message holds them: stamp x y z qx qy qz qw.
using TumRow = std::array<double, 8>;

/// Writes TUM lines from the messages' own numbers (io::write_tum's format; the quaternion as published, not
/// renormalised, so a bag made from TUM files gives back the same text).
void write_tum_rows(const fs::path& path, const std::vector<TumRow>& rows, const std::vector<ros::Time>& stamps,
                    const std::string& comment) {
  std::string text = "# " + comment + "\n# timestamp x y z qx qy qz qw\n";
  char line[256];
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const TumRow& r = rows[i];
    std::snprintf(line, sizeof line, "%s %.6f %.6f %.6f %.9f %.9f %.9f %.9f\n", stamp_text(stamps[i]).c_str(), r[1],
                  r[2], r[3], r[4], r[5], r[6], r[7]);
    text += line;
  }
  io::write_file(path, text);
}

/// A trajectory topic being read (odometry or ground truth).
struct PoseTopic {
  TopicUse use;
  Trajectory poses;
  std::vector<TumRow> rows;
  std::vector<ros::Time> stamps;
  std::string frame, child;  ///< header.frame_id; child_frame_id (Odometry only)
  ros::Time last;
  std::size_t index = 0;

  nav_msgs::Odometry odom_msg;
  geometry_msgs::PoseStamped pose_msg;
  MessageReader reader;

  void add(const ::rosbag::MessageInstance& m, const std::string& bag) {
    const std::string at = where(bag, use.topic, index);
    std_msgs::Header header;
    geometry_msgs::Pose pose;
    std::string child_frame;
    if (use.type == kOdomType) {
      const nav_msgs::Odometry* msg = &odom_msg;
      if (!reader.read(m, odom_msg)) throw InputError(at, "cannot be read as " + std::string(kOdomType));
      header = msg->header;
      pose = msg->pose.pose;
      child_frame = msg->child_frame_id;
    } else {
      const geometry_msgs::PoseStamped* msg = &pose_msg;
      if (!reader.read(m, pose_msg)) throw InputError(at, "cannot be read as " + std::string(kPoseType));
      header = msg->header;
      pose = msg->pose;
    }
    if (index == 0) {
      frame = header.frame_id;
      child = child_frame;
    } else {
      if (!(header.stamp > last))
        throw InputError(at, 0, "header.stamp",
                         stamp_text(header.stamp) + " is not after the previous message's " + stamp_text(last));
      if (header.frame_id != frame)
        throw InputError(at, 0, "header.frame_id", "'" + header.frame_id + "' after '" + frame + "'");
    }
    last = header.stamp;
    rows.push_back({header.stamp.toSec(), pose.position.x, pose.position.y, pose.position.z, pose.orientation.x,
                    pose.orientation.y, pose.orientation.z, pose.orientation.w});
    stamps.push_back(header.stamp);
    StampedPose sp;
    sp.stamp = header.stamp.toSec();
    sp.T_map_robot = pose_of(pose, at);
    poses.push_back(sp);
    ++index;
  }
};

/// What the first clouds show about the LiDAR: per ring id, the mean elevation of its points.
struct Probe {
  std::vector<double> sum_deg;
  std::vector<std::size_t> count;
  std::uint32_t organised_height = 0;
  bool has_ring = false;
  std::size_t clouds = 0;

  std::vector<double> means() const {
    std::vector<double> m(sum_deg.size(), std::nan(""));
    for (std::size_t r = 0; r < m.size(); ++r)
      if (count[r] > 0) m[r] = sum_deg[r] / static_cast<double>(count[r]);
    return m;
  }
};

CloudLayout layout_of(const sensor_msgs::PointCloud2& c) {
  CloudLayout l;
  l.height = c.height;
  l.width = c.width;
  l.is_bigendian = c.is_bigendian;
  l.point_step = c.point_step;
  l.row_step = c.row_step;
  for (const auto& f : c.fields) l.fields.push_back({f.name, f.offset, f.datatype, f.count});
  return l;
}

/// The message of InputError `e` without its "<file>:<line>: " prefix.
std::string problem_of(const InputError& e) {
  std::string w = e.what();
  const std::string prefix = e.file() + ":" + (e.line() ? std::to_string(e.line()) + ":" : "");
  if (w.rfind(prefix, 0) == 0) w = w.substr(prefix.size());
  while (!w.empty() && w.front() == ' ') w.erase(w.begin());
  return w;
}

double round6(double v) { return std::round(v * 1e6) / 1e6; }

}  // namespace

std::vector<TopicUse> list_bag_topics(const std::string& bag_path) {
  ::rosbag::Bag bag;
  open_bag(bag, bag_path);
  std::map<std::string, TopicUse> by_topic;
  try {
    ::rosbag::View all(bag);
    for (const auto* c : all.getConnections()) {
      auto& t = by_topic[c->topic];
      if (!t.type.empty() && t.type != c->datatype)
        throw InputError(bag_path, 0, "topic " + c->topic,
                         "published with two types (" + t.type + ", " + c->datatype + ")");
      t.topic = c->topic;
      t.type = c->datatype;
    }
    for (auto& [name, t] : by_topic) t.messages = ::rosbag::View(bag, ::rosbag::TopicQuery(name)).size();
  } catch (const ::rosbag::BagException& e) {
    throw InputError(bag_path, std::string("cannot read the bag's index: ") + e.what());
  }
  std::vector<TopicUse> out;
  for (auto& [name, t] : by_topic) out.push_back(t);
  return out;
}

BagImportResult import_bag(const std::string& bag_path, const std::string& out_dir, const BagImportOptions& opt) {
  if (opt.lidar_stride < 1) throw UsageError("import bag: --lidar-stride must be >= 1");
  if (opt.ring_order != "auto" && opt.ring_order != "up" && opt.ring_order != "down")
    throw UsageError("import bag: --ring-order must be auto, up or down (not '" + opt.ring_order + "')");
  fs::path final_out = fs::path(out_dir).lexically_normal();
  if (final_out.filename().empty()) final_out = final_out.parent_path();
  std::error_code ec;
  if (fs::exists(final_out, ec) && !opt.force)
    throw UsageError(final_out.string() + ": already exists (use --force to replace it)");
  // A user-given model is checked before the bag is read.
  std::optional<LidarModel> given;
  if (!opt.lidar_model.empty()) given = lidar_model_from_option(opt.lidar_model);

  BagImportResult res;
  res.bag = bag_path;
  res.out_dir = final_out.string();
  res.bag_bytes = fs::file_size(bag_path, ec);
  const std::vector<TopicUse> topics = list_bag_topics(bag_path);
  res.cloud = choose_topic(bag_path, topics, opt.cloud_topic, {kCloudType}, "LiDAR", "--cloud-topic", false);
  res.odometry =
      choose_topic(bag_path, topics, opt.odom_topic, {kOdomType, kPoseType}, "trajectory", "--odom-topic", true);
  res.wifi = choose_topic(bag_path, topics, opt.wifi_topic, {kStringType}, "Wi-Fi", "--wifi-topic", false);
  if (!opt.gt_topic.empty())
    res.ground_truth =
        choose_topic(bag_path, topics, opt.gt_topic, {kOdomType, kPoseType}, "ground truth", "--gt-topic", true);
  if (res.cloud.topic.empty() && res.wifi.topic.empty())
    throw InputError(bag_path, "neither a " + std::string(kCloudType) + " nor a " + kStringType +
                                   " topic: nothing to import (the bag has: " + topic_list(topics) + ")");
  if (res.ground_truth.topic == res.odometry.topic && !res.ground_truth.topic.empty())
    throw UsageError("import bag: --gt-topic and the odometry are the same topic '" + res.odometry.topic + "'");

  ::rosbag::Bag bag;
  open_bag(bag, bag_path);
  std::string reading = res.odometry.topic;  // the topic of the message being read, for rosbag's own errors
  std::size_t reading_index = 0;
  try {
    // 1. Probe: the first clouds' per-ring elevations give the ring order and, without --lidar-model, the model.
    Probe probe;
    if (!res.cloud.topic.empty()) {
      reading = res.cloud.topic;
      ::rosbag::View v(bag, ::rosbag::TopicQuery(res.cloud.topic));
      for (const ::rosbag::MessageInstance& m : v) {
        if (probe.clouds == kProbeClouds) break;
        reading_index = probe.clouds;
        const std::string at = where(bag_path, res.cloud.topic, probe.clouds);
        const auto msg = m.instantiate<sensor_msgs::PointCloud2>();
        if (!msg) throw InputError(at, "cannot be read as " + std::string(kCloudType));
        const DecodedCloud d =
            decode_pointcloud2(layout_of(*msg), msg->data.data(), msg->data.size(), msg->header.stamp.toSec(), at);
        ++probe.clouds;
        if (msg->height > 1) probe.organised_height = std::max(probe.organised_height, msg->height);
        if (d.scan.ring.empty()) continue;
        probe.has_ring = true;
        if (probe.sum_deg.size() < static_cast<std::size_t>(d.max_ring + 1)) {
          probe.sum_deg.resize(static_cast<std::size_t>(d.max_ring + 1), 0.0);
          probe.count.resize(probe.sum_deg.size(), 0);
        }
        for (std::size_t i = 0; i < d.scan.points.size(); ++i) {
          const auto& p = d.scan.points[i];
          const double el = rad_to_deg(std::atan2(double(p.z()), std::hypot(double(p.x()), double(p.y()))));
          probe.sum_deg[d.scan.ring[i]] += el;
          ++probe.count[d.scan.ring[i]];
        }
      }
    }
    std::vector<double> ring_el = probe.means();
    bool flip = false;
    if (probe.has_ring) {
      if (opt.ring_order == "auto") {
        int up = 0, down = 0;
        double prev = std::nan("");
        for (double e : ring_el) {
          if (!std::isfinite(e)) continue;
          if (std::isfinite(prev)) (e > prev ? up : down) += 1;
          prev = e;
        }
        if (up > 0 && down > 0)
          throw InputError(where(bag_path, res.cloud.topic, 0), 0, "ring",
                           "the ring numbers follow the elevation neither up nor down (" + std::to_string(up) +
                               " steps up, " + std::to_string(down) +
                               " down in the first clouds): a raw laser order? give --ring-order up|down");
        flip = down > 0;
      } else {
        flip = opt.ring_order == "down";
      }
      res.ring_order = flip ? "down (renumbered: 0 = lowest)" : "up";
    }
    int rings_seen =
        probe.organised_height > 1 ? static_cast<int>(probe.organised_height) : static_cast<int>(ring_el.size());
    if (probe.has_ring) rings_seen = std::max(rings_seen, static_cast<int>(ring_el.size()));
    if (flip) {  // renumber so that ring 0 is the lowest; against a given model, its ring count decides
      const int R = given ? std::max(given->rings, rings_seen) : rings_seen;
      std::vector<double> r(static_cast<std::size_t>(R), std::nan(""));
      for (std::size_t i = 0; i < ring_el.size(); ++i) r[static_cast<std::size_t>(R) - 1 - i] = ring_el[i];
      ring_el = r;
    }
    if (!res.cloud.topic.empty()) {
      char spread[96] = "no ring field";
      if (probe.has_ring) {
        double lo = 1e9, hi = -1e9;
        for (double e : ring_el)
          if (std::isfinite(e)) lo = std::min(lo, e), hi = std::max(hi, e);
        std::snprintf(spread, sizeof spread, "%d rings, elevations %+.2f..%+.2f deg", rings_seen, lo, hi);
      }
      if (given) {
        res.lidar_model = *given;
        res.lidar_model_source = "option";
        for (std::size_t r = 0; r < ring_el.size() && static_cast<int>(r) < given->rings; ++r) {
          const int ring = static_cast<int>(r);
          if (!std::isfinite(ring_el[r])) continue;
          const double d = ring_el[r] - given->ring_elevation_deg(ring);
          if (std::abs(d) > 1.0) {
            char buf[160];
            std::snprintf(buf, sizeof buf, "ring %d: the clouds' mean elevation %+.2f deg is %.2f deg off the model's",
                          ring, ring_el[r], d);
            res.notes.push_back(buf);
            break;
          }
        }
      } else {
        if (!probe.has_ring)
          throw UsageError(bag_path + ": the clouds of '" + res.cloud.topic +
                           "' have no ring field, so the LiDAR cannot be recognised: give --lidar-model");
        const auto hits = recognise_lidar(ring_el, rings_seen);
        std::string known;
        for (const auto& n : LidarModel::preset_names()) known += (known.empty() ? "" : ", ") + n;
        if (hits.empty())
          throw UsageError(bag_path + ": no known LiDAR has what the clouds of '" + res.cloud.topic + "' show (" +
                           spread + "): give --lidar-model NAME or a calibration file (known: " + known + ")");
        if (hits.size() > 1) {
          std::string h;
          for (const auto& n : hits) h += (h.empty() ? "" : ", ") + n;
          throw UsageError(bag_path + ": the clouds fit several LiDAR models (" + h + "): give --lidar-model");
        }
        res.lidar_model = LidarModel::by_name(hits[0]);
        res.lidar_model_source = std::string("recognised (") + spread + ")";
      }
    }

    // 2. Everything, in the bag's time order, into a staging folder beside the output.
    if (fs::exists(final_out, ec) && !fs::is_directory(final_out, ec))
      throw UsageError(final_out.string() + ": exists and is not a directory");
    io::StagedDirectory stage(final_out.string(), opt.force);
    const fs::path tmp(stage.path());
    if (!res.cloud.topic.empty()) fs::create_directories(tmp / "lidar");

    PoseTopic odom;
    odom.use = res.odometry;
    PoseTopic gt;
    gt.use = res.ground_truth;
    std::vector<std::string> chosen = {res.odometry.topic};
    for (const auto* t : {&res.cloud, &res.wifi, &res.ground_truth})
      if (!t->topic.empty()) chosen.push_back(t->topic);
    ::rosbag::View view(bag, ::rosbag::TopicQuery(chosen));
    const std::size_t total = view.size();
    std::size_t done = 0, cloud_index = 0, wifi_index = 0;
    ros::Time last_cloud;
    std::string times;
    std::string wifi_text = "# radiomap-esp32-log v1\n# t_s,scan,mac,rssi_dbm,channel,ssid\n";
    std::vector<std::size_t> wifi_line_message = {0, 0};  // message index of each line of wifi_text (1-based)
    const int model_rings = res.lidar_model.rings;
    MessageReader reader;
    std_msgs::String string_msg;
    DecodedCloud d;
    std::string pcd;
    // The worker's side: decode, check and renumber rings, write the PCD (touches only d, pcd, times, res' counts).
    auto write_cloud = [&](CloudPipeline::Job& job) {
      const sensor_msgs::PointCloud2* msg = &job.msg;
      decode_pointcloud2(layout_of(*msg), msg->data.data(), msg->data.size(), msg->header.stamp.toSec(), job.at, d);
      for (auto& r : d.scan.ring) {
        if (r >= model_rings)
          throw InputError(job.at, 0, "ring",
                           "ring " + std::to_string(r) + " but the LiDAR model '" + res.lidar_model.name + "' has " +
                               std::to_string(model_rings) + " rings");
        if (flip) r = static_cast<std::uint16_t>(model_rings - 1 - r);
      }
      if (res.point_time_field.empty())
        res.point_time_field = d.time_field == PointTimeField::kVelodyneTime        ? "time"
                               : d.time_field == PointTimeField::kOusterT           ? "t"
                               : d.time_field == PointTimeField::kAbsoluteTimestamp ? "timestamp"
                                                                                    : "";
      char name[32];
      std::snprintf(name, sizeof name, "%06zu.pcd", job.index);
      io::pcd_binary_bytes(d.scan, io::pcd_fields_of(d.scan), pcd);
      io::write_file(tmp / "lidar" / name, pcd);
      times += stamp_text(msg->header.stamp) + "\n";
      ++res.frames;
      res.points += d.scan.points.size();
      res.points_dropped_invalid += d.dropped_invalid;
    };
    CloudPipeline pipe(write_cloud, 4);
    try {
      for (const ::rosbag::MessageInstance& m : view) {
        const std::string& topic = m.getTopic();
        reading = topic;
        if (topic == res.odometry.topic) {
          reading_index = odom.index;
          odom.add(m, bag_path);
        } else if (topic == res.ground_truth.topic) {
          reading_index = gt.index;
          gt.add(m, bag_path);
        } else if (topic == res.cloud.topic) {
          reading_index = cloud_index;
          const std::string at = where(bag_path, topic, cloud_index);
          CloudPipeline::Job& job = pipe.acquire();
          const sensor_msgs::PointCloud2* msg = &job.msg;
          if (!reader.read(m, job.msg)) {
            pipe.give_back();
            throw InputError(at, "cannot be read as " + std::string(kCloudType));
          }
          if (cloud_index == 0) {
            res.lidar_frame = msg->header.frame_id;
          } else {
            std::string problem, field;
            if (!(msg->header.stamp > last_cloud)) {
              field = "header.stamp";
              problem = stamp_text(msg->header.stamp) + " is not after the previous cloud's " + stamp_text(last_cloud);
            } else if (msg->header.frame_id != res.lidar_frame) {
              field = "header.frame_id";
              problem = "'" + msg->header.frame_id + "' after '" + res.lidar_frame + "'";
            }
            if (!problem.empty()) {
              pipe.give_back();
              throw InputError(at, 0, field, problem);
            }
          }
          last_cloud = msg->header.stamp;
          if (cloud_index % static_cast<std::size_t>(opt.lidar_stride) == 0) {
            job.index = cloud_index;
            job.at = at;
            pipe.submit();
          } else {
            pipe.give_back();
          }
          ++cloud_index;
        } else if (topic == res.wifi.topic) {
          reading_index = wifi_index;
          if (!reader.read(m, string_msg))
            throw InputError(where(bag_path, topic, wifi_index), "cannot be read as " + std::string(kStringType));
          std::size_t start = 0;
          const std::string& s = string_msg.data;
          while (start <= s.size()) {
            std::size_t end = s.find('\n', start);
            if (end == std::string::npos) end = s.size();
            std::string line = s.substr(start, end - start);
            if (!line.empty() && line.back() == '\r') line.pop_back();
            if (!line.empty() && line[0] != '#') {
              wifi_text += line + "\n";
              wifi_line_message.push_back(wifi_index);
            }
            start = end + 1;
          }
          ++wifi_index;
        }
        report_progress(opt.progress, "import", ++done, total);
      }
    } catch (...) {
      if (const auto e = pipe.drain()) std::rethrow_exception(e);  // an earlier cloud failed first
      throw;
    }
    pipe.finish();
    reading_index = 0;
    if (odom.poses.empty()) throw InputError(where(bag_path, res.odometry.topic, 0), "no message on the topic");
    res.map_frame = odom.frame;
    res.robot_frame = odom.child;
    res.poses = odom.poses.size();
    const std::string odom_what = res.odometry.topic + " (" + res.odometry.type + "), T_" +
                                  (odom.frame.empty() ? "map" : odom.frame) + "_" +
                                  (odom.child.empty() ? "robot" : odom.child);
    write_tum_rows(tmp / "trajectory_estimate.tum", odom.rows, odom.stamps, "radiomap import: " + odom_what);
    if (!res.ground_truth.topic.empty()) {
      if (gt.poses.empty()) throw InputError(where(bag_path, res.ground_truth.topic, 0), "no message on the topic");
      res.gt_poses = gt.poses.size();
      write_tum_rows(tmp / "trajectory_gt.tum", gt.rows, gt.stamps,
                     "radiomap import: ground truth " + res.ground_truth.topic + " (" + res.ground_truth.type + ")");
    }
    const double t0 = odom.poses.front().stamp, t1 = odom.poses.back().stamp;
    if (!res.cloud.topic.empty()) {
      if (res.frames == 0) throw InputError(where(bag_path, res.cloud.topic, 0), "no message on the topic");
      io::write_file(tmp / "lidar" / "times.txt", times);
      std::size_t k = 0;
      for (std::size_t start = 0; start < times.size(); ++k) {
        const std::size_t end = times.find('\n', start);
        const double t = std::stod(times.substr(start, end - start));
        if (t < t0 || t > t1) ++res.frames_outside_trajectory;
        start = end + 1;
      }
    }
    if (!res.wifi.topic.empty()) {
      const fs::path wifi_path = tmp / "wifi.log";
      io::write_file(wifi_path, wifi_text);
      std::vector<WifiScan> scans;
      try {
        scans = io::read_esp32_log(wifi_path.string());
      } catch (const InputError& e) {
        const std::size_t msg_index =
            e.line() > 0 && e.line() <= wifi_line_message.size() ? wifi_line_message[e.line() - 1] : 0;
        throw InputError(where(bag_path, res.wifi.topic, msg_index), problem_of(e));
      }
      // Scan stamps must increase (build's logs are strict): find the message that starts each scan.
      std::vector<std::size_t> scan_message;
      std::string prev_counter;
      std::size_t ln = 0;
      for (std::size_t pos = 0; pos < wifi_text.size(); ++ln) {
        const std::size_t end = wifi_text.find('\n', pos);
        const std::string line = wifi_text.substr(pos, end - pos);
        pos = end + 1;
        if (line.empty() || line[0] == '#') continue;
        const std::size_t c1 = line.find(','), c2 = line.find(',', c1 + 1);
        const std::string counter = line.substr(c1 + 1, c2 - c1 - 1);
        if (counter != prev_counter || scan_message.empty()) scan_message.push_back(wifi_line_message[ln]);
        prev_counter = counter;
      }
      for (std::size_t i = 1; i < scans.size(); ++i)
        if (!(scans[i].stamp > scans[i - 1].stamp))
          throw InputError(where(bag_path, res.wifi.topic, scan_message[i]), 0, "t_s",
                           "the scan's stamp " + std::to_string(scans[i].stamp) + " is not after the previous scan's " +
                               std::to_string(scans[i - 1].stamp));
      res.wifi_scans = scans.size();
      for (const auto& s : scans) {
        res.wifi_records += s.readings.size();
        if (s.stamp < t0 || s.stamp > t1) ++res.wifi_scans_outside_trajectory;
      }
      if (res.wifi_scans_outside_trajectory == scans.size())
        res.notes.push_back("no Wi-Fi scan lies inside the trajectory's time span: is the ESP32 clock the ROS clock?");
      if (!gt.poses.empty()) {
        Trajectory wgt;
        for (const auto& s : scans)
          if (const auto T = interpolate_pose(gt.poses, s.stamp)) wgt.push_back({s.stamp, *T});
        if (wgt.size() == scans.size())
          io::write_tum((tmp / "wifi_gt.tum").string(), wgt,
                        "radiomap import: ground truth at each Wi-Fi scan stamp (mean of its record times)");
        else
          res.notes.push_back("wifi_gt.tum not written: " + std::to_string(scans.size() - wgt.size()) +
                              " Wi-Fi scans lie outside the ground truth's span");
      }
    }
    if (res.frames_outside_trajectory > 0)
      res.notes.push_back(std::to_string(res.frames_outside_trajectory) +
                          " clouds lie outside the odometry's time span (build skips them: no extrapolation)");
    if (!res.lidar_frame.empty() && !res.robot_frame.empty() && res.lidar_frame != res.robot_frame)
      res.notes.push_back("the clouds are in frame '" + res.lidar_frame + "', the odometry's child frame is '" +
                          res.robot_frame + "': radiomap takes the LiDAR frame to be the robot frame (no tf)");

    // 3. run.json (keys in this order; no wall-clock time, so the same bag gives the same bytes).
    nlohmann::ordered_json j;
    j["format"] = "radiomap-run v1";
    j["run"] = final_out.filename().string();
    j["source"] = "ros1-bag";
    j["bag"] = fs::path(bag_path).filename().string();
    j["bag_bytes"] = res.bag_bytes;
    auto topic_json = [](const TopicUse& t) {
      return t.topic.empty() ? nlohmann::ordered_json()
                             : nlohmann::ordered_json{{"topic", t.topic}, {"type", t.type}, {"messages", t.messages}};
    };
    j["topics"] = {{"lidar", topic_json(res.cloud)},
                   {"odometry", topic_json(res.odometry)},
                   {"wifi", topic_json(res.wifi)},
                   {"ground_truth", topic_json(res.ground_truth)}};
    j["frames_named"] = {{"map", res.map_frame}, {"robot", res.robot_frame}, {"lidar", res.lidar_frame}};
    if (res.frames > 0) {
      const bool preset = [&] {
        for (const auto& n : LidarModel::preset_names())
          if (n == res.lidar_model.name)
            return lidar_model_to_json(LidarModel::by_name(n)) == lidar_model_to_json(res.lidar_model);
        return false;
      }();
      j["lidar_model"] = preset ? nlohmann::ordered_json(res.lidar_model.name)
                                : nlohmann::ordered_json::parse(lidar_model_to_json(res.lidar_model));
      j["lidar_model_source"] = res.lidar_model_source;
      j["lidar_rate_hz"] = res.lidar_model.rate_hz;
      j["lidar_format"] = "pcd";
      j["lidar_stride"] = opt.lidar_stride;
      j["ring_order"] = res.ring_order;
      j["point_time_field"] = res.point_time_field;
    }
    j["start_time_s"] = round6(t0);
    j["end_time_s"] = round6(t1);
    j["duration_s"] = round6(t1 - t0);
    double length = 0;
    for (std::size_t i = 1; i < odom.poses.size(); ++i)
      length += (odom.poses[i].T_map_robot.translation() - odom.poses[i - 1].T_map_robot.translation()).norm();
    j["length_m"] = round6(length);
    j["poses"] = res.poses;
    j["frames"] = res.frames;
    j["points"] = res.points;
    j["points_dropped_invalid"] = res.points_dropped_invalid;
    j["frames_outside_trajectory"] = res.frames_outside_trajectory;
    j["wifi_scans"] = res.wifi_scans;
    j["wifi_records"] = res.wifi_records;
    j["wifi_scans_outside_trajectory"] = res.wifi_scans_outside_trajectory;
    nlohmann::ordered_json files = {{"trajectory_estimate", "trajectory_estimate.tum"}};
    if (res.gt_poses) files["trajectory_gt"] = "trajectory_gt.tum";
    if (res.frames) {
      files["lidar_dir"] = "lidar";
      files["lidar_times"] = "lidar/times.txt";
    }
    if (!res.wifi.topic.empty()) files["wifi_log"] = "wifi.log";
    if (fs::exists(tmp / "wifi_gt.tum")) files["wifi_gt"] = "wifi_gt.tum";
    j["files"] = files;
    j["notes"] = res.notes;
    io::write_file(tmp / "run.json", j.dump(2) + "\n");
    stage.publish();
  } catch (const ::rosbag::BagException& e) {
    throw InputError(where(bag_path, reading, reading_index),
                     std::string("cannot read the bag (") + e.what() + "): truncated or damaged?");
  } catch (const fs::filesystem_error& e) {
    throw IoError(std::string("import bag: ") + e.what());
  }
  return res;
}

}  // namespace radiomap::rosbag
