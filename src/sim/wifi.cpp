// ESP32 Wi-Fi model: log-distance path loss + walls + correlated shadowing + noise, channel-hopping scan timing.
#include "radiomap/sim/wifi.hpp"
#include "radiomap/angles.hpp"

#include <algorithm>
#include <cmath>

#include "radiomap/error.hpp"

namespace radiomap::sim {
namespace {
constexpr int kShadowFeatures = 64;
}  // namespace

RadioModel::RadioModel(std::vector<AccessPoint> aps, RadioConfig config, const SiteGeometry& geometry,
                       const WallGrid& grid, std::uint64_t seed)
    : aps_(std::move(aps)), config_(config), geometry_(&geometry), grid_(&grid) {
  // Random Fourier features of a Gaussian-kernel field (Rahimi & Recht): w ~ N(0, I / l^2), phi ~ U(0, 2 pi).
  // The field's covariance tends to sigma^2 exp(-|dx|^2 / (2 l^2)). One stream per AP, keyed by its MAC, so an AP's
  // shadowing does not depend on which other APs the site lists.
  shadow_features_.resize(aps_.size());
  for (std::size_t a = 0; a < aps_.size(); ++a) {
    Rng rng(derive_seed(seed, kStreamShadowing, aps_[a].mac));
    auto& f = shadow_features_[a];
    f.resize(kShadowFeatures);
    for (auto& ft : f) {
      ft.wx = rng.normal() / config_.shadowing_correlation_m;
      ft.wy = rng.normal() / config_.shadowing_correlation_m;
      ft.phase = rng.uniform(0.0, 2 * kPi);
    }
  }
}

double RadioModel::path_loss_rssi_dbm(std::size_t ap, const Eigen::Vector3d& x) const {
  const AccessPoint& a = aps_.at(ap);
  const double d = std::max((x - a.position).norm(), config_.d0_m);
  return a.tx_power_dbm - config_.pl_d0_db - 10.0 * config_.path_loss_exponent * std::log10(d / config_.d0_m);
}

double RadioModel::wall_loss_db(std::size_t ap, const Eigen::Vector3d& x) const {
  const AccessPoint& a = aps_.at(ap);
  double loss = 0.0;
  for (int w : grid_->walls_crossed(geometry_->walls, a.position.head<2>(), x.head<2>())) {
    const Wall& wall = geometry_->walls[static_cast<std::size_t>(w)];
    if (wall.obstacle >= 0) {
      // A low obstacle's side counts only where the straight line a -> x passes below its top.
      const Eigen::Vector2d d = x.head<2>() - a.position.head<2>(), e = wall.b - wall.a,
                            q = wall.a - a.position.head<2>();
      const double den = d.x() * e.y() - d.y() * e.x();
      const double s = std::abs(den) < 1e-12 ? 0.0 : (q.x() * e.y() - q.y() * e.x()) / den;
      const double z = a.position.z() + s * (x.z() - a.position.z());
      if (z > geometry_->obstacles[static_cast<std::size_t>(wall.obstacle)].top_z_m) continue;
    }
    loss += geometry_->materials[static_cast<std::size_t>(wall.material)].attenuation_db;
  }
  return loss;
}

double RadioModel::shadowing_db(std::size_t ap, const Eigen::Vector3d& x) const {
  if (config_.shadowing_sigma_db <= 0) return 0.0;
  double sum = 0.0;
  for (const auto& f : shadow_features_.at(ap)) sum += std::cos(f.wx * x.x() + f.wy * x.y() + f.phase);
  return config_.shadowing_sigma_db * std::sqrt(2.0 / kShadowFeatures) * sum;
}

double RadioModel::mean_rssi_dbm(std::size_t ap, const Eigen::Vector3d& x) const {
  return path_loss_rssi_dbm(ap, x) - wall_loss_db(ap, x) + shadowing_db(ap, x);
}

double RadioModel::detection_probability(double rssi_dbm) const {
  if (rssi_dbm < config_.sensitivity_dbm) return 0.0;
  const double z = (rssi_dbm - config_.sensitivity_dbm - config_.miss_knee_db) / config_.miss_width_db;
  return (1.0 - config_.miss_base_p) / (1.0 + std::exp(-z));
}

std::optional<int> RadioModel::measure(std::size_t ap, const Eigen::Vector3d& x, Rng& rng) const {
  // Always draw the noise and the detection in this order, so that the stream does not depend on the outcome.
  const double noisy = mean_rssi_dbm(ap, x) + config_.noise_sigma_db * rng.normal();
  const double u = rng.uniform();
  if (u >= detection_probability(noisy)) return std::nullopt;
  const double clipped = std::min(noisy, config_.rssi_max_dbm);
  const int rssi = static_cast<int>(std::lround(clipped));
  if (rssi < config_.sensitivity_dbm) return std::nullopt;
  return rssi;
}

double Esp32ScanConfig::dwell_s(int ch) const {
  if (ch < 1 || ch > channels) throw UsageError("Esp32ScanConfig: channel " + std::to_string(ch) + " not scanned");
  return ch >= first_passive_channel ? passive_dwell_s : active_dwell_s;
}

double Esp32ScanConfig::channel_start_s(int ch) const {
  dwell_s(ch);
  double t = 0.0;
  for (int c = 1; c < ch; ++c) t += dwell_s(c);
  return t;
}

double Esp32ScanConfig::scan_duration_s() const { return channel_start_s(channels) + dwell_s(channels); }

ScanRecords Esp32Scanner::scan(double start_s, const std::function<Eigen::Vector3d(double)>& position_at,
                               const std::string& run, Rng& rng) const {
  ScanRecords out;
  out.start_s = start_s;
  out.end_s = start_s + config_.scan_duration_s();
  const auto& aps = radio_->access_points();
  for (int ch = 1; ch <= config_.channels; ++ch) {
    // Time of the channel's records: the middle of its dwell, rounded to the log's microseconds.
    const double t = std::round((start_s + config_.channel_start_s(ch) + 0.5 * config_.dwell_s(ch)) * 1e6) / 1e6;
    const Eigen::Vector3d x = position_at(t);
    std::vector<ApReading> heard;
    for (std::size_t a = 0; a < aps.size(); ++a) {
      if (aps[a].channel != ch || !aps[a].present_in(run)) continue;
      const auto rssi = radio_->measure(a, x, rng);
      if (!rssi) continue;
      ApReading r;
      r.mac = aps[a].mac;
      r.ssid = aps[a].reported_ssid();
      r.rssi_dbm = *rssi;
      r.channel = ch;
      heard.push_back(r);
    }
    // The ESP32 prints a channel's results strongest first (ties by MAC, for a fixed order).
    std::sort(heard.begin(), heard.end(), [](const ApReading& p, const ApReading& q) {
      return p.rssi_dbm != q.rssi_dbm ? p.rssi_dbm > q.rssi_dbm : p.mac < q.mac;
    });
    for (auto& r : heard) {
      out.scan.readings.push_back(std::move(r));
      out.record_stamps.push_back(t);
    }
  }
  double sum = 0.0;
  for (double t : out.record_stamps) sum += t;
  out.scan.stamp = out.record_stamps.empty() ? start_s : sum / static_cast<double>(out.record_stamps.size());
  return out;
}

}  // namespace radiomap::sim
