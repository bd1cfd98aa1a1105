// The ESP32 Wi-Fi model against the log-distance path-loss law, a wall's attenuation and the ESP32 scan timing.
#include <gtest/gtest.h>

#include <cmath>

#include "radiomap/sim/wifi.hpp"

using namespace radiomap;
using namespace radiomap::sim;

namespace {
AccessPoint make_ap(double tx, int channel = 6) {
  AccessPoint ap;
  ap.mac = 0x024c54000001ULL;
  ap.ssid = "test-net";
  ap.channel = channel;
  ap.tx_power_dbm = tx;
  ap.position = Eigen::Vector3d(0, 0, 2.5);
  return ap;
}
SiteGeometry empty_geometry() {
  SiteGeometry g;
  g.materials = default_materials();
  return g;
}
}  // namespace

TEST(RadioModel, PathLossIsTheLogDistanceLaw) {
  const SiteGeometry g = empty_geometry();
  const WallGrid grid(g.walls, 1.0);
  RadioConfig c;
  const RadioModel radio({make_ap(20.0)}, c, g, grid, 1);
  for (double d : {1.0, 2.0, 10.0, 35.0}) {
    const Eigen::Vector3d x(d, 0, 2.5);
    EXPECT_NEAR(radio.path_loss_rssi_dbm(0, x), 20.0 - c.pl_d0_db - 10 * c.path_loss_exponent * std::log10(d), 1e-9);
  }
  // Closer than d0: clamped at d0.
  EXPECT_NEAR(radio.path_loss_rssi_dbm(0, Eigen::Vector3d(0.1, 0, 2.5)), 20.0 - c.pl_d0_db, 1e-9);
}

namespace {
// Mean and standard error of independent per-AP estimates.
std::pair<double, double> mean_se(const std::vector<double>& v) {
  double s = 0, s2 = 0;
  for (double x : v) s += x;
  const double m = s / v.size();
  for (double x : v) s2 += (x - m) * (x - m);
  return {m, std::sqrt(s2 / (v.size() - 1) / v.size())};
}
std::vector<AccessPoint> many_aps(int n, double tx) {
  std::vector<AccessPoint> aps;
  for (int i = 0; i < n; ++i) {
    AccessPoint ap = make_ap(tx);
    ap.mac += static_cast<Mac>(i);
    ap.position = Eigen::Vector3d(1000.0 * i, 0, 2.5);  // far apart: independent neighbourhoods
    aps.push_back(ap);
  }
  return aps;
}
}  // namespace

TEST(RadioModel, RssiSlopeOverManySamplesGivesThePathLossExponent) {
  // Integer, noisy, shadowed RSSIs at random positions around each of 60 APs: the least-squares slope of RSSI
  // against 10 log10(d) is -n. The shadowing is correlated in space (all samples near one AP share it), so the
  // estimate's error is taken from the spread of the independent per-AP slopes.
  const SiteGeometry g = empty_geometry();
  const WallGrid grid(g.walls, 1.0);
  RadioConfig c;
  c.path_loss_exponent = 2.7;
  c.miss_base_p = 0.0;
  const auto aps = many_aps(60, 30.0);
  const RadioModel radio(aps, c, g, grid, 9);
  Rng rng(123);
  std::vector<double> slopes, resid_sd;
  for (std::size_t a = 0; a < aps.size(); ++a) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
    const int n = 300;
    for (int k = 0; k < n; ++k) {
      const double d = std::exp(rng.uniform(std::log(2.0), std::log(80.0)));
      const double ang = rng.uniform(0, 6.283185307179586);
      const Eigen::Vector3d x = aps[a].position + Eigen::Vector3d(d * std::cos(ang), d * std::sin(ang), -1.5);
      const auto rssi = radio.measure(a, x, rng);
      ASSERT_TRUE(rssi.has_value());  // far above the floor at every distance here
      const double lx = 10 * std::log10((x - aps[a].position).norm());
      sx += lx;
      sy += *rssi;
      sxx += lx * lx;
      sxy += lx * *rssi;
      syy += double(*rssi) * *rssi;
    }
    const double vx = sxx / n - (sx / n) * (sx / n);
    const double slope = (sxy / n - (sx / n) * (sy / n)) / vx;
    slopes.push_back(-slope);
    resid_sd.push_back(std::sqrt(syy / n - (sy / n) * (sy / n) - slope * slope * vx));
  }
  const auto [n_hat, se] = mean_se(slopes);
  EXPECT_NEAR(n_hat, c.path_loss_exponent, 4 * se) << "se " << se;
  EXPECT_LT(se, 0.05);
  // The residual spread is the shadowing and the noise (+ quantisation, 1/12 dB^2).
  const double expect_sd = std::sqrt(c.shadowing_sigma_db * c.shadowing_sigma_db + c.noise_sigma_db * c.noise_sigma_db);
  EXPECT_NEAR(mean_se(resid_sd).first, expect_sd, 0.2 * expect_sd);
}

TEST(RadioModel, AWallCrossingLowersTheMeanRssiByItsAttenuation) {
  // Each AP at x = 1000 i has a concrete wall 5 m east of it in world A and none in world B. Independent seeds:
  // different shadowing fields and noise in the two worlds. Per AP, the mean RSSI difference over receivers
  // behind the wall; the error from the spread over the 60 APs.
  const auto aps = many_aps(60, 30.0);
  SiteGeometry with_wall = empty_geometry();
  const int concrete = 0;
  for (const auto& ap : aps)
    with_wall.walls.push_back({{ap.position.x() + 5.0, -200.0}, {ap.position.x() + 5.0, 200.0}, concrete, -1});
  const SiteGeometry without = empty_geometry();
  const WallGrid grid_a(with_wall.walls, 2.0), grid_b(without.walls, 2.0);
  RadioConfig c;
  c.miss_base_p = 0.0;
  const RadioModel a(aps, c, with_wall, grid_a, 101);
  const RadioModel b(aps, c, without, grid_b, 202);
  const double att = with_wall.materials[concrete].attenuation_db;
  Rng rng(7);
  std::vector<double> diffs;
  for (std::size_t i = 0; i < aps.size(); ++i) {
    double sum = 0;
    const int n = 100;
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector3d x = aps[i].position + Eigen::Vector3d(rng.uniform(8, 40), rng.uniform(-60, 60), -1.5);
      ASSERT_NEAR(a.wall_loss_db(i, x), att, 1e-12);
      ASSERT_NEAR(b.wall_loss_db(i, x), 0.0, 1e-12);
      const auto ra = a.measure(i, x, rng), rb = b.measure(i, x, rng);
      ASSERT_TRUE(ra && rb);
      sum += *rb - *ra;
    }
    diffs.push_back(sum / n);
  }
  const auto [m, se] = mean_se(diffs);
  EXPECT_NEAR(m, att, 4 * se) << "se " << se;
  EXPECT_LT(se, 0.5);
  // On the AP's own side of the wall, no loss.
  EXPECT_NEAR(a.wall_loss_db(0, aps[0].position + Eigen::Vector3d(4.0, 3.0, 0)), 0.0, 1e-12);
}

TEST(RadioModel, ShadowingIsSpatiallyCorrelatedWithTheConfiguredSpread) {
  const SiteGeometry g = empty_geometry();
  const WallGrid grid(g.walls, 1.0);
  RadioConfig c;
  c.shadowing_sigma_db = 5.0;
  c.shadowing_correlation_m = 6.0;
  std::vector<AccessPoint> aps;
  for (int i = 0; i < 40; ++i) {
    AccessPoint ap = make_ap(20.0);
    ap.mac += static_cast<Mac>(i);
    aps.push_back(ap);
  }
  const RadioModel radio(aps, c, g, grid, 5);
  // Over many APs and far-apart points: std ~ sigma; points 0.5 m apart: nearly equal; 30 m apart: uncorrelated.
  Rng rng(3);
  double s2 = 0, near_d2 = 0, far_prod = 0;
  int n = 0;
  for (std::size_t a = 0; a < aps.size(); ++a)
    for (int k = 0; k < 100; ++k) {
      const Eigen::Vector3d x(rng.uniform(-500, 500), rng.uniform(-500, 500), 0);
      const double v = radio.shadowing_db(a, x);
      s2 += v * v;
      const double dn = radio.shadowing_db(a, x + Eigen::Vector3d(0.5, 0, 0)) - v;
      near_d2 += dn * dn;
      far_prod += v * radio.shadowing_db(a, x + Eigen::Vector3d(0, 30, 0));
      ++n;
    }
  const double var = s2 / n;
  EXPECT_NEAR(std::sqrt(var), c.shadowing_sigma_db, 0.15 * c.shadowing_sigma_db);
  // Gaussian kernel: E[(S(x+h) - S(x))^2] = 2 sigma^2 (1 - exp(-h^2 / (2 l^2))) -> 0.17 dB^2 at h = 0.5 m.
  const double expected_near = 2 * 25.0 * (1 - std::exp(-0.25 / 72.0));
  EXPECT_NEAR(near_d2 / n, expected_near, 0.5 * expected_near);
  EXPECT_LT(std::abs(far_prod / n) / var, 0.15);
}

TEST(RadioModel, FloorAndMissedDetections) {
  const SiteGeometry g = empty_geometry();
  const WallGrid grid(g.walls, 1.0);
  RadioConfig c;
  const RadioModel radio({make_ap(20.0)}, c, g, grid, 1);
  EXPECT_EQ(radio.detection_probability(c.sensitivity_dbm - 0.1), 0.0);
  EXPECT_NEAR(radio.detection_probability(c.sensitivity_dbm + c.miss_knee_db), (1 - c.miss_base_p) / 2, 1e-12);
  EXPECT_NEAR(radio.detection_probability(-30.0), 1 - c.miss_base_p, 1e-6);
  // Far away, the AP is never reported below the floor; reported values are integers >= floor.
  Rng rng(2);
  int heard = 0;
  for (int k = 0; k < 2000; ++k) {
    const auto r = radio.measure(0, Eigen::Vector3d(rng.uniform(80, 400), 0, 2.5), rng);
    if (r) {
      EXPECT_GE(*r, c.sensitivity_dbm);
      ++heard;
    }
  }
  EXPECT_LT(heard, 2000);
}

TEST(Esp32Scanner, TimingIs85msActiveAnd255msPassive) {
  const Esp32ScanConfig cfg;
  EXPECT_NEAR(cfg.scan_duration_s(), 11 * 0.085 + 2 * 0.255, 1e-12);
  EXPECT_NEAR(cfg.scan_duration_s(), 1.445, 1e-12);
  EXPECT_NEAR(cfg.channel_start_s(12), 11 * 0.085, 1e-12);
  EXPECT_NEAR(cfg.dwell_s(13), 0.255, 1e-12);
}

TEST(Esp32Scanner, RecordsByChannelWithDwellTimesAndHiddenSsids) {
  const SiteGeometry g = empty_geometry();
  const WallGrid grid(g.walls, 1.0);
  std::vector<AccessPoint> aps;
  for (int ch = 1; ch <= 13; ++ch) {
    AccessPoint ap = make_ap(20.0, 14 - ch);
    ap.mac += static_cast<Mac>(ch);
    ap.hidden = ch % 4 == 0;
    ap.position = Eigen::Vector3d(ch, 0, 2.5);
    aps.push_back(ap);
  }
  aps.back().runs = {"other-run"};  // a temporary AP that is off in this run
  RadioConfig c;
  c.miss_base_p = 0.0;
  const RadioModel radio(aps, c, g, grid, 4);
  const Esp32Scanner scanner(radio);
  Rng rng(8);
  const auto rec = scanner.scan(
      100.0, [](double) { return Eigen::Vector3d(0, 1, 0.6); }, "run0", rng);
  ASSERT_EQ(rec.scan.readings.size(), 12u);
  ASSERT_EQ(rec.record_stamps.size(), 12u);
  double sum = 0;
  for (std::size_t i = 0; i < rec.scan.readings.size(); ++i) {
    const auto& r = rec.scan.readings[i];
    const double expect_t =
        100.0 + scanner.config().channel_start_s(r.channel) + 0.5 * scanner.config().dwell_s(r.channel);
    EXPECT_NEAR(rec.record_stamps[i], expect_t, 1e-6);
    if (i > 0) {
      EXPECT_GT(r.channel, rec.scan.readings[i - 1].channel);
    }
    const AccessPoint* ap = nullptr;
    for (const auto& a : aps)
      if (a.mac == r.mac) ap = &a;
    ASSERT_NE(ap, nullptr);
    EXPECT_EQ(r.channel, ap->channel);
    EXPECT_EQ(r.ssid, ap->hidden ? std::string() : ap->ssid);
    EXPECT_NE(r.mac, aps.back().mac);
    sum += rec.record_stamps[i];
  }
  EXPECT_NEAR(rec.scan.stamp, sum / 12, 1e-12);
  EXPECT_NEAR(rec.end_s - rec.start_s, 1.445, 1e-12);
}
