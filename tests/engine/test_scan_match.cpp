// The correlative scan matcher of the verification step against references: known poses of an exactly
// ray-cast scene, the exhaustive search over the same grid, and the analytic share of the rays that a mapped
// pillar the scan does not see intercepts.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>

#include "radiomap/angles.hpp"
#include "radiomap/error.hpp"
#include "radiomap/reloc/scan_match.hpp"
#include "synthetic.hpp"

namespace radiomap {
namespace {

using namespace reloc;
constexpr double kDeg = kPi / 180.0;

using test::pose;

double yaw_of(const Eigen::Isometry3d& T) { return std::atan2(T.linear()(1, 0), T.linear()(0, 0)); }
double angle_diff(double a, double b) { return std::atan2(std::sin(a - b), std::cos(a - b)); }

LidarModel model() {
  LidarModel m = LidarModel::vlp16_hires();
  m.azimuth_bins = 1800;
  return m;
}

/// A map cloud of `scene` from scans on a grid of survey poses (as a store's map is made).
std::vector<Eigen::Vector3f> survey(const test::Scene& scene) {
  std::vector<Eigen::Vector3f> cloud;
  const LidarModel m = model();
  for (double x = -10; x <= 13; x += 2.0)
    for (double y : {-3.0, 1.0, 6.5}) {
      const Eigen::Isometry3f T = pose(x, y, 0.3 * x).cast<float>();
      for (const auto& p : test::cast_scan(scene, m, x, y, 0.3 * x).points) cloud.push_back(T * p);
    }
  return cloud;
}

/// A map cloud of `scene` from a planar scanner's scans on a grid of survey poses, each pose in both headings.
std::vector<Eigen::Vector3f> planar_survey(const test::Scene& scene, const LidarModel& planar) {
  std::vector<Eigen::Vector3f> cloud;
  for (double x = -10; x <= 13; x += 1.0)
    for (double y : {-3.0, 1.0, 6.5})
      for (double yaw : {0.3 * x, 0.3 * x + kPi}) {
        const Eigen::Isometry3f T = pose(x, y, yaw).cast<float>();
        for (const auto& p : test::cast_scan(scene, planar, x, y, yaw).points) cloud.push_back(T * p);
      }
  return cloud;
}

TEST(ScanMatcher, RecoversAKnownPoseFromAnOffsetSeed) {
  const test::Scene scene;
  const ScanMatcher matcher(survey(scene), ScanMatchConfig{});
  for (const auto& [x, y, yaw] :
       std::vector<std::tuple<double, double, double>>{{0.7, 0.4, 0.5}, {-5.3, 6.1, -2.2}, {9.6, 2.9, 1.4}}) {
    const LidarScan scan = test::cast_scan(scene, model(), x, y, yaw, 0.1 * kDeg);
    // Seed 1.3 m / 0.9 m off and 1.5 deg off in yaw.
    const ScanMatchSeed seed{pose(x + 1.3, y - 0.9, yaw + 1.5 * kDeg)};
    const ScanMatchResult r = matcher.match(scan.points, {seed});
    ASSERT_TRUE(r.attempted) << r.reason;
    ASSERT_EQ(r.seeds.size(), 1u);
    const SeedMatch& m = r.seeds[0];
    EXPECT_LT((m.T_map_robot.translation() - Eigen::Vector3d(x, y, 0)).norm(), 0.2) << x << " " << y;
    EXPECT_LT(std::abs(angle_diff(yaw_of(m.T_map_robot), yaw)), 0.6 * kDeg);
    EXPECT_FALSE(m.flipped);
    EXPECT_GT(m.scan_score, 0.8);
    EXPECT_GT(m.map_score, 0.8);
    EXPECT_NEAR(m.score, m.scan_score * m.map_score, 1e-12);
  }
}

TEST(ScanMatcher, BranchAndBoundFindsTheExhaustiveSearchsBest) {
  const test::Scene scene;
  const auto cloud = survey(scene);
  ScanMatchConfig bnb;
  bnb.both_headings = false;
  ScanMatchConfig exhaustive = bnb;
  exhaustive.levels = 0;  // every pose is scored
  const ScanMatcher a(cloud, bnb), b(cloud, exhaustive);
  const LidarScan scan = test::cast_scan(scene, model(), 2.2, 4.1, -0.8, 0.1 * kDeg);
  const std::vector<ScanMatchSeed> seeds{{pose(4.0, 3.0, -0.8 + 2 * kDeg)}, {pose(-7.0, -2.0, 1.0)}};
  const ScanMatchResult ra = a.match(scan.points, seeds), rb = b.match(scan.points, seeds);
  ASSERT_TRUE(ra.attempted && rb.attempted);
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    EXPECT_NEAR(ra.seeds[i].scan_score, rb.seeds[i].scan_score, 1e-6) << "seed " << i;
    EXPECT_LT((ra.seeds[i].T_map_robot.translation() - rb.seeds[i].T_map_robot.translation()).norm(), 1e-9);
  }
  // The exhaustive search scores every pose of the discs: (2 * 30 + 1)^2 * pi / 4 translations x 9 yaws each.
  EXPECT_GT(rb.poses_scored, 2u * 2700u * 9u);
  EXPECT_LT(ra.poses_scored * 4, rb.poses_scored);
  // The wrong place scores well below the right one.
  EXPECT_LT(ra.seeds[1].score, 0.7 * ra.seeds[0].score);
}

TEST(ScanMatcher, EveryBranchAndBoundDepthAndWidthFindsTheExhaustiveSearchsBestScore) {
  // Deeper trees (top nodes of coarse_cells^levels cells) and widths whose rows of nodes are not a multiple of
  // four (the bounds are summed four nodes at a time, the rest one by one) prune differently, never the best.
  // The seed is 10.1 m from the scene's x walls, 50.5 cells: their points lie on cell borders, which fall on the
  // same side whatever the margin these parameters give the field (they once did not: width 5 scored 0.96, the
  // exhaustive search 0.99, at the same pose). With the displacement prior (weight > 0) the objective is the scan
  // score less weight x the distance from the seed, and a node's bound less the prior at its translation nearest
  // the seed still bounds it: every depth finds the exhaustive search's best pose of that objective.
  const test::Scene scene;
  const auto cloud = survey(scene);
  const LidarScan scan = test::cast_scan(scene, model(), -3.1, 2.6, 0.7, 0.1 * kDeg);
  const std::vector<ScanMatchSeed> seeds{{pose(-1.9, 3.4, 0.7 - 1.5 * kDeg)}, {pose(6.0, -2.0, 2.0)}};
  for (const double weight : {0.0, 0.005, 0.05, 1.0}) {
    ScanMatchConfig exhaustive;
    exhaustive.levels = 0;
    exhaustive.displacement_weight_per_m = weight;
    const ScanMatchResult rb = ScanMatcher(cloud, exhaustive).match(scan.points, seeds);
    ASSERT_TRUE(rb.attempted);
    for (const auto& [levels, width] : std::vector<std::pair<int, int>>{{1, 3}, {1, 5}, {2, 3}, {2, 4}, {3, 4}}) {
      ScanMatchConfig cfg = exhaustive;
      cfg.levels = levels;
      cfg.coarse_cells = width;
      const ScanMatchResult ra = ScanMatcher(cloud, cfg).match(scan.points, seeds);
      ASSERT_TRUE(ra.attempted);
      for (std::size_t i = 0; i < seeds.size(); ++i) {
        EXPECT_FLOAT_EQ(ra.seeds[i].scan_score, rb.seeds[i].scan_score)
            << "weight " << weight << ", levels " << levels << ", width " << width << ", seed " << i;
        EXPECT_EQ(ra.seeds[i].flipped, rb.seeds[i].flipped);
        EXPECT_LT((ra.seeds[i].T_map_robot.translation() - rb.seeds[i].T_map_robot.translation()).norm(), 1e-9);
      }
      EXPECT_LT(ra.poses_scored, rb.poses_scored) << "levels " << levels << ", width " << width;
    }
    // The true pose (-3.1, 2.6) is 1.4 m from the first seed: no prior or a weak one keeps it, a strong one (1 per
    // m: more at the true pose than any scan score) pulls the answer towards the seed.
    const double off = (rb.seeds[0].T_map_robot.translation() - Eigen::Vector3d(-3.1, 2.6, 0)).head<2>().norm();
    if (weight < 0.1)
      EXPECT_LT(off, 0.2) << weight;
    else
      EXPECT_GT(off, 0.3) << weight;
  }
}

TEST(ScanMatcher, TheSliceIsTheMapPointsWithinTheBandOfTheSeedsHeight) {
  // Lone map points (no floor to drop: too few neighbours) at heights around the seed's, in shuffled order over
  // several tiles: the seed's slice has exactly the cells of those with |z - z_seed| <= band_m.
  ScanMatchConfig cfg;
  const double z_seed = 1.37;
  std::vector<Eigen::Vector3f> cloud;
  std::size_t inside = 0;
  for (int i = 0; i < 400; ++i) {
    const int j = (i * 173) % 400;  // a shuffle of 0..399
    const double dz = -0.6 + 1.2 * j / 399.0;
    // One point per 0.2 m cell, two cells apart: 20 x 20 points over 32 m x 32 m (16 tiles of 8 m).
    const float x = static_cast<float>(-16.0 + 1.6 * (j % 20) + 0.1),
                y = static_cast<float>(-16.0 + 1.6 * (j / 20) + 0.1);
    cloud.emplace_back(x, y, static_cast<float>(z_seed + dz));
    if (std::abs(static_cast<double>(cloud.back().z()) - z_seed) <= cfg.band_m) ++inside;
  }
  ASSERT_GT(inside, 100u);
  ASSERT_LT(inside, 400u);
  const ScanMatcher matcher(cloud, cfg);
  const LidarScan scan = test::cast_scan(test::Scene{}, model(), 0.0, 0.0, 0.0);
  const ScanMatchResult r = matcher.match(scan.points, {{pose(0.05, 0.05, 0.0)}});
  ASSERT_TRUE(r.attempted) << r.reason;
  // The seed's pose carries z = 0: build one at z_seed.
  Eigen::Isometry3d T = pose(0.05, 0.05, 0.0);
  T.translation().z() = z_seed;
  const ScanMatchResult rz = matcher.match(scan.points, {{T}});
  ASSERT_TRUE(rz.attempted) << rz.reason;
  EXPECT_EQ(rz.seeds[0].map_cells, inside);
  EXPECT_EQ(r.seeds[0].map_cells, 0u);  // z = 0 is 0.77 m below the lowest point: nothing in its slice
}

TEST(ScanMatcher, ResolvesTheOppositeHeading) {
  const test::Scene scene;
  const ScanMatcher matcher(survey(scene), ScanMatchConfig{});
  const double x = -1.4, y = 3.3, yaw = 0.9;
  const LidarScan scan = test::cast_scan(scene, model(), x, y, yaw, 0.1 * kDeg);
  const ScanMatchResult r = matcher.match(scan.points, {{pose(x - 0.5, y + 0.5, yaw + kPi + 1.0 * kDeg)}});
  ASSERT_TRUE(r.attempted) << r.reason;
  const SeedMatch& m = r.seeds[0];
  EXPECT_TRUE(m.flipped);
  EXPECT_LT(std::abs(angle_diff(yaw_of(m.T_map_robot), yaw)), 0.6 * kDeg);
  EXPECT_LT((m.T_map_robot.translation() - Eigen::Vector3d(x, y, 0)).norm(), 0.2);
  EXPECT_LT(m.second_heading_score, m.score);
}

// other_headings_weight: a seed whose heading prior is 70 deg off. Without the other headings the true yaw is never
// tried (the match lands elsewhere, scoring low); with them (1 deg apart) the true pose is found, reported as one of
// the other headings, and its score is the weight x scan x map; at a weight too low for it to beat the prior's
// best, the prior's pose wins with its own unweighted score.
TEST(ScanMatcher, SearchesTheOtherHeadingsWithTheirScoreWeighted) {
  const test::Scene scene;
  const std::vector<Eigen::Vector3f> cloud = survey(scene);
  const double x = 4.6, y = -1.2, yaw = -0.7;
  const LidarScan scan = test::cast_scan(scene, model(), x, y, yaw, 0.1 * kDeg);
  const ScanMatchSeed seed{pose(x + 0.6, y - 0.4, yaw + 70.0 * kDeg)};
  const SeedMatch prior_only = ScanMatcher(cloud, ScanMatchConfig{}).match(scan.points, {seed}).seeds.at(0);
  EXPECT_GT(std::abs(angle_diff(yaw_of(prior_only.T_map_robot), yaw)), 60.0 * kDeg);
  EXPECT_FALSE(prior_only.other_heading);
  EXPECT_LT(prior_only.score, 0.5);
  for (const double weight : {1.0, 0.8}) {
    ScanMatchConfig cfg;
    cfg.other_headings_weight = weight;
    const SeedMatch m = ScanMatcher(cloud, cfg).match(scan.points, {seed}).seeds.at(0);
    EXPECT_TRUE(m.other_heading) << weight;
    EXPECT_FALSE(m.flipped);
    EXPECT_LT(std::abs(angle_diff(yaw_of(m.T_map_robot), yaw)), 1.0 * kDeg) << weight;
    EXPECT_LT((m.T_map_robot.translation() - Eigen::Vector3d(x, y, 0)).head<2>().norm(), 0.25) << weight;
    EXPECT_NEAR(m.score, weight * m.scan_score * m.map_score, 1e-12) << weight;
    EXPECT_GT(m.scan_score, 0.8);
  }
  ScanMatchConfig low;
  low.other_headings_weight = 0.5 * prior_only.score / 0.9;  // below what the true pose's scan x map (> 0.9) needs
  const SeedMatch l = ScanMatcher(cloud, low).match(scan.points, {seed}).seeds.at(0);
  EXPECT_FALSE(l.other_heading);
  EXPECT_NEAR(l.score, prior_only.score, 1e-12);
}

TEST(ScanMatcher, MapScoreDropsByTheShareOfRaysAMappedPillarTheScanMissesIntercepts) {
  // The query is taken in the scene as it is; the map has one more pillar, of radius 1 m, 3 m ahead of the query.
  const test::Scene scene;
  test::Scene mapped = scene;
  const double x = -4.0, y = 0.5, yaw = 0.0;
  mapped.pillars.push_back({x + 3.0, y, 1.0});
  const LidarScan scan = test::cast_scan(scene, model(), x, y, yaw, 0.1 * kDeg);
  ScanMatchConfig cfg;
  cfg.search_radius_m = 0.0;  // score the true pose only
  cfg.yaw_window_deg = 0.0;
  cfg.both_headings = false;
  const ScanMatchResult same = ScanMatcher(survey(scene), cfg).match(scan.points, {{pose(x, y, yaw)}});
  const ScanMatchResult extra = ScanMatcher(survey(mapped), cfg).match(scan.points, {{pose(x, y, yaw)}});
  ASSERT_TRUE(same.attempted && extra.attempted);
  const double subtended = 2.0 * std::asin(1.0 / 3.0) / (2.0 * kPi);  // share of the azimuths it hides: 10.8 %
  EXPECT_GT(same.seeds[0].map_score, 0.9);
  EXPECT_NEAR(extra.seeds[0].map_score / same.seeds[0].map_score, 1.0 - subtended, 0.03);
}

TEST(ScanMatcher, WorksForASingleRingScanner) {
  // A planar 180-deg scanner (the Intel data's kind): map and query are one ring at the sensor's height, so the
  // floor filter must keep the map's lines and the whole scan is the slice.
  const test::Scene scene;
  const LidarModel planar = LidarModel::planar(180, 180, 80);
  const std::vector<Eigen::Vector3f> cloud = planar_survey(scene, planar);
  const ScanMatcher matcher(cloud, ScanMatchConfig{});
  const double x = 3.7, y = -1.1, yaw = 2.3;
  const LidarScan scan = test::cast_scan(scene, planar, x, y, yaw, 0.3 * kDeg);
  const ScanMatchResult r = matcher.match(scan.points, {{pose(x - 1.1, y + 0.8, yaw - 1.5 * kDeg)}});
  ASSERT_TRUE(r.attempted) << r.reason;
  EXPECT_GT(r.seeds[0].map_cells, 100u);
  EXPECT_LT((r.seeds[0].T_map_robot.translation() - Eigen::Vector3d(x, y, 0)).norm(), 0.2);
  EXPECT_LT(std::abs(angle_diff(yaw_of(r.seeds[0].T_map_robot), yaw)), 0.6 * kDeg);
}

TEST(ScanMatcher, TheMapScoreRayCastsOnlyTheSensorsFieldOfView) {
  // A 180-deg planar scanner in the closed room (every ray of the map slice hits a wall), its map from both
  // headings. At the true pose, over the front half (fov_deg 180) the scan explains the map; over 360 deg the
  // back half's predicted returns have no query point near them and score 0: the score drops by about the share
  // of the rays in front, 181 of 360 (those within +-90 deg, both ends included).
  const test::Scene scene;
  const LidarModel planar = LidarModel::planar(180, 180, 80);
  const std::vector<Eigen::Vector3f> cloud = planar_survey(scene, planar);
  ScanMatchConfig cfg;
  cfg.search_radius_m = 0.0;  // score the true pose only
  cfg.yaw_window_deg = 0.0;
  cfg.both_headings = false;
  ScanMatchConfig front = cfg;
  front.fov_deg = 180.0;
  const double x = 3.7, y = -1.1, yaw = 2.3;
  const LidarScan scan = test::cast_scan(scene, planar, x, y, yaw);
  const ScanMatchResult all = ScanMatcher(cloud, cfg).match(scan.points, {{pose(x, y, yaw)}});
  const ScanMatchResult half = ScanMatcher(cloud, front).match(scan.points, {{pose(x, y, yaw)}});
  ASSERT_TRUE(all.attempted && half.attempted);
  EXPECT_GT(half.seeds[0].map_score, 0.9);
  EXPECT_NEAR(all.seeds[0].map_score / half.seeds[0].map_score, 181.0 / 360.0, 0.03);
  EXPECT_DOUBLE_EQ(all.seeds[0].scan_score, half.seeds[0].scan_score);  // the scan's side does not change
  front.fov_deg = 0.0;
  EXPECT_THROW(ScanMatcher(cloud, front), UsageError);
}

TEST(ScanMatcher, SaysWhyWhenTheSliceHasTooFewPoints) {
  const test::Scene scene;
  const ScanMatcher matcher(survey(scene), ScanMatchConfig{});
  std::vector<Eigen::Vector3f> high;  // everything above the slice
  for (int i = 0; i < 100; ++i) high.emplace_back(3.0f + 0.1f * i, 0.0f, 2.0f);
  const ScanMatchResult r = matcher.match(high, {{pose(0, 0, 0)}});
  EXPECT_FALSE(r.attempted);
  EXPECT_NE(r.reason.find("too few query points"), std::string::npos) << r.reason;
  EXPECT_TRUE(r.seeds.empty());
}

// The seeds run on several threads (ScanMatchConfig::threads) and give what one thread gives, seed for seed and in
// order (the reference: threads = 1, the sequential search), with the same work counted.
TEST(ScanMatcher, SeveralThreadsGiveTheAnswersOfOne) {
  const test::Scene scene;
  const auto cloud = survey(scene);
  ScanMatchConfig one;
  one.threads = 1;
  one.other_headings_weight = 0.9;
  one.other_headings_step_deg = 2.0;
  const LidarScan scan = test::cast_scan(scene, model(), 2.2, 4.1, -0.8, 0.1 * kDeg);
  std::vector<ScanMatchSeed> seeds;
  for (int i = 0; i < 7; ++i) seeds.push_back({pose(-8.0 + 2.5 * i, i % 2 ? 3.5 : -1.5, -0.8 + 0.7 * i)});
  seeds.push_back({pose(2.0, 4.0, -0.8)});
  const ScanMatchResult ref = ScanMatcher(cloud, one).match(scan.points, seeds);
  ASSERT_TRUE(ref.attempted);
  for (const std::size_t threads : {2u, 3u, 16u}) {
    ScanMatchConfig cfg = one;
    cfg.threads = threads;
    const ScanMatchResult r = ScanMatcher(cloud, cfg).match(scan.points, seeds);
    ASSERT_EQ(r.seeds.size(), ref.seeds.size());
    EXPECT_EQ(r.poses_scored, ref.poses_scored) << threads;
    for (std::size_t i = 0; i < seeds.size(); ++i) {
      EXPECT_EQ(r.seeds[i].score, ref.seeds[i].score) << threads << " threads, seed " << i;
      EXPECT_EQ(r.seeds[i].scan_score, ref.seeds[i].scan_score);
      EXPECT_EQ(r.seeds[i].map_cells, ref.seeds[i].map_cells);
      EXPECT_EQ(r.seeds[i].other_heading, ref.seeds[i].other_heading);
      EXPECT_TRUE(r.seeds[i].T_map_robot.isApprox(ref.seeds[i].T_map_robot, 0.0)) << threads << " threads, seed " << i;
    }
  }
  // Not a trivial comparison: the seeds found different poses with different scores.
  std::set<double> scores;
  for (const auto& m : ref.seeds) scores.insert(m.score);
  EXPECT_GE(scores.size(), 6u);
}

/// Points of a corridor along x, |y| = 1.1 m, whose walls have 1 m doors every `period` m (door k spans
/// [k period, k period + 1)), every 5 cm in x and z (|z| <= 0.3 m), for |x| <= half_length; in the frame of a robot at
/// (x0, 0) heading +x, only the points within `range` when x0 is given (a scan), all of them otherwise (a map).
std::vector<Eigen::Vector3f> door_corridor(double period, double half_length, double x0 = 0.0,
                                           double range = std::numeric_limits<double>::infinity()) {
  std::vector<Eigen::Vector3f> pts;
  for (int i = static_cast<int>(-20.0 * half_length); i <= static_cast<int>(20.0 * half_length); ++i) {
    const double x = 0.05 * i;
    const double phase = x - period * std::floor(x / period);
    if (phase < 1.0 - 1e-9) continue;  // a door
    for (const double y : {-1.1, 1.1})
      for (int k = -6; k <= 6; ++k)
        if (std::hypot(x - x0, y) <= range)
          pts.emplace_back(static_cast<float>(x - x0), static_cast<float>(y), static_cast<float>(0.05 * k));
  }
  return pts;
}

// Doors every 6 m and nothing else: the scan matches one period on as well as at its own pose, and a 7 m search
// around a seed spans both. The displacement prior makes the pose nearer the seed win; the score it reports is the
// raw scan score (the same as the other pose's, which the search without the prior may return instead).
TEST(ScanMatcher, TheDisplacementPriorPicksThePoseNearerTheSeedOfTwoThatMatchAlike) {
  const double period = 6.0;
  const std::vector<Eigen::Vector3f> map = door_corridor(period, 80.0);
  const std::vector<Eigen::Vector3f> scan = door_corridor(period, 80.0, 0.0, 25.0);
  ScanMatchConfig cfg;
  cfg.search_radius_m = 7.0;
  cfg.yaw_window_deg = 0.0;
  cfg.both_headings = false;
  ScanMatchConfig prior = cfg;
  prior.displacement_weight_per_m = 0.01;
  const ScanMatcher plain(map, cfg), with_prior(map, prior);
  // Seeds 2.6 m and 3.4 m from the scan's pose (0, 0): the nearer of 0 and one period on is 0, then 6 m.
  const std::vector<ScanMatchSeed> seeds{{pose(2.6, 0.4, 0.0)}, {pose(3.4, -0.4, 0.0)}, {pose(-2.4, 0.0, 0.0)}};
  const std::vector<double> nearer{0.0, period, 0.0};
  const ScanMatchResult a = plain.match(scan, seeds), b = with_prior.match(scan, seeds);
  ASSERT_TRUE(a.attempted && b.attempted);
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    const Eigen::Vector3d tb = b.seeds[i].T_map_robot.translation(), ta = a.seeds[i].T_map_robot.translation();
    EXPECT_NEAR(tb.x(), nearer[i], 0.11) << "seed " << i;
    EXPECT_NEAR(tb.y(), 0.0, 0.11) << "seed " << i;
    // Without the prior the pose is one of the periodic copies, and it matches as well.
    EXPECT_NEAR(std::remainder(ta.x(), period), 0.0, 0.11) << "seed " << i;
    EXPECT_GT(b.seeds[i].scan_score, 0.95);
    EXPECT_NEAR(b.seeds[i].scan_score, a.seeds[i].scan_score, 0.01) << "seed " << i;
  }
  // A seed without the prior (ScanMatchSeed::displacement_prior false) is searched as with no weight at all.
  std::vector<ScanMatchSeed> off = seeds;
  for (auto& sd : off) sd.displacement_prior = false;
  const ScanMatchResult c = with_prior.match(scan, off);
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    EXPECT_EQ(c.seeds[i].scan_score, a.seeds[i].scan_score) << "seed " << i;
    EXPECT_TRUE(c.seeds[i].T_map_robot.isApprox(a.seeds[i].T_map_robot, 0.0)) << "seed " << i;
  }
}

TEST(ScanMatcher, RejectsAnInvalidConfig) {
  ScanMatchConfig cfg;
  cfg.threads = 0;
  EXPECT_THROW(ScanMatcher({}, cfg), UsageError);
  cfg = ScanMatchConfig{};
  cfg.resolution_m = 0.0;
  EXPECT_THROW(ScanMatcher({}, cfg), UsageError);
  cfg = ScanMatchConfig{};
  cfg.max_range_m = cfg.min_range_m;
  EXPECT_THROW(ScanMatcher({}, cfg), UsageError);
  cfg = ScanMatchConfig{};
  cfg.levels = -1;
  EXPECT_THROW(ScanMatcher({}, cfg), UsageError);
  cfg = ScanMatchConfig{};
  cfg.other_headings_weight = 1.5;
  EXPECT_THROW(ScanMatcher({}, cfg), UsageError);
  cfg = ScanMatchConfig{};
  cfg.other_headings_step_deg = 0.0;
  EXPECT_THROW(ScanMatcher({}, cfg), UsageError);
  cfg = ScanMatchConfig{};
  cfg.displacement_weight_per_m = -0.01;
  EXPECT_THROW(ScanMatcher({}, cfg), UsageError);
  cfg.displacement_weight_per_m = std::numeric_limits<double>::infinity();
  EXPECT_THROW(ScanMatcher({}, cfg), UsageError);
}

}  // namespace
}  // namespace radiomap
