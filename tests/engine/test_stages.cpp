// Engine stages against references: brute force, the dense scorer, analytic noise, hand-computed scores.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "radiomap/error.hpp"
#include "radiomap/reloc/place_index.hpp"
#include "radiomap/reloc/selection.hpp"
#include "radiomap/reloc/wifi.hpp"

namespace radiomap {
namespace {

using namespace reloc;

// Box-Muller on mt19937_64: deterministic across standard libraries.
double gauss(std::mt19937_64& rng) {
  const double u1 = (static_cast<double>(rng() >> 11) + 0.5) / 9007199254740992.0;
  const double u2 = (static_cast<double>(rng() >> 11) + 0.5) / 9007199254740992.0;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

TEST(PlaceIndex, MatchesBruteForce) {
  std::mt19937_64 rng(7);
  std::vector<DescriptorVector> map(3000);
  for (auto& q : map) {
    for (int i = 0; i < kDescriptorDim; ++i) q[i] = static_cast<float>(gauss(rng));
    q.normalize();
  }
  // Exact duplicates exercise the tie rule (equal distance -> lower index first).
  map[17] = map[2];
  map[2500] = map[2];
  const PlaceIndex index(map);
  EXPECT_EQ(index.size(), map.size());
  for (int t = 0; t < 50; ++t) {
    DescriptorVector q = map[static_cast<std::size_t>(t * 37) % map.size()];
    for (int i = 0; i < kDescriptorDim; ++i) q[i] += static_cast<float>(0.05 * gauss(rng));
    if (t == 0) q = map[2];
    const auto a = index.knn(q, 10), b = brute_force_knn(map, q, 10);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].index, b[i].index) << "query " << t << " rank " << i;
      EXPECT_NEAR(a[i].distance, b[i].distance, 1e-5);
    }
  }
  EXPECT_EQ(index.knn(map[0], 0).size(), 0u);
  EXPECT_EQ(index.knn(map[0], 5000).size(), map.size());
  EXPECT_TRUE(PlaceIndex(std::vector<DescriptorVector>{}).knn(map[0], 3).empty());
}

std::vector<Fingerprint> random_fingerprints(std::mt19937_64& rng, std::size_t n, int macs) {
  std::vector<Fingerprint> fps(n);
  for (std::size_t f = 0; f < n; ++f) {
    fps[f].position_map = Eigen::Vector3d(static_cast<double>(f), 0, 0);
    const int k = 1 + static_cast<int>(rng() % 25);
    std::vector<bool> used(static_cast<std::size_t>(macs), false);
    for (int i = 0; i < k; ++i) {
      const int m = static_cast<int>(rng() % static_cast<unsigned>(macs));
      if (used[static_cast<std::size_t>(m)]) continue;
      used[static_cast<std::size_t>(m)] = true;
      ApReading r;
      r.mac = 0x020000000000ull + static_cast<Mac>(m);
      r.rssi_dbm = -30 - static_cast<int>(rng() % 65);
      fps[f].readings.push_back(r);
    }
  }
  return fps;
}

TEST(WifiIndex, InvertedIndexGivesExactlyTheDenseRanking) {
  std::mt19937_64 rng(11);
  const auto fps = random_fingerprints(rng, 800, 120);
  const auto queries = random_fingerprints(rng, 40, 140);  // some MACs unknown to the map
  for (const auto& scorer : wifi_scorer_names()) {
    for (bool drop_strongest : {false, true}) {
      if (drop_strongest && scorer != "paper") continue;
      WifiConfig cfg;
      cfg.scorer = scorer;
      cfg.paper_drop_strongest = drop_strongest;
      const WifiIndex index(fps, cfg);
      for (const auto& qf : queries) {
        WifiScan q;
        q.readings = qf.readings;
        const auto a = index.query(q, 25), b = index.query_dense(q, 25);
        ASSERT_EQ(a.size(), b.size()) << scorer;
        for (std::size_t i = 0; i < a.size(); ++i) {
          EXPECT_EQ(a[i].fingerprint, b[i].fingerprint) << scorer << " rank " << i;
          EXPECT_NEAR(a[i].score, b[i].score, 1e-9) << scorer;
          EXPECT_EQ(a[i].shared_aps, b[i].shared_aps) << scorer;
        }
      }
    }
  }
}

TEST(WifiIndex, PaperScoreMatchesTheFormulaByHand) {
  // Query: A -40, B -60, C -80. Fingerprint 0: A -50, C -70, D -30. Fingerprint 1: B -90. Fingerprint 2: E -40.
  auto reading = [](Mac m, int rssi) {
    ApReading r;
    r.mac = m;
    r.rssi_dbm = rssi;
    return r;
  };
  std::vector<Fingerprint> fps(3);
  fps[0].readings = {reading(1, -50), reading(3, -70), reading(4, -30)};
  fps[1].readings = {reading(2, -90)};
  fps[2].readings = {reading(5, -40)};
  WifiScan q;
  q.readings = {reading(1, -40), reading(2, -60), reading(3, -80)};
  WifiConfig cfg;
  cfg.scorer = "paper";
  const WifiIndex index(fps, cfg);
  const auto m = index.query(q, 10);
  ASSERT_EQ(m.size(), 2u);  // fingerprint 2 shares no AP: not a candidate
  EXPECT_EQ(m[0].fingerprint, 0u);
  EXPECT_NEAR(m[0].score, std::log2(90.0) + std::log2(150.0), 1e-12);
  EXPECT_EQ(m[1].fingerprint, 1u);
  EXPECT_NEAR(m[1].score, std::log2(150.0), 1e-12);
  // N = 2 keeps the two strongest of the query (A, B): fingerprint 0 only matches A now.
  cfg.paper_n = 2;
  const auto m2 = WifiIndex(fps, cfg).query_dense(q, 10);
  ASSERT_EQ(m2.size(), 2u);
  EXPECT_EQ(m2[0].fingerprint, 1u);
  EXPECT_NEAR(m2[0].score, std::log2(150.0), 1e-12);
  EXPECT_NEAR(m2[1].score, std::log2(90.0), 1e-12);
  // wknn: Euclidean over the union with -100 for missing: fingerprint 1 vs query = sqrt(60^2 + 30^2 + 20^2).
  cfg.scorer = "wknn";
  const auto m3 = WifiIndex(fps, cfg).query(q, 10);
  ASSERT_EQ(m3.size(), 2u);
  const double d0 = std::sqrt(10.0 * 10 + 40 * 40 + 10 * 10 + 70 * 70);
  const double d1 = std::sqrt(60.0 * 60 + 30 * 30 + 20 * 20);
  EXPECT_EQ(m3[0].fingerprint, d0 < d1 ? 0u : 1u);
  EXPECT_NEAR(m3[0].score, -std::min(d0, d1), 1e-9);
  EXPECT_THROW(WifiIndex(fps, WifiConfig{"nope"}), UsageError);
}

TEST(WifiPosition, WeightedMeanOfTopK) {
  std::vector<Fingerprint> fps(3);
  fps[0].position_map = {0, 0, 0};
  fps[1].position_map = {10, 0, 0};
  fps[2].position_map = {100, 0, 0};
  const std::vector<WifiMatch> m = {{0, -1.0, 3}, {1, -3.0, 3}, {2, -100.0, 1}};
  const auto p = weighted_position(m, fps, 2, "wknn");
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR(p->x(), (0 * 1.0 + 10 * (1.0 / 3)) / (1.0 + 1.0 / 3), 1e-5);
  EXPECT_FALSE(weighted_position({}, fps, 3, "wknn").has_value());
}

// Immerkaer's estimate within 10 % of the variance of Gaussian noise added to a smooth image (issue 5).
TEST(Immerkaer, EstimatesAddedGaussianNoise) {
  const int rows = 64, cols = 512;
  std::mt19937_64 rng(3);
  for (double sigma : {0.01, 0.05, 0.12}) {
    std::vector<float> img(static_cast<std::size_t>(rows) * cols);
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) {
        const double smooth = 1.0 + 0.2 * std::sin(c * 0.02) + 0.1 * std::cos(r * 0.05) + 0.0005 * c;  // planar-ish
        img[static_cast<std::size_t>(r) * cols + c] = static_cast<float>(smooth + sigma * gauss(rng));
      }
    const NoiseEstimate est = immerkaer_variance(img, rows, cols);
    EXPECT_EQ(est.windows, static_cast<std::size_t>((rows - 2) * (cols - 2)));
    EXPECT_NEAR(est.variance, sigma * sigma, 0.1 * sigma * sigma) << "sigma " << sigma;
  }
  // A constant and a linear image have zero estimate; invalid pixels exclude their windows.
  std::vector<float> lin(100);
  for (int i = 0; i < 100; ++i) lin[static_cast<std::size_t>(i)] = 0.01f * static_cast<float>(i % 10 + i / 10);
  EXPECT_NEAR(immerkaer_variance(lin, 10, 10).variance, 0.0, 1e-12);
  lin[55] = -1.0f;
  EXPECT_EQ(immerkaer_variance(lin, 10, 10).windows, 64u - 9u);
  EXPECT_THROW(immerkaer_variance(lin, 3, 3), UsageError);
}

// A planar scanner's image (one or two rows) has no 3x3 window: the 1-D kernel [1, -2, 1] along the rows gives
// the same variance of added Gaussian noise (within 10 %), zero on a linear profile, and skips invalid pixels.
TEST(Immerkaer, EstimatesNoiseOnOneRow) {
  const int cols = 20000;
  std::mt19937_64 rng(5);
  for (const int rows : {1, 2}) {
    for (double sigma : {0.01, 0.05, 0.12}) {
      std::vector<float> img(static_cast<std::size_t>(rows) * cols);
      for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c) {
          const double smooth = 2.0 + 0.2 * std::sin(c * 0.002) + 0.00001 * c + 0.05 * r;
          img[static_cast<std::size_t>(r) * cols + c] = static_cast<float>(smooth + sigma * gauss(rng));
        }
      const NoiseEstimate est = immerkaer_variance(img, rows, cols);
      EXPECT_TRUE(est.one_row);
      EXPECT_EQ(est.windows, static_cast<std::size_t>(rows * (cols - 2)));
      EXPECT_NEAR(est.variance, sigma * sigma, 0.1 * sigma * sigma) << "rows " << rows << " sigma " << sigma;
    }
  }
  // Structure (a step of 0.3 every 50 pixels: 4 % of the windows) does not read as noise: within 20 % of the
  // added noise's variance, where the mean square of the responses is ~7 times it.
  {
    const double sigma = 0.01;
    std::vector<float> img(static_cast<std::size_t>(cols));
    double ms = 0.0;
    for (int c = 0; c < cols; ++c)
      img[static_cast<std::size_t>(c)] = static_cast<float>(1.0 + 0.3 * ((c / 50) % 2) + sigma * gauss(rng));
    for (int c = 1; c + 1 < cols; ++c) {
      const double v = img[c - 1] - 2.0 * img[c] + img[c + 1];
      ms += v * v / 6.0 / (cols - 2);
    }
    EXPECT_GT(ms, 5 * sigma * sigma);
    EXPECT_NEAR(immerkaer_variance(img, 1, cols).variance, sigma * sigma, 0.2 * sigma * sigma);
  }
  std::vector<float> lin(50);
  for (int i = 0; i < 50; ++i) lin[static_cast<std::size_t>(i)] = 0.3f + 0.01f * static_cast<float>(i);
  EXPECT_NEAR(immerkaer_variance(lin, 1, 50).variance, 0.0, 1e-10);
  EXPECT_EQ(immerkaer_variance(lin, 1, 50).windows, 48u);
  lin[10] = -1.0f;  // an invalid pixel drops the three windows that hold it
  EXPECT_EQ(immerkaer_variance(lin, 1, 50).windows, 45u);
  EXPECT_EQ(immerkaer_variance(std::vector<float>(2, 0.5f), 1, 2).windows, 0u);
  // The noise test on a one-row range image: a clean planar profile is not noisy, the evaluation's degradation
  // (variance 0.015 on the normalised image) is.
  RangeImage im;
  im.rows = 1;
  im.cols = 360;
  im.range.resize(360);
  for (int c = 0; c < 360; ++c) im.range[static_cast<std::size_t>(c)] = static_cast<float>(4.0 + std::sin(c * 0.03));
  LidarNoiseConfig cfg;
  cfg.max_range_m = 30.0;
  EXPECT_FALSE(lidar_noise_test(im, cfg).noisy);
  for (auto& v : im.range)
    v = static_cast<float>(std::clamp(v / 30.0 + std::sqrt(0.015) * gauss(rng), 0.0, 1.0) * 30.0);
  EXPECT_TRUE(lidar_noise_test(im, cfg).noisy);
}

TEST(WifiWeak, FlagsEachClause) {
  auto reading = [](Mac m, int rssi) {
    ApReading r;
    r.mac = m;
    r.rssi_dbm = rssi;
    return r;
  };
  Fingerprint anchor;
  anchor.readings = {reading(1, -50), reading(2, -55), reading(3, -60)};
  WifiScan q;
  q.readings = {reading(1, -52), reading(2, -58), reading(3, -61)};
  const WifiWeakConfig cfg;
  EXPECT_FALSE(wifi_weak_test(q, &anchor, cfg).weak);
  EXPECT_TRUE(wifi_weak_test(q, nullptr, cfg).weak);
  WifiScan far = q;
  for (auto& r : far.readings) r.rssi_dbm -= 25;  // -77..-86: 25 dB below the anchor
  const auto w = wifi_weak_test(far, &anchor, cfg);
  EXPECT_TRUE(w.weak);
  EXPECT_NEAR(w.mean_drop_db, (27.0 + 28.0 + 26.0) / 3.0, 1e-9);  // anchor minus query, per shared AP
  WifiScan few;
  few.readings = {reading(1, -40)};
  EXPECT_TRUE(wifi_weak_test(few, &anchor, cfg).weak);
}

PlaceCandidate cand(std::size_t id, double x) { return {id, Eigen::Vector3d(x, 0, 0), 0.0}; }

TEST(Selection, SwitchingRuleAndIntersectionByPlace) {
  const std::vector<PlaceCandidate> l = {cand(0, 0), cand(1, 50), cand(2, 100), cand(3, 200)};
  const std::vector<PlaceCandidate> w = {cand(10, 101), cand(11, 49), cand(12, 300)};
  SelectionConfig cfg;
  cfg.wifi_first = false;
  auto r = select_candidates(l, w, false, false, cfg);
  EXPECT_EQ(r.branch, Branch::kFused);
  ASSERT_EQ(r.candidates.size(), 2u);
  // l1 (rank 1) + w1 (rank 1) = 2 ties with l2 (rank 2) + w0 (rank 0) = 2: LiDAR rank breaks the tie.
  EXPECT_EQ(r.candidates[0].lidar_id, 1u);
  EXPECT_EQ(r.candidates[0].wifi_id, 11u);
  EXPECT_EQ(r.candidates[1].lidar_id, 2u);
  r = select_candidates(l, w, true, false, cfg);
  EXPECT_EQ(r.branch, Branch::kWifiOnly);
  EXPECT_EQ(r.candidates.size(), 3u);
  r = select_candidates(l, w, false, true, cfg);
  EXPECT_EQ(r.branch, Branch::kLidarOnly);
  EXPECT_EQ(r.candidates.size(), 4u);
  const std::vector<PlaceCandidate> w_far = {cand(20, 500), cand(21, 51.5)};
  cfg.agree_radius_m = 1.0;
  r = select_candidates(l, w_far, false, false, cfg);
  EXPECT_EQ(r.branch, Branch::kUnionFallback);
  ASSERT_EQ(r.candidates.size(), 6u);  // l0 w0 l1 w1 l2 l3
  EXPECT_EQ(r.candidates[1].wifi_id, 20u);
  EXPECT_EQ(r.candidates[2].lidar_id, 1u);
  EXPECT_FALSE(r.reason.empty());
  // Wi-Fi first: the intersection is ranked by Wi-Fi rank (l2~w0 before l1~w1), the union starts with w0.
  cfg.wifi_first = true;
  cfg.agree_radius_m = 3.0;
  r = select_candidates(l, w, false, false, cfg);
  ASSERT_EQ(r.candidates.size(), 2u);
  EXPECT_EQ(r.candidates[0].lidar_id, 2u);
  EXPECT_EQ(r.candidates[0].wifi_id, 10u);
  cfg.agree_radius_m = 1.0;
  r = select_candidates(l, w_far, false, false, cfg);
  EXPECT_EQ(r.branch, Branch::kUnionFallback);
  ASSERT_EQ(r.candidates.size(), 6u);  // w0 l0 w1 l1 l2 l3
  EXPECT_EQ(r.candidates[0].wifi_id, 20u);
  EXPECT_EQ(r.candidates[1].lidar_id, 0u);
  EXPECT_EQ(select_candidates({}, w, false, false, cfg).branch, Branch::kWifiOnly);
  EXPECT_EQ(select_candidates(l, {}, false, false, cfg).branch, Branch::kLidarOnly);
  EXPECT_TRUE(select_candidates({}, {}, false, false, cfg).candidates.empty());
}

}  // namespace
}  // namespace radiomap
