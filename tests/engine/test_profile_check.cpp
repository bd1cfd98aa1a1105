// The profile check (profile_check.hpp) against references: the map slice's range profile against the exact ray
// cast of an analytic scene, the censored mean against numerical integration, and known poses of that scene
// recovered from scans under the evaluation protocol's noise (12 m standard deviation).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "radiomap/angles.hpp"
#include "radiomap/descriptor.hpp"
#include "radiomap/error.hpp"
#include "radiomap/reloc/profile_check.hpp"
#include "radiomap/reloc/relocalizer.hpp"
#include "radiomap/reloc/scan_match.hpp"
#include "synthetic.hpp"

namespace radiomap {
namespace {

using namespace reloc;
using test::pose;

LidarModel model() {
  LidarModel m = LidarModel::vlp16_hires();
  m.azimuth_bins = 900;
  return m;
}

/// The query points of a scan of `scene` from (x, y, yaw) by the sensor `m`, its range image degraded as the
/// evaluation's noise protocol does: each range + N(0, sigma^2), clamped to the sensor's range.
std::vector<Eigen::Vector3f> noisy_points(const test::Scene& scene, double x, double y, double yaw, double sigma,
                                          unsigned seed, const LidarModel& m = model()) {
  const auto ex = make_extractor("fourier", m);
  RangeImage img = ex->project(test::cast_scan(scene, m, x, y, yaw));
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, sigma);
  for (float& v : img.range)
    if (v >= 0) v = static_cast<float>(std::clamp(v + n(rng), m.min_range_m, m.max_range_m));
  return range_image_points(img, m);
}

/// The scene's vertical surfaces (walls and pillars) sampled every 5 cm, from 1 m below to 1 m above the sensor:
/// a complete map, so that a ray's first hit is the scene's own.
std::vector<Eigen::Vector3f> surfaces(const test::Scene& scene) {
  std::vector<Eigen::Vector3f> cloud;
  const double h = 0.05;
  auto column = [&](double x, double y) {
    for (double z = -1.0; z <= 1.0 + 1e-9; z += 0.1) cloud.emplace_back(x, y, z);
  };
  for (double x = scene.xmin; x <= scene.xmax + 1e-9; x += h) {
    column(x, scene.ymin);
    column(x, scene.ymax);
  }
  for (double y = scene.ymin; y <= scene.ymax + 1e-9; y += h) {
    column(scene.xmin, y);
    column(scene.xmax, y);
  }
  for (const auto& p : scene.pillars)
    for (double a = 0; a < 2 * kPi; a += h / p.r) column(p.x + p.r * std::cos(a), p.y + p.r * std::sin(a));
  return cloud;
}

double angle_diff(double a, double b) { return std::atan2(std::sin(a - b), std::cos(a - b)); }

TEST(ScanMatcherProfile, ReadsTheWallDistancesOfAnAnalyticScene) {
  const test::Scene scene;
  const ScanMatcher matcher(surfaces(scene), ScanMatchConfig{});
  for (const auto& [x, y] : std::vector<std::pair<double, double>>{{0.5, 0.5}, {-7.0, 1.5}, {9.0, 3.0}}) {
    const int A = 360;
    const std::vector<float> prof = matcher.horizontal_profile(Eigen::Vector3d(x, y, 0), A, 40.0);
    ASSERT_EQ(prof.size(), static_cast<std::size_t>(A));
    std::vector<double> err;
    // The grid stands for each surface with its cells: the first hit lies between the exact casts against the
    // scene with every surface grown and shrunk by a cell's diagonal plus the ray's step (0.33 m).
    const double g = 0.2 * std::sqrt(2.0) + 0.05;
    test::Scene grown = scene, shrunk = scene;
    grown.xmin += g, grown.xmax -= g, grown.ymin += g, grown.ymax -= g;
    shrunk.xmin -= g, shrunk.xmax += g, shrunk.ymin -= g, shrunk.ymax += g;
    for (auto& p : grown.pillars) p.r += g;
    for (auto& p : shrunk.pillars) p.r -= g;
    for (int k = 0; k < A; ++k) {
      const double phi = 2 * kPi * k / A, c = std::cos(phi), s = std::sin(phi);
      const float d = prof[static_cast<std::size_t>(k)];
      ASSERT_FALSE(std::isnan(d)) << k;
      EXPECT_GE(d, grown.cast(x, y, 0.0, c, s, 0.0) - 1e-6) << k << " at " << x << ", " << y;
      EXPECT_LE(d, shrunk.cast(x, y, 0.0, c, s, 0.0) + 1e-6) << k << " at " << x << ", " << y;
      err.push_back(std::abs(d - scene.cast(x, y, 0.0, c, s, 0.0)));
    }
    std::sort(err.begin(), err.end());
    EXPECT_LT(err[err.size() / 2], 0.2);  // most rays: within a cell of the exact wall distance
  }
  // Several positions on one grid: each profile bit for bit its own.
  const std::vector<Eigen::Vector3d> several = {{0.5, 0.5, 0}, {-7.0, 1.5, 0}, {9.0, 3.0, 0}, {9.5, 3.0, 0}};
  const auto profiles = matcher.horizontal_profiles(several, 360, 40.0);
  ASSERT_EQ(profiles.size(), several.size());
  for (std::size_t i = 0; i < several.size(); ++i) {
    const auto one = matcher.horizontal_profile(several[i], 360, 40.0);
    for (std::size_t k = 0; k < one.size(); ++k)
      EXPECT_TRUE(one[k] == profiles[i][k] || (std::isnan(one[k]) && std::isnan(profiles[i][k]))) << i << " " << k;
  }
  EXPECT_THROW(matcher.horizontal_profiles({{0, 0, 0}, {1, 0, 0.5}}, 36, 10.0), UsageError);  // two heights
  // Nothing within reach reads NaN: from the room's centre no wall is within 2 m.
  const std::vector<float> near = matcher.horizontal_profile(Eigen::Vector3d(0.0, 2.0, 0), 36, 1.0);
  for (const float v : near) EXPECT_TRUE(std::isnan(v)) << v;
  EXPECT_THROW(matcher.horizontal_profile(Eigen::Vector3d::Zero(), 0, 10.0), UsageError);
}

TEST(CensoredMean, MatchesNumericalIntegration) {
  for (const auto& [d, sigma, lo, hi] : std::vector<std::array<double, 4>>{
           {3.0, 12.2, 0.3, 100.0}, {50.0, 12.2, 0.3, 100.0}, {98.0, 14.7, 0.5, 120.0}, {5.0, 0.5, 0.3, 100.0}}) {
    // E[clamp(X, lo, hi)], X ~ N(d, sigma^2): the midpoint rule over d +- 12 sigma.
    const int n = 200000;
    const double a = d - 12 * sigma, h = 24 * sigma / n;
    double e = 0;
    for (int i = 0; i < n; ++i) {
      const double x = a + (i + 0.5) * h;
      e += std::clamp(x, lo, hi) * std::exp(-0.5 * std::pow((x - d) / sigma, 2)) / (sigma * std::sqrt(2 * kPi)) * h;
    }
    EXPECT_NEAR(censored_mean(d, sigma, lo, hi), e, 1e-6 * std::max(1.0, e)) << d << " " << sigma;
  }
}

TEST(ProfileCheck, FindsThePlaceAndHeadingOfAScanUnderTwelveMetresOfNoise) {
  const test::Scene scene;
  const ScanMatcher matcher(surfaces(scene), ScanMatchConfig{});
  const LidarModel m = model();
  const double sigma = std::sqrt(0.015) * m.max_range_m;  // the protocol's variance on the normalised image: 12.2 m
  ProfileCheckConfig cfg;
  cfg.range_m = m.max_range_m;  // the Relocalizer's default
  for (const auto& [x, y, yaw] :
       std::vector<std::array<double, 3>>{{1.25, 2.6, -0.4}, {-6.5, -1.0, 2.1}, {10.0, 5.5, 1.0}}) {
    const auto pts = noisy_points(scene, x, y, yaw, sigma, 7);
    // Candidates: four places elsewhere in the room, and one 1.4 m from the truth (third).
    std::vector<Eigen::Vector3d> cands = {{-9, 7, 0}, {12, -3, 0}, {x + 1.0, y - 1.0, 0}, {-3, 6.5, 0}, {6, -3.5, 0}};
    const ProfileCheckResult r = profile_check(pts, sigma, m.min_range_m, m.max_range_m, cands, matcher, cfg);
    ASSERT_TRUE(r.attempted) << r.reason;
    ASSERT_EQ(r.entries.size(), cands.size());
    EXPECT_EQ(r.entries.front().input_rank, 2u) << x << ", " << y;
    EXPECT_LT((r.entries.front().position - Eigen::Vector3d(x, y, 0)).head<2>().norm(), 1.1);
    // The heading to a few degrees: 360 bins of about 20 returns, each 12 m off, against walls 2-14 m away.
    EXPECT_LT(std::abs(angle_diff(r.entries.front().yaw_rad, yaw)), 6.0 * kPi / 180) << r.entries.front().yaw_rad;
    EXPECT_EQ(r.entries.front().log_likelihood, 0.0);
    for (std::size_t i = 1; i < r.entries.size(); ++i)
      EXPECT_LE(r.entries[i].log_likelihood + r.entries[i].log_prior,
                r.entries[i - 1].log_likelihood + r.entries[i - 1].log_prior);
    EXPECT_LT(r.entries[1].log_likelihood, -10.0);  // the other places are far less likely
    // The same inputs give the same answer.
    const ProfileCheckResult again = profile_check(pts, sigma, m.min_range_m, m.max_range_m, cands, matcher, cfg);
    EXPECT_EQ(again.entries.front().position, r.entries.front().position);
    EXPECT_EQ(again.entries.front().yaw_rad, r.entries.front().yaw_rad);
  }
  // chi2_per_bin: about 1 where the scan is the map's scene under the model's noise (the best pose's cost per bin
  // over sigma^2, each bin's mean of n returns off by sigma / sqrt(n)); well above 1 where the scan's room is not the
  // map's (its walls 1.5 m further out on every side, the pillars gone).
  {
    const auto pts = noisy_points(scene, 1.25, 2.6, -0.4, sigma, 11);
    const ProfileCheckResult r =
        profile_check(pts, sigma, m.min_range_m, m.max_range_m, {{1.25, 2.6, 0}}, matcher, cfg);
    ASSERT_TRUE(r.attempted);
    EXPECT_GT(r.chi2_per_bin, 0.6);
    EXPECT_LT(r.chi2_per_bin, 1.6);
    test::Scene other = scene;
    other.xmin -= 1.5, other.xmax += 1.5, other.ymin -= 1.5, other.ymax += 1.5;
    other.pillars.clear();
    const ProfileCheckResult off = profile_check(noisy_points(other, 1.25, 2.6, -0.4, sigma, 11), sigma, m.min_range_m,
                                                 m.max_range_m, {{1.25, 2.6, 0}}, matcher, cfg);
    ASSERT_TRUE(off.attempted);
    EXPECT_GT(off.chi2_per_bin, 2.0 * r.chi2_per_bin) << r.chi2_per_bin;
  }
  // No noise level, no candidate, no return near the horizon: not attempted, and why.
  const auto pts = noisy_points(scene, 1.0, 1.0, 0.0, sigma, 1);
  EXPECT_FALSE(profile_check(pts, 0.0, m.min_range_m, m.max_range_m, {{0, 0, 0}}, matcher, cfg).attempted);
  EXPECT_FALSE(profile_check(pts, sigma, m.min_range_m, m.max_range_m, {}, matcher, cfg).attempted);
  const std::vector<Eigen::Vector3f> up = {{0.1f, 0.0f, 5.0f}, {0.0f, 0.1f, 3.0f}};
  const ProfileCheckResult none = profile_check(up, sigma, m.min_range_m, m.max_range_m, {{0, 0, 0}}, matcher, cfg);
  EXPECT_FALSE(none.attempted);
  EXPECT_NE(none.reason.find("horizon"), std::string::npos) << none.reason;
  cfg.azimuths = 4;
  EXPECT_THROW(profile_check(pts, sigma, m.min_range_m, m.max_range_m, {{0, 0, 0}}, matcher, cfg), UsageError);
}

TEST(LogNormalCdf, MatchesTheErfcInExtendedPrecision) {
  // Reference: log(erfc(-x / sqrt 2) / 2) in long double, whose range holds Phi(-60) ~ 1e-784 (a double's does not).
  for (const double x : {-60.0, -40.0, -30.5, -30.0, -29.5, -12.0, -3.0, -0.5, 0.0, 1.0, 4.0, 8.0}) {
    const long double ref = std::log(0.5L * std::erfc(-static_cast<long double>(x) / std::sqrt(2.0L)));
    EXPECT_NEAR(log_normal_cdf(x), static_cast<double>(ref), 1e-9 * std::max(1.0, std::abs(static_cast<double>(ref))))
        << x;
  }
  EXPECT_TRUE(std::isfinite(log_normal_cdf(-1e6)));
}

/// -2 sigma^2 log-likelihood of the query's returns within 5 deg of the horizon at a pose (position, yaw), each
/// return on its own (a brute force of the profile check's models): `censored` reads each return with the censored
/// Gaussian's density or clamp probability against the map wall of its bin; otherwise each bin's mean range against
/// its censored mean, weighted by its count (the squared deviation).
double brute_cost(const std::vector<Eigen::Vector3f>& pts, const ScanMatcher& matcher, const Eigen::Vector3d& pos,
                  double yaw, double sigma, double lo, double hi, double range, bool censored) {
  const int A = 360;
  const std::vector<float> prof = matcher.horizontal_profile(pos, A, range);
  int s = static_cast<int>(std::lround(yaw / (2 * kPi) * A));
  s = ((s % A) + A) % A;
  const auto log_phi = [](long double x) {
    return static_cast<double>(std::log(0.5L * std::erfc(-x / std::sqrt(2.0L))));
  };
  std::vector<double> sum(A, 0.0), cnt(A, 0.0), truth(A, 0.0);
  double cost = 0;
  for (const auto& p : pts) {
    if (std::abs(std::atan2(p.z(), std::hypot(p.x(), p.y()))) > 5.0 * kPi / 180) continue;
    int b = static_cast<int>(std::floor(std::atan2(p.y(), p.x()) / (2 * kPi) * A + 0.5));
    b = ((b % A) + A) % A;
    const float d = prof[static_cast<std::size_t>((b + s) % A)];
    const double r = std::isnan(d) ? range : d, o = p.norm();
    sum[b] += o, cnt[b] += 1, truth[b] = r;
    if (!censored) continue;
    if (o <= lo + 1e-3)
      cost += -2 * sigma * sigma * log_phi((lo - r) / sigma);
    else if (o >= hi - 1e-3)
      cost += -2 * sigma * sigma * log_phi((r - hi) / sigma);
    else
      cost += (o - r) * (o - r);
  }
  if (!censored)
    for (int b = 0; b < A; ++b)
      if (cnt[b] > 0) cost += cnt[b] * std::pow(sum[b] / cnt[b] - censored_mean(truth[b], sigma, lo, hi), 2);
  return cost;
}

TEST(ProfileCheck, ScoresEveryReturnByTheCensoredGaussiansLikelihood) {
  // A sensor that reads 1-20 m in the 27 x 14 m room under 12.2 m of noise: about a third of the returns read at
  // the near clamp and, off the far walls, many at the far one.
  const test::Scene scene;
  const ScanMatcher matcher(surfaces(scene), ScanMatchConfig{});
  LidarModel m = model();
  m.min_range_m = 1.0;
  m.max_range_m = 20.0;
  const double sigma = 12.2;
  ProfileCheckConfig cfg;
  cfg.range_m = m.max_range_m;
  cfg.fit_sigma = false;  // scored at the sigma given (the refit: below)
  const std::vector<Eigen::Vector3d> cands = {{-9, 7, 0}, {12, -3, 0}, {2.25, 1.6, 0}, {-3, 6.5, 0}, {6, -3.5, 0}};
  const auto pts = noisy_points(scene, 1.25, 2.6, -0.4, sigma, 5, m);
  std::size_t at_lo = 0, at_hi = 0;
  for (const auto& p : pts) {
    if (std::abs(std::atan2(p.z(), std::hypot(p.x(), p.y()))) > 5.0 * kPi / 180) continue;
    at_lo += p.norm() <= m.min_range_m + 1e-3;
    at_hi += p.norm() >= m.max_range_m - 1e-3;
  }
  ASSERT_GT(at_lo, 1000u);
  ASSERT_GT(at_hi, 200u);
  for (const auto model : {ProfileCheckConfig::Model::kCensoredLikelihood, ProfileCheckConfig::Model::kCensoredMean}) {
    cfg.model = model;
    const bool censored = model == ProfileCheckConfig::Model::kCensoredLikelihood;
    const ProfileCheckResult r = profile_check(pts, sigma, m.min_range_m, m.max_range_m, cands, matcher, cfg);
    ASSERT_TRUE(r.attempted) << r.reason;
    ASSERT_EQ(r.entries.size(), cands.size());
    EXPECT_GT(r.clamped_cells, r.cells / 2);
    EXPECT_EQ(r.entries.front().input_rank, 2u);  // the candidate 1.4 m from the truth
    // Every candidate's log-likelihood, relative to the best's, is the brute force's at the poses it reports.
    const auto& e0 = r.entries.front();
    const double c0 =
        brute_cost(pts, matcher, e0.position, e0.yaw_rad, sigma, m.min_range_m, m.max_range_m, cfg.range_m, censored);
    for (std::size_t i = 1; i < r.entries.size(); ++i) {
      const auto& e = r.entries[i];
      const double ci =
          brute_cost(pts, matcher, e.position, e.yaw_rad, sigma, m.min_range_m, m.max_range_m, cfg.range_m, censored);
      const double ll = -(ci - c0) / (2 * sigma * sigma);
      EXPECT_NEAR(e.log_likelihood, ll, 1e-4 * std::abs(ll) + 1e-3) << i << (censored ? " censored" : " mean");
    }
    // chi2_per_bin reads every return's mean against its censored mean at the best pose, whichever the model.
    const double chi2 =
        brute_cost(pts, matcher, e0.position, e0.yaw_rad, sigma, m.min_range_m, m.max_range_m, cfg.range_m, false);
    EXPECT_NEAR(r.chi2_per_bin, chi2 / (static_cast<double>(r.cells) * sigma * sigma), 1e-6 * r.chi2_per_bin);
  }
  // The refit noise level. Given 0.7 of the true sigma (what the noise test reads off a clamped image), the check
  // recovers it to 5 %, and it is the brute force's most likely sigma at the pose found: its log-likelihood beats
  // sigma 2 % either side.
  cfg.fit_sigma = true;
  cfg.model = ProfileCheckConfig::Model::kCensoredLikelihood;
  const ProfileCheckResult fit = profile_check(pts, 0.7 * sigma, m.min_range_m, m.max_range_m, cands, matcher, cfg);
  ASSERT_TRUE(fit.attempted);
  EXPECT_EQ(fit.scan_sigma_m, 0.7 * sigma);
  EXPECT_NEAR(fit.sigma_m, sigma, 0.05 * sigma);
  EXPECT_EQ(fit.entries.front().input_rank, 2u);
  const auto& e = fit.entries.front();
  const auto log_lik = [&](double sg) {
    // -2 sg^2 log L leaves out the density's -log sg per return between the clamps: added back.
    const double c =
        brute_cost(pts, matcher, e.position, e.yaw_rad, sg, m.min_range_m, m.max_range_m, cfg.range_m, true);
    double inner = 0;
    for (const auto& p : pts)
      if (std::abs(std::atan2(p.z(), std::hypot(p.x(), p.y()))) <= 5.0 * kPi / 180 && p.norm() > m.min_range_m + 1e-3 &&
          p.norm() < m.max_range_m - 1e-3)
        inner += 1;
    return -c / (2 * sg * sg) - inner * std::log(sg);
  };
  EXPECT_GT(log_lik(fit.sigma_m), log_lik(0.98 * fit.sigma_m));
  EXPECT_GT(log_lik(fit.sigma_m), log_lik(1.02 * fit.sigma_m));
}

// The input order's prior: (1 + i)^-rank_prior. The log-likelihoods do not depend on it; the order is by their sum
// with -rank_prior log(1 + i), so a prior just strong enough to bridge the gap between the most likely candidate and
// one ranked before it puts that one first, and one just too weak does not.
TEST(ProfileCheck, OrdersTheCandidatesByLikelihoodTimesTheInputOrdersPrior) {
  const test::Scene scene;
  const ScanMatcher matcher(surfaces(scene), ScanMatchConfig{});
  const LidarModel m = model();
  const double sigma = std::sqrt(0.015) * m.max_range_m;
  ProfileCheckConfig cfg;
  cfg.range_m = m.max_range_m;
  cfg.rank_prior = 0.0;
  // The truth is 1.4 m from the fourth candidate; the second is 2.5 m from it, the others far.
  const std::vector<Eigen::Vector3d> cands = {{-9, 7, 0}, {3.5, 3.5, 0}, {12, -3, 0}, {2.25, 1.6, 0}, {6, -3.5, 0}};
  const auto pts = noisy_points(scene, 1.25, 2.6, -0.4, sigma, 7);
  const ProfileCheckResult flat = profile_check(pts, sigma, m.min_range_m, m.max_range_m, cands, matcher, cfg);
  ASSERT_TRUE(flat.attempted) << flat.reason;
  ASSERT_EQ(flat.entries.front().input_rank, 3u);
  std::vector<double> ll(cands.size());
  for (const auto& e : flat.entries) {
    ll[e.input_rank] = e.log_likelihood;
    EXPECT_EQ(e.log_prior, 0.0);
  }
  // The prior that makes candidate j (ranked before the most likely one) tie with it: gap / log((1 + 3) / (1 + j)).
  std::size_t j = 0;
  double bridge = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < 3; ++i) {
    const double need = -ll[i] / std::log(4.0 / (1.0 + static_cast<double>(i)));
    if (need < bridge) bridge = need, j = i;
  }
  ASSERT_TRUE(std::isfinite(bridge));
  for (const double lambda : {0.99 * bridge, 1.01 * bridge, 5.0}) {
    cfg.rank_prior = lambda;
    const ProfileCheckResult r = profile_check(pts, sigma, m.min_range_m, m.max_range_m, cands, matcher, cfg);
    ASSERT_TRUE(r.attempted);
    ASSERT_EQ(r.entries.size(), cands.size());
    std::vector<std::size_t> want(cands.size());
    for (std::size_t i = 0; i < want.size(); ++i) want[i] = i;
    const auto post = [&](std::size_t i) { return ll[i] - lambda * std::log(1.0 + static_cast<double>(i)); };
    std::stable_sort(want.begin(), want.end(), [&](std::size_t a, std::size_t b) { return post(a) > post(b); });
    for (std::size_t i = 0; i < r.entries.size(); ++i) {
      const auto& e = r.entries[i];
      EXPECT_EQ(e.input_rank, want[i]) << "lambda " << lambda << ", entry " << i;
      EXPECT_NEAR(e.log_likelihood, ll[e.input_rank], 1e-9 * (1 + std::abs(ll[e.input_rank])));
      EXPECT_NEAR(e.log_prior, -lambda * std::log(1.0 + static_cast<double>(e.input_rank)), 1e-12);
    }
    if (lambda < bridge) {
      EXPECT_EQ(r.entries.front().input_rank, 3u) << lambda;
    }
    if (lambda > bridge && lambda != 5.0) {
      EXPECT_EQ(r.entries.front().input_rank, j) << lambda;
    }
  }
  cfg.rank_prior = -1.0;
  EXPECT_THROW(profile_check(pts, sigma, m.min_range_m, m.max_range_m, cands, matcher, cfg), UsageError);
}

/// The scene's floor and ceiling sampled every 0.25 m over the room.
std::vector<Eigen::Vector3f> floor_and_ceiling(const test::Scene& scene, double ceil_z) {
  std::vector<Eigen::Vector3f> cloud;
  for (double x = scene.xmin; x <= scene.xmax + 1e-9; x += 0.25)
    for (double y = scene.ymin; y <= scene.ymax + 1e-9; y += 0.25) {
      cloud.emplace_back(x, y, scene.floor_z);
      cloud.emplace_back(x, y, ceil_z);
    }
  return cloud;
}

TEST(ColumnHeights, HoldsEachCellsLowestAndHighestPointAndItsFirstStamp) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-6.0, 6.0), t(0.0, 100.0);
  std::vector<Eigen::Vector3f> pts;
  std::vector<double> stamps;
  for (int i = 0; i < 3000; ++i) {
    pts.emplace_back(static_cast<float>(u(rng)), static_cast<float>(u(rng)), static_cast<float>(u(rng)));
    stamps.push_back(t(rng));
  }
  pts.emplace_back(std::nanf(""), 0.0f, 0.0f);  // skipped
  stamps.push_back(0.0);
  const ColumnHeights h(pts, stamps, 1.5);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d p(u(rng), u(rng), 0.0);
    const double before = t(rng);
    // Brute force: the points over p's cell.
    const auto cell = [](double v) { return std::floor(v / 1.5); };
    float lo = 1e9f, hi = -1e9f;
    double first = 1e9;
    for (std::size_t i = 0; i + 1 < pts.size(); ++i)
      if (cell(pts[i].x()) == cell(p.x()) && cell(pts[i].y()) == cell(p.y())) {
        lo = std::min(lo, pts[i].z()), hi = std::max(hi, pts[i].z());
        first = std::min(first, stamps[i]);
      }
    const ColumnHeights::Column* c = h.at(p, before);
    if (first >= before) {
      EXPECT_EQ(c, nullptr) << p.transpose();
      continue;
    }
    ASSERT_NE(c, nullptr) << p.transpose();
    EXPECT_EQ(c->min_z, lo);
    EXPECT_EQ(c->max_z, hi);
    EXPECT_EQ(c->first_stamp, first);
  }
  EXPECT_EQ(h.at(Eigen::Vector3d(50, 50, 0)), nullptr);  // no point over it
  EXPECT_THROW(ColumnHeights(pts, {1.0}, 1.0), UsageError);
  EXPECT_THROW(ColumnHeights(pts, {}, 0.0), UsageError);
}

TEST(ProfileCheck, ReadsEveryRingAgainstTheWallsTheFloorAndTheCeiling) {
  // A low room: the rings off the horizon meet the floor (0.8 m below the sensor) within 4.5-7.6 m and the ceiling
  // (1.6 m above) within 9-15 m, most of them before a wall.
  test::Scene scene;
  scene.floor_z = -0.8;
  scene.ceil_z = 1.6;
  std::vector<Eigen::Vector3f> cloud = surfaces(scene);
  const ScanMatcher matcher(cloud, ScanMatchConfig{});
  const auto heights_of = [&](double ceil_z) {
    std::vector<Eigen::Vector3f> c = cloud;
    for (const auto& p : floor_and_ceiling(scene, ceil_z)) c.push_back(p);
    return ColumnHeights(c, {});
  };
  const ColumnHeights heights = heights_of(scene.ceil_z);
  const LidarModel m = model();  // 16 rings over +-10 deg, 8 of them within 5 deg of the horizon
  const double sigma = std::sqrt(0.015) * m.max_range_m;
  ProfileCheckConfig cfg;
  cfg.range_m = m.max_range_m;
  cfg.off_horizon_max_deg = 25.0;  // every ring
  // The reading off the horizon is tested on the censored mean, which places a scan of this analytic room more
  // finely than the likelihood (docs/evaluation.md: the profile check's model); the places are the same.
  cfg.model = ProfileCheckConfig::Model::kCensoredMean;
  const double inf = std::numeric_limits<double>::infinity();
  const auto pts = noisy_points(scene, 1.25, 2.6, -0.4, sigma, 11);
  const std::vector<Eigen::Vector3d> truth = {{1.25, 2.6, 0}};
  const ProfileCheckResult band = profile_check(pts, sigma, m.min_range_m, m.max_range_m, truth, matcher, cfg);
  const ProfileCheckResult all =
      profile_check(pts, sigma, m.min_range_m, m.max_range_m, truth, matcher, cfg, inf, &heights);
  ASSERT_TRUE(band.attempted && all.attempted);
  EXPECT_EQ(all.returns, pts.size());  // every return of the 16 rings
  EXPECT_EQ(all.rings, 9u);            // the band's 8 rings as one group, and the 8 off it
  EXPECT_EQ(band.rings, 1u);
  EXPECT_EQ(band.returns * 2, pts.size());
  // The model explains every ring at the true pose. Read against a ceiling 3 m too high, or with no floor and
  // ceiling (every ring read as the walls'), the rings off the horizon are explained worse: the true pose's cost,
  // -2 log-likelihood (sigma^2 units), is higher by more than 10.
  ASSERT_EQ(all.cells, band.cells + 8 * 360u);
  EXPECT_LT(all.chi2_per_bin, 1.2) << band.chi2_per_bin;
  const auto excess = [&](const ProfileCheckResult& r) {
    return (r.chi2_per_bin - all.chi2_per_bin) * static_cast<double>(all.cells);
  };
  const ColumnHeights high = heights_of(scene.ceil_z + 3.0);
  const ProfileCheckResult off =
      profile_check(pts, sigma, m.min_range_m, m.max_range_m, truth, matcher, cfg, inf, &high);
  EXPECT_GT(excess(off), 10.0);
  const ColumnHeights walls_only(cloud, {});  // columns with no floor below and no ceiling above the sensor
  const ProfileCheckResult flat =
      profile_check(pts, sigma, m.min_range_m, m.max_range_m, truth, matcher, cfg, inf, &walls_only);
  EXPECT_GT(excess(flat), 10.0);
  // It finds the place and the heading, and the other places are less likely than the band alone finds them (twice
  // the returns read).
  for (const auto& [x, y, yaw] :
       std::vector<std::array<double, 3>>{{1.25, 2.6, -0.4}, {-6.5, -1.0, 2.1}, {10.0, 5.5, 1.0}}) {
    const auto q = noisy_points(scene, x, y, yaw, sigma, 7);
    std::vector<Eigen::Vector3d> cands = {{-9, 7, 0}, {12, -3, 0}, {x + 1.0, y - 1.0, 0}, {-3, 6.5, 0}, {6, -3.5, 0}};
    const ProfileCheckResult r =
        profile_check(q, sigma, m.min_range_m, m.max_range_m, cands, matcher, cfg, inf, &heights);
    const ProfileCheckResult rb = profile_check(q, sigma, m.min_range_m, m.max_range_m, cands, matcher, cfg);
    ASSERT_TRUE(r.attempted && rb.attempted) << r.reason;
    EXPECT_EQ(r.entries.front().input_rank, 2u) << x << ", " << y;
    EXPECT_LT((r.entries.front().position - Eigen::Vector3d(x, y, 0)).head<2>().norm(), 1.5);  // a grid step
    EXPECT_LT(std::abs(angle_diff(r.entries.front().yaw_rad, yaw)), 6.0 * kPi / 180) << r.entries.front().yaw_rad;
    EXPECT_LT(r.entries[1].log_likelihood, rb.entries[1].log_likelihood) << x << ", " << y;
  }
  // off_horizon_max_deg at or below the band: the heights change nothing.
  cfg.off_horizon_max_deg = 5.0;
  const ProfileCheckResult same =
      profile_check(pts, sigma, m.min_range_m, m.max_range_m, truth, matcher, cfg, inf, &heights);
  EXPECT_EQ(same.returns, band.returns);
  EXPECT_EQ(same.chi2_per_bin, band.chi2_per_bin);
  cfg.off_horizon_max_deg = 90.0;
  EXPECT_THROW(profile_check(pts, sigma, m.min_range_m, m.max_range_m, truth, matcher, cfg, inf, &heights), UsageError);
}

}  // namespace
}  // namespace radiomap
