#pragma once
/// @file wifi.hpp
/// The ESP32 Wi-Fi scanner model of the paper, on a site's access points and walls.
///
/// Received power of AP a at receiver position x (map frame, metres):
///   RSSI = P_tx - PL(d0) - 10 n log10(max(d, d0) / d0) - sum_{walls crossed by the straight line a->x} L_wall
///          + S_a(x) + e,
/// d = 3-D distance, S_a a spatially correlated Gaussian shadowing field per AP (fixed by the survey seed and the
/// AP, the same for every run: it belongs to the site), e ~ N(0, noise_sigma^2) per record. The value is
/// rounded to an integer dBm and saturates at rssi_max_dbm; below the sensitivity floor nothing is reported,
/// above it the AP is detected with probability (1 - miss_base_p) / (1 + exp(-(RSSI - floor - knee) / width)).
///
/// Scan timing (ESP32, 2.4 GHz, channels 1-13): 85 ms active dwell on channels 1-11 and 255 ms passive on
/// 12-13, 1445 ms per scan; each record's time is the middle of its channel's dwell, measured at the receiver
/// position at that time. Hidden SSIDs are reported as "".
/// Thread safety: RadioModel and Esp32Scanner are immutable; const methods are thread-safe.
#include <Eigen/Core>
#include <functional>
#include <optional>
#include <vector>

#include "radiomap/sim/geometry.hpp"
#include "radiomap/sim/random.hpp"
#include "radiomap/sim/site.hpp"
#include "radiomap/types.hpp"

namespace radiomap::sim {

class RadioModel {
 public:
  /// `geometry` and `grid` give the walls crossed (they must outlive the model); `seed` fixes the shadowing.
  RadioModel(std::vector<AccessPoint> aps, RadioConfig config, const SiteGeometry& geometry, const WallGrid& grid,
             std::uint64_t seed);

  const std::vector<AccessPoint>& access_points() const { return aps_; }
  const RadioConfig& config() const { return config_; }

  /// [dBm] P_tx - PL(d0) - 10 n log10(max(d, d0)/d0): the log-distance part only.
  double path_loss_rssi_dbm(std::size_t ap, const Eigen::Vector3d& x) const;
  /// [dB] sum of the attenuations of the walls crossed by the straight line AP -> x (in plan; a low obstacle's
  /// side only where the line passes below its top).
  double wall_loss_db(std::size_t ap, const Eigen::Vector3d& x) const;
  /// [dB] the AP's shadowing field at x (mean 0, std shadowing_sigma_db, correlation length as configured).
  double shadowing_db(std::size_t ap, const Eigen::Vector3d& x) const;
  /// [dBm] path loss + walls + shadowing, before the per-scan noise and quantisation.
  double mean_rssi_dbm(std::size_t ap, const Eigen::Vector3d& x) const;
  /// Probability that the scanner reports an AP whose (noisy) power is `rssi_dbm`.
  double detection_probability(double rssi_dbm) const;
  /// One record: the reported integer RSSI, or empty when below the floor or missed. Draws from `rng`.
  std::optional<int> measure(std::size_t ap, const Eigen::Vector3d& x, Rng& rng) const;

 private:
  std::vector<AccessPoint> aps_;
  RadioConfig config_;
  const SiteGeometry* geometry_;
  const WallGrid* grid_;
  // Random Fourier features of each AP's shadowing field: sigma * sqrt(2/K) * sum_k cos(w_k . x + phi_k).
  struct Feature {
    double wx, wy, phase;
  };
  std::vector<std::vector<Feature>> shadow_features_;
};

/// ESP32 channel-hopping scan timing.
struct Esp32ScanConfig {
  double active_dwell_s = 0.085;   ///< [s] dwell on channels 1-11 (active scan)
  double passive_dwell_s = 0.255;  ///< [s] dwell on channels 12-13 (passive scan)
  int first_passive_channel = 12;  ///< channels >= this are scanned passively
  int channels = 13;               ///< channels 1..channels are scanned in order
  double gap_s = 0.0;              ///< [s] idle time between two scans
  /// [s] the length of one scan: 11 * 85 + 2 * 255 = 1445 ms by default.
  double scan_duration_s() const;
  /// [s] start of channel `ch`'s dwell, relative to the scan start; throws UsageError if ch is not 1..channels.
  double channel_start_s(int ch) const;
  double dwell_s(int ch) const;
};

/// One scan as the ESP32 prints it.
struct ScanRecords {
  WifiScan scan;                      ///< readings in print order (by channel, then by falling RSSI)
  std::vector<double> record_stamps;  ///< [s] one per reading: the middle of its channel's dwell
  double start_s = 0.0, end_s = 0.0;  ///< [s] the scan's time span
};

class Esp32Scanner {
 public:
  Esp32Scanner(const RadioModel& radio, Esp32ScanConfig config = {}) : radio_(&radio), config_(config) {}
  const Esp32ScanConfig& config() const { return config_; }
  /// Scans from `start_s`; `position_at(t)` gives the receiver position [m, map frame] at time t. Only APs
  /// present in `run` are heard. scan.stamp = mean of the record times (as io::read_esp32_log computes it, on
  /// times rounded to the log's microseconds); start_s when nothing was heard.
  ScanRecords scan(double start_s, const std::function<Eigen::Vector3d(double)>& position_at, const std::string& run,
                   Rng& rng) const;

 private:
  const RadioModel* radio_;
  Esp32ScanConfig config_;
};

}  // namespace radiomap::sim
