// A run directory -> a ROS 1 bag (export.hpp), through rosbag_storage.
#include "radiomap/rosbag/export.hpp"

#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/String.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "radiomap/error.hpp"
#include "radiomap/io/atomic_file.hpp"
#include "radiomap/io/cloud.hpp"
#include "radiomap/io/esp32_log.hpp"
#include "radiomap/io/scan_dir.hpp"
#include "radiomap/io/text.hpp"
#include "radiomap/io/tum.hpp"

namespace fs = std::filesystem;

namespace radiomap::rosbag {
namespace {

ros::Time ros_time(double t, const std::string& what) {
  if (!(t >= 0) || !(t < 4294967295.0)) throw InputError(what, "stamp " + std::to_string(t) + " outside ROS 1 time");
  // Round to the nanosecond (the files print 9 decimals), never through a double that may fall just below.
  const double sec = std::floor(t);
  auto nsec = static_cast<std::int64_t>(std::llround((t - sec) * 1e9));
  auto s = static_cast<std::int64_t>(sec);
  if (nsec >= 1000000000) {
    nsec -= 1000000000;
    ++s;
  }
  return ros::Time(static_cast<std::uint32_t>(s), static_cast<std::uint32_t>(nsec));
}

/// Parses a stamp printed as "S.NNNNNNNNN" (times.txt) exactly; other spellings go through ros_time().
ros::Time stamp_of_text(const std::string& text, const std::string& what) {
  const std::size_t dot = text.find('.');
  if (dot != std::string::npos && text.size() - dot - 1 == 9 && dot > 0 &&
      text.find_first_not_of("0123456789.") == std::string::npos) {
    return ros::Time(static_cast<std::uint32_t>(std::strtoul(text.substr(0, dot).c_str(), nullptr, 10)),
                     static_cast<std::uint32_t>(std::strtoul(text.substr(dot + 1).c_str(), nullptr, 10)));
  }
  return ros_time(std::stod(text), what);
}

/// A TUM file's lines as written (io::read_tum checks them first): the exact stamp and the 7 numbers, so that
/// the bag carries what the file says (the quaternion not renormalised) and an import gives back the same text.
struct TumLine {
  ros::Time t;
  double v[7];
};
std::vector<TumLine> read_tum_lines(const std::string& path) {
  io::read_tum(path);  // validates (fields, finite, unit quaternion, increasing stamps)
  std::vector<TumLine> out;
  const auto lines = io::read_lines(path);
  for (std::size_t n = 0; n < lines.size(); ++n) {
    const auto tok = io::split_ws(lines[n]);
    if (tok.empty() || tok[0][0] == '#') continue;
    TumLine l;
    l.t = stamp_of_text(tok[0], path);
    for (int k = 0; k < 7; ++k) l.v[k] = io::parse_double(tok[static_cast<std::size_t>(k) + 1], path, n + 1, "pose");
    out.push_back(l);
  }
  return out;
}

void set_pose(geometry_msgs::Pose& p, const TumLine& l) {
  p.position.x = l.v[0];
  p.position.y = l.v[1];
  p.position.z = l.v[2];
  p.orientation.x = l.v[3];
  p.orientation.y = l.v[4];
  p.orientation.z = l.v[5];
  p.orientation.w = l.v[6];
}

sensor_msgs::PointField field(const char* name, std::uint32_t offset, std::uint8_t type) {
  sensor_msgs::PointField f;
  f.name = name;
  f.offset = offset;
  f.datatype = type;
  f.count = 1;
  return f;
}

/// velodyne_pointcloud's XYZIRT layout: x y z intensity (float32) ring (uint16) time (float32), 22 bytes a point.
void fill_velodyne_cloud(sensor_msgs::PointCloud2& c, const LidarScan& scan) {
  using PF = sensor_msgs::PointField;
  c.fields = {field("x", 0, PF::FLOAT32),          field("y", 4, PF::FLOAT32),    field("z", 8, PF::FLOAT32),
              field("intensity", 12, PF::FLOAT32), field("ring", 16, PF::UINT16), field("time", 18, PF::FLOAT32)};
  const std::size_t n = scan.points.size();
  c.height = 1;
  c.width = static_cast<std::uint32_t>(n);
  c.is_bigendian = false;
  c.point_step = 22;
  c.row_step = c.point_step * c.width;
  c.is_dense = true;
  c.data.assign(static_cast<std::size_t>(c.row_step), 0);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint8_t* p = c.data.data() + i * c.point_step;
    std::memcpy(p, scan.points[i].data(), 12);
    const float in = i < scan.intensity.size() ? scan.intensity[i] : 0.0f;
    std::memcpy(p + 12, &in, 4);
    const std::uint16_t ring = i < scan.ring.size() ? scan.ring[i] : 0;
    std::memcpy(p + 16, &ring, 2);
    const float t = 0.0f;  // the simulated sweep is instantaneous (deskewed)
    std::memcpy(p + 18, &t, 4);
  }
}

enum class Kind { kOdom, kGt, kCloud, kWifi };
struct Item {
  ros::Time t;
  Kind kind;
  std::size_t index;
};

}  // namespace

BagCompression bag_compression_from_name(const std::string& name) {
  if (name == "none") return BagCompression::kNone;
  if (name == "bz2") return BagCompression::kBz2;
  if (name == "lz4") return BagCompression::kLz4;
  throw UsageError("unknown bag compression '" + name + "' (none, bz2, lz4)");
}

BagExportResult export_run_bag(const std::string& run_dir, const std::string& bag_path,
                               const BagExportOptions& options) {
  const fs::path dir(run_dir);
  const fs::path est_path = dir / "trajectory_estimate.tum", gt_path = dir / "trajectory_gt.tum";
  const fs::path wifi_path = dir / "wifi.log", lidar_dir = dir / "lidar";
  std::error_code ec;
  if (!fs::is_regular_file(est_path, ec)) throw InputError(est_path.string(), "missing (the run's odometry)");
  const std::vector<TumLine> est = read_tum_lines(est_path.string());
  std::vector<TumLine> gt;
  if (fs::is_regular_file(gt_path, ec)) gt = read_tum_lines(gt_path.string());
  std::vector<io::ScanFile> clouds;
  std::vector<std::string> cloud_stamps;  // exact text of times.txt when the directory has one
  if (fs::is_directory(lidar_dir, ec)) {
    clouds = io::list_scans(lidar_dir.string()).files;
    if (fs::is_regular_file(lidar_dir / "times.txt", ec))
      for (const auto& l : io::read_lines((lidar_dir / "times.txt").string()))
        if (!io::split_ws(l).empty()) cloud_stamps.push_back(io::split_ws(l)[0]);
    if (cloud_stamps.size() != clouds.size()) cloud_stamps.clear();
  }
  // Wi-Fi: the log's lines grouped by scan counter, each group one message.
  std::vector<std::string> wifi_msgs;
  std::vector<ros::Time> wifi_times;
  if (fs::is_regular_file(wifi_path, ec)) {
    const auto scans = io::read_esp32_log(wifi_path.string());  // validates the log
    (void)scans;
    std::string counter;
    double last_t = 0;
    for (const auto& line : io::read_lines(wifi_path.string())) {
      if (line.empty() || line[0] == '#') continue;
      const auto f = io::split_char(line, ',');
      if (wifi_msgs.empty() || f[1] != counter) {
        if (!wifi_msgs.empty()) wifi_times.push_back(ros_time(last_t, wifi_path.string()));
        wifi_msgs.emplace_back();
        counter = f[1];
      } else {
        wifi_msgs.back() += "\n";
      }
      wifi_msgs.back() += line;
      last_t = std::stod(f[0]);
    }
    if (!wifi_msgs.empty()) wifi_times.push_back(ros_time(last_t, wifi_path.string()));
  }

  std::vector<Item> items;
  for (std::size_t i = 0; i < est.size(); ++i) items.push_back({est[i].t, Kind::kOdom, i});
  for (std::size_t i = 0; i < gt.size(); ++i) items.push_back({gt[i].t, Kind::kGt, i});
  for (std::size_t i = 0; i < clouds.size(); ++i)
    items.push_back({cloud_stamps.empty() ? ros_time(clouds[i].stamp, clouds[i].path)
                                          : stamp_of_text(cloud_stamps[i], clouds[i].path),
                     Kind::kCloud, i});
  for (std::size_t i = 0; i < wifi_msgs.size(); ++i) items.push_back({wifi_times[i], Kind::kWifi, i});
  std::stable_sort(items.begin(), items.end(), [](const Item& a, const Item& b) {
    return a.t < b.t || (a.t == b.t && static_cast<int>(a.kind) < static_cast<int>(b.kind));
  });

  BagExportResult res;
  io::publish_file(bag_path, [&](const std::string& tmp) {
    ::rosbag::Bag bag;
    try {
      bag.open(tmp, ::rosbag::bagmode::Write);
      bag.setCompression(options.compression == BagCompression::kBz2   ? ::rosbag::compression::BZ2
                         : options.compression == BagCompression::kLz4 ? ::rosbag::compression::LZ4
                                                                       : ::rosbag::compression::Uncompressed);
      bag.setChunkThreshold(options.chunk_threshold_bytes);
      std::size_t done = 0;
      for (const Item& it : items) {
        if (it.kind == Kind::kOdom) {
          nav_msgs::Odometry o;
          o.header.seq = static_cast<std::uint32_t>(it.index);
          o.header.stamp = it.t;
          o.header.frame_id = "odom";
          o.child_frame_id = "base_link";
          set_pose(o.pose.pose, est[it.index]);
          bag.write(options.odom_topic, it.t, o);
          ++res.poses;
        } else if (it.kind == Kind::kGt) {
          geometry_msgs::PoseStamped p;
          p.header.seq = static_cast<std::uint32_t>(it.index);
          p.header.stamp = it.t;
          p.header.frame_id = "odom";
          set_pose(p.pose, gt[it.index]);
          bag.write(options.gt_topic, it.t, p);
          ++res.gt_poses;
        } else if (it.kind == Kind::kCloud) {
          const LidarScan scan = io::read_scan(clouds[it.index].path, io::CloudReadOptions{true});
          sensor_msgs::PointCloud2 c;
          const std::string stem = fs::path(clouds[it.index].path).stem().string();
          c.header.seq = stem.find_first_not_of("0123456789") == std::string::npos && !stem.empty()
                             ? static_cast<std::uint32_t>(std::strtoul(stem.c_str(), nullptr, 10))
                             : static_cast<std::uint32_t>(it.index);
          c.header.stamp = it.t;
          c.header.frame_id = "velodyne";
          fill_velodyne_cloud(c, scan);
          bag.write(options.cloud_topic, it.t, c);
          ++res.clouds;
        } else {
          std_msgs::String s;
          s.data = wifi_msgs[it.index];
          bag.write(options.wifi_topic, it.t, s);
          ++res.wifi_scans;
        }
        report_progress(options.progress, "bag", ++done, items.size());
      }
      bag.close();
    } catch (const ::rosbag::BagException& e) {
      throw IoError(bag_path + ": cannot write the bag: " + e.what());
    }
  });
  res.bytes = fs::file_size(bag_path, ec);
  return res;
}

}  // namespace radiomap::rosbag
