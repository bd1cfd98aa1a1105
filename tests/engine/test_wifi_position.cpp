// The Wi-Fi stages after the scorer: virtual-AP grouping (wifi_groups.hpp) against hand-built cases and against the
// same scorer on fingerprints collapsed by hand; the position estimate (wifi_position.hpp) against weights worked
// out by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "radiomap/error.hpp"
#include "radiomap/reloc/wifi.hpp"
#include "radiomap/reloc/wifi_groups.hpp"
#include "radiomap/reloc/wifi_position.hpp"

using namespace radiomap;
using namespace radiomap::reloc;

namespace {
Fingerprint fp(double x, double y, std::vector<ApReading> r) {
  Fingerprint f;
  f.position_map = Eigen::Vector3d(x, y, 0);
  f.readings = std::move(r);
  return f;
}
ApReading rd(Mac m, int rssi, int ch) { return {m, "", rssi, ch}; }
constexpr Mac kA = 0x001122334450ULL;  // a radio's BSSIDs: ...50, ...51 (same channel, same RSSI)
constexpr Mac kB = 0x001122334460ULL;  // ...60, ...61 share a prefix but not the RSSI: distinct transmitters
}  // namespace

TEST(ApGrouping, LinksOnlySiblingsThatAgree) {
  std::vector<Fingerprint> fps;
  // A0/A1 on channel 6 within 1 dB in 3 scans; A2 shares the prefix and RSSI but is on channel 36.
  // B0/B1 on channel 1 differ by 20 dB. C0/C1 agree but are heard together in 2 scans only (< min_scans 3).
  const Mac kC = 0x001122334470ULL;
  fps.push_back(fp(0, 0,
                   {rd(kA, -50, 6), rd(kA + 1, -51, 6), rd(kA + 2, -50, 36), rd(kB, -50, 1), rd(kB + 1, -70, 1),
                    rd(kC, -60, 11), rd(kC + 1, -60, 11)}));
  fps.push_back(fp(1, 0,
                   {rd(kA, -60, 6), rd(kA + 1, -60, 6), rd(kA + 2, -61, 36), rd(kB, -60, 1), rd(kB + 1, -80, 1),
                    rd(kC, -62, 11), rd(kC + 1, -61, 11)}));
  fps.push_back(
      fp(2, 0, {rd(kA, -71, 6), rd(kA + 1, -70, 6), rd(kA + 2, -70, 36), rd(kB, -40, 1), rd(kB + 1, -75, 1)}));
  const ApGrouping g(fps, ApGroupingConfig{});
  EXPECT_EQ(g.result().bssids_seen, 7u);
  EXPECT_EQ(g.result().groups, 1u);
  EXPECT_EQ(g.result().bssids_grouped, 2u);
  EXPECT_EQ(g.representative(kA + 1), kA);
  EXPECT_EQ(g.representative(kA), kA);
  EXPECT_EQ(g.representative(kA + 2), kA + 2);
  EXPECT_EQ(g.representative(kB + 1), kB + 1);
  EXPECT_EQ(g.representative(kC + 1), kC + 1);
  EXPECT_EQ(g.mapping(), (std::vector<std::pair<Mac, Mac>>{{kA + 1, kA}}));

  // Disabled: nothing grouped. Agreement in 2 of 3 scans passes a 0.6 fraction, not the default 0.8.
  ApGroupingConfig off;
  off.enabled = false;
  EXPECT_EQ(ApGrouping(fps, off).representative(kA + 1), kA + 1);
  fps[2].readings[1].rssi_dbm = -60;  // A1 now 11 dB off in scan 2
  EXPECT_EQ(ApGrouping(fps, ApGroupingConfig{}).representative(kA + 1), kA + 1);
  ApGroupingConfig loose;
  loose.min_agree_fraction = 0.6;
  EXPECT_EQ(ApGrouping(fps, loose).representative(kA + 1), kA);

  ApGroupingConfig bad;
  bad.min_scans = 0;
  EXPECT_THROW(ApGrouping(fps, bad), UsageError);
}

TEST(ApGrouping, ChainsAreOneGroupAtTheSmallestMac) {
  // A2-A1 and A1-A0 linked (heard together, agreeing); A2-A0 never heard together: one group by transitivity.
  std::vector<Fingerprint> fps;
  for (int i = 0; i < 3; ++i) fps.push_back(fp(i, 0, {rd(kA + 2, -50 - i, 6), rd(kA + 1, -50 - i, 6)}));
  for (int i = 0; i < 3; ++i) fps.push_back(fp(i, 5, {rd(kA + 1, -60 - i, 6), rd(kA, -61 - i, 6)}));
  const ApGrouping g(fps, ApGroupingConfig{});
  EXPECT_EQ(g.result().groups, 1u);
  EXPECT_EQ(g.result().bssids_grouped, 3u);
  EXPECT_EQ(g.representative(kA + 2), kA);
  EXPECT_EQ(g.representative(kA + 1), kA);
}

TEST(ApGrouping, ScorersSeeOneApPerRadio) {
  // Reference: the scorer without grouping over fingerprints and a query collapsed by hand (each radio's BSSIDs
  // replaced by the group's smallest MAC, read at the strongest reading). Random RSSIs, three virtual APs per radio
  // reported within 1 dB of each other, plus single-BSSID APs.
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<int> rssi(-90, -40), jitter(0, 1), pick(0, 1);
  const int radios = 6;
  auto scan_at = [&](int n_singles) {
    std::vector<ApReading> r, collapsed;
    for (int k = 0; k < radios; ++k) {
      if (pick(rng) == 0) continue;
      const int base = rssi(rng);
      const Mac m = 0x0a0000000000ULL + (static_cast<Mac>(k) << 8);
      int best = -200;
      for (int v = 0; v < 3; ++v) {
        const int s = base - jitter(rng);
        r.push_back(rd(m + static_cast<Mac>(v), s, 1 + k));
        best = std::max(best, s);
      }
      collapsed.push_back(rd(m, best, 1 + k));
    }
    for (int k = 0; k < n_singles; ++k) {
      const ApReading s = rd(0x0b0000000000ULL + (static_cast<Mac>(k) << 8), rssi(rng), 11);
      if (pick(rng) == 0) continue;
      r.push_back(s);
      collapsed.push_back(s);
    }
    return std::make_pair(r, collapsed);
  };
  std::vector<Fingerprint> fps, fps_collapsed;
  for (int i = 0; i < 60; ++i) {
    const auto [r, c] = scan_at(4);
    fps.push_back(fp(i, 0, r));
    fps_collapsed.push_back(fp(i, 0, c));
  }
  for (const std::string scorer : {"wknn", "sorensen", "gaussian", "paper"}) {
    WifiConfig grouped, plain;
    grouped.scorer = plain.scorer = scorer;
    plain.grouping.enabled = false;
    const WifiIndex a(fps, grouped), b(fps_collapsed, plain);
    EXPECT_EQ(a.grouping().result().groups, static_cast<std::size_t>(radios)) << scorer;
    for (int t = 0; t < 10; ++t) {
      const auto [r, c] = scan_at(4);
      WifiScan q, qc;
      q.readings = r;
      qc.readings = c;
      const auto ma = a.query(q, 60), mb = b.query(qc, 60);
      ASSERT_EQ(ma.size(), mb.size()) << scorer;
      for (std::size_t i = 0; i < ma.size(); ++i) {
        EXPECT_EQ(ma[i].fingerprint, mb[i].fingerprint) << scorer << " rank " << i;
        EXPECT_NEAR(ma[i].score, mb[i].score, 1e-12) << scorer;
        EXPECT_EQ(ma[i].shared_aps, mb[i].shared_aps) << scorer;
      }
    }
  }
}

TEST(WifiPosition, WeightsByHand) {
  // Positions (0,0), (1,0), (0,1); sorensen distances 0.1, 0.2, 0.4 (score = -d).
  const std::vector<Fingerprint> fps = {fp(0, 0, {}), fp(1, 0, {}), fp(0, 1, {})};
  const std::vector<WifiMatch> m = {{0, -0.1, 1}, {1, -0.2, 1}, {2, -0.4, 1}};
  WifiPositionConfig cfg;

  cfg.method = WifiPositionMethod::kFingerprint;
  auto e = estimate_wifi_position(m, fps, "sorensen", cfg);
  EXPECT_TRUE(e.valid);
  EXPECT_NEAR((e.position - Eigen::Vector3d(0, 0, 0)).norm(), 0.0, 1e-12);

  // Weighted 3-NN: w = 1 / d = 10, 5, 2.5 (sum 17.5) -> (5 / 17.5, 2.5 / 17.5).
  cfg.method = WifiPositionMethod::kWeightedKnn;
  e = estimate_wifi_position(m, fps, "sorensen", cfg);
  EXPECT_NEAR(e.position.x(), 5.0 / 17.5, 1e-5);
  EXPECT_NEAR(e.position.y(), 2.5 / 17.5, 1e-5);
  EXPECT_EQ(e.matches_used, 3u);
  // The same as wifi.hpp's weighted_position (the docs' weighted k-NN baseline).
  EXPECT_NEAR((e.position - *weighted_position(m, fps, 3, "sorensen")).norm(), 0.0, 1e-9);
  // "paper" is a similarity: d = 1 / score; scores 10, 5, 2.5 give the same distances.
  const std::vector<WifiMatch> sim = {{0, 10, 1}, {1, 5, 1}, {2, 2.5, 1}};
  EXPECT_NEAR((estimate_wifi_position(sim, fps, "paper", cfg).position - e.position).norm(), 0.0, 1e-5);

  // Kernel, width 1: w = exp(-(d / 0.1 - 1)) = 1, e^-1, e^-3.
  cfg.method = WifiPositionMethod::kKernel;
  cfg.kernel_width = 1.0;
  const double w1 = std::exp(-1.0), w2 = std::exp(-3.0), s = 1 + w1 + w2;
  e = estimate_wifi_position(m, fps, "sorensen", cfg);
  EXPECT_NEAR(e.position.x(), w1 / s, 1e-12);
  EXPECT_NEAR(e.position.y(), w2 / s, 1e-12);
  EXPECT_NEAR(e.best_weight_fraction, 1 / s, 1e-12);
  // Scale-free: distances 10x larger give the same estimate.
  const std::vector<WifiMatch> m10 = {{0, -1.0, 1}, {1, -2.0, 1}, {2, -4.0, 1}};
  EXPECT_NEAR((estimate_wifi_position(m10, fps, "wknn", cfg).position - e.position).norm(), 0.0, 1e-12);
  // kernel_k = 2: the third match is not considered.
  cfg.kernel_k = 2;
  e = estimate_wifi_position(m, fps, "sorensen", cfg);
  EXPECT_NEAR(e.position.x(), w1 / (1 + w1), 1e-12);
  EXPECT_NEAR(e.position.y(), 0.0, 1e-12);
  EXPECT_EQ(e.matches_used, 2u);
  // A perfect best match (d0 = 0): only the matches at distance 0 count.
  const std::vector<WifiMatch> exact = {{1, 0.0, 1}, {2, 0.0, 1}, {0, -0.3, 1}};
  cfg.kernel_k = 25;
  e = estimate_wifi_position(exact, fps, "sorensen", cfg);
  EXPECT_NEAR((e.position - Eigen::Vector3d(0.5, 0.5, 0)).norm(), 0.0, 1e-12);
  EXPECT_EQ(e.matches_used, 2u);
}

TEST(WifiPosition, RefusesBadInput) {
  const std::vector<Fingerprint> fps = {fp(0, 0, {})};
  WifiPositionConfig cfg;
  EXPECT_FALSE(estimate_wifi_position({}, fps, "sorensen", cfg).valid);
  EXPECT_THROW(estimate_wifi_position({{1, -0.1, 1}}, fps, "sorensen", cfg), UsageError);  // index out of range
  EXPECT_THROW(estimate_wifi_position({}, fps, "nope", cfg), UsageError);
  cfg.kernel_width = 0;
  EXPECT_THROW(estimate_wifi_position({}, fps, "sorensen", cfg), UsageError);
  cfg = {};
  cfg.knn_k = 0;
  EXPECT_THROW(estimate_wifi_position({}, fps, "sorensen", cfg), UsageError);
  EXPECT_EQ(wifi_position_method_from_string("weighted-knn"), WifiPositionMethod::kWeightedKnn);
  EXPECT_EQ(to_string(WifiPositionMethod::kKernel), "kernel");
  EXPECT_THROW(wifi_position_method_from_string("mean"), UsageError);
}
