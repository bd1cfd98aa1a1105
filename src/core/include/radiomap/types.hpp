#pragma once
/// @file types.hpp
/// Plain data shared by every radiomap stage. No PCL, VTK or OpenCV here: this header is included everywhere.
///
/// Frames: `map` is the survey's fixed frame (x east/forward, z up, metres); `robot` is the platform's base
/// frame; `lidar` is the sensor frame (this project assumes the LiDAR frame is the robot frame unless a store
/// says otherwise). A transform named `T_a_b` maps coordinates in frame b to frame a: p_a = T_a_b * p_b.
/// Times are seconds (double) on the survey's clock.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

namespace radiomap {

/// A timestamped pose of the robot in the map frame.
struct StampedPose {
  double stamp = 0.0;  ///< [s]
  Eigen::Isometry3d T_map_robot = Eigen::Isometry3d::Identity();
};

/// A trajectory: poses sorted by strictly increasing stamp.
using Trajectory = std::vector<StampedPose>;

/// One LiDAR sweep in the sensor frame.
struct LidarScan {
  double stamp = 0.0;                   ///< [s] time of the sweep
  std::vector<Eigen::Vector3f> points;  ///< [m] sensor frame
  std::vector<float> intensity;         ///< same size as points, or empty
  std::vector<std::uint16_t> ring;      ///< laser ring of each point (0 = lowest), or empty when unknown
};

/// A MAC address (BSSID) packed into the low 48 bits.
using Mac = std::uint64_t;

/// Parses "aa:bb:cc:dd:ee:ff" (also '-' separated, either case). Returns false when it is not a MAC.
bool parse_mac(const std::string& text, Mac& out);
/// Formats as lower-case "aa:bb:cc:dd:ee:ff".
std::string format_mac(Mac mac);

/// One access point heard in one scan.
struct ApReading {
  Mac mac = 0;
  std::string ssid;     ///< empty for a hidden network
  int rssi_dbm = -100;  ///< [dBm] integer, as the scanner reports it
  int channel = 0;      ///< 2.4 GHz channel 1-14 or 5 GHz channel number; 0: unknown, or a Bluetooth LE advertiser
};

/// One Wi-Fi scan: every AP the scanner reported in one sweep over the channels.
struct WifiScan {
  double stamp = 0.0;               ///< [s] the scan's time (mean of its record times)
  std::vector<ApReading> readings;  ///< at most one reading per MAC
};

/// A Wi-Fi scan tagged with the map position where it was taken (the radio layer's unit).
struct Fingerprint {
  double stamp = 0.0;                                      ///< [s]
  Eigen::Vector3d position_map = Eigen::Vector3d::Zero();  ///< [m] interpolated on the trajectory
  std::uint32_t session = 0;                               ///< survey session (store version that added it)
  std::vector<ApReading> readings;
};

}  // namespace radiomap
