// Radio rasters on plain data against analytic references: the log-distance model, walls, gap areas.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include "common/radio_fixtures.hpp"
#include "common/test_util.hpp"
#include "radiomap/error.hpp"
#include "radiomap/radio/requirements.hpp"

using namespace fixtures;

namespace {
const Mac kAp = 0x024f1a000007ULL;
const Eigen::Vector2d kApPos(10.0, 6.0);

RadioLayerConfig ap_layer(InterpolationMethod m) {
  RadioLayerConfig c;
  c.mode = HeatmapMode::Ap;
  c.ap = format_mac(kAp);
  c.interpolation.method = m;
  return c;
}
}  // namespace

TEST(Geodesic, OpenSpaceMatchesEuclideanWithinThreePercent) {
  const FreeSpaceGrid g = room(20, 20, 0.25);
  const auto d = geodesic_distance(g, {{10.125, 10.125}});
  for (auto [x, y] : {std::pair{18.125, 10.125}, {16.125, 16.125}, {18.125, 14.125}, {2.125, 7.125}, {13.125, 1.125}}) {
    const double truth = std::hypot(x - 10.125, y - 10.125);
    const float got = d[g.geometry.index(g.geometry.col_of(x), g.geometry.row_of(y))];
    EXPECT_GE(got, truth - 1e-4) << x << "," << y;
    EXPECT_LE(got, 1.03 * truth) << x << "," << y;
  }
}

TEST(Geodesic, GoesAroundAWall) {
  FreeSpaceGrid g = room(20, 10, 0.25);
  g.fill_rect(9.8, 0, 10.2, 8.0, CellState::Occupied);  // wall at x = 10 with an opening for y in (8, 10)
  const auto d = geodesic_distance(g, {{5.125, 1.125}});
  const double x = 15.125, y = 1.125;
  // Shortest path: to the wall's top end (10, 8) and down again.
  const double via = std::hypot(10.0 - 5.125, 8.0 - 1.125) + std::hypot(x - 10.0, 8.0 - y);
  const float got = d[g.geometry.index(g.geometry.col_of(x), g.geometry.row_of(y))];
  EXPECT_GT(got, 0.97 * via);
  EXPECT_LT(got, 1.05 * via);
}

// A single AP in an empty room: the interpolated raster matches the log-distance model.
class SingleAp : public ::testing::TestWithParam<InterpolationMethod> {};

TEST_P(SingleAp, RasterMatchesLogDistanceModel) {
  const FreeSpaceGrid g = room(20, 12, 0.25);
  const auto fps = grid_survey(0.5, 0.5, 19.5, 11.5, 1.0, kApPos);
  const auto samples = RadioSamples::from_fingerprints(fps);
  const auto layer = compute_radio_layer(g, samples, ap_layer(GetParam()));
  EXPECT_EQ(layer.cells_interpolated, g.free_count());
  double worst = 0;
  for (auto [x, y] : {std::pair{14.0, 9.0}, {4.0, 3.0}, {16.0, 2.0}, {10.0, 10.0}, {2.0, 9.5}, {13.0, 6.0}}) {
    const double model = log_distance((Eigen::Vector2d(x, y) - kApPos).norm());
    const double got = layer.raster.sample(x, y);
    worst = std::max(worst, std::abs(got - model));
    // 2 dB: both methods smooth the log-distance peak a little (measured worst: IDW 0.5 dB, GP 1.5 dB).
    EXPECT_NEAR(got, model, 2.0) << "at (" << x << ", " << y << ") method " << to_string(GetParam());
  }
  RecordProperty("worst_error_db", std::to_string(worst));
}

INSTANTIATE_TEST_SUITE_P(Methods, SingleAp, ::testing::Values(InterpolationMethod::Idw, InterpolationMethod::Gp),
                         [](const auto& tp) { return to_string(tp.param); });

// A wall: cells behind it are never interpolated from the other side.
class Wall : public ::testing::TestWithParam<InterpolationMethod> {};

TEST_P(Wall, PixelsBehindAWallIgnoreTheOtherSide) {
  FreeSpaceGrid g = room(20, 10, 0.25);
  g.fill_rect(9.8, 0, 10.2, 10, CellState::Occupied);  // closed wall at x = 10
  std::vector<Fingerprint> fps;
  for (double y = 0.5; y < 10; y += 1.0)
    for (double x = 0.5; x < 20; x += 1.0) fps.push_back(fingerprint(x, y, {reading(kAp, x < 10 ? -40 : -90)}));
  const auto samples = RadioSamples::from_fingerprints(fps);
  auto cfg = ap_layer(GetParam());
  const auto layer = compute_radio_layer(g, samples, cfg);
  // Right next to the wall on the right: only -90 samples may contribute. A Euclidean interpolator gives ~-65.
  for (double y : {1.0, 5.0, 9.0}) {
    const double v = layer.raster.sample(10.3, y);
    if (GetParam() == InterpolationMethod::Idw)
      EXPECT_NEAR(v, -90.0, 1e-3) << "y " << y;
    else
      EXPECT_LT(v, -85.0) << "y " << y;  // the GP smooths but never sees the -40 side
    EXPECT_GT(layer.raster.sample(9.6, y), GetParam() == InterpolationMethod::Idw ? -40.01 : -55.0)
        << "left side near the wall, y " << y;
  }
  // Remove the right-side fingerprints: the right side is not interpolated at all (NaN), not filled from the left.
  std::vector<Fingerprint> left;
  for (const auto& f : fps)
    if (f.position_map.x() < 10) left.push_back(f);
  const auto only_left = compute_radio_layer(g, RadioSamples::from_fingerprints(left), cfg);
  for (double x : {10.2, 12.0, 19.0}) EXPECT_TRUE(std::isnan(only_left.raster.sample(x, 5.0))) << x;
  EXPECT_FALSE(std::isnan(only_left.raster.sample(9.6, 5.0)));
}

INSTANTIATE_TEST_SUITE_P(Methods, Wall, ::testing::Values(InterpolationMethod::Idw, InterpolationMethod::Gp),
                         [](const auto& tp) { return to_string(tp.param); });

TEST(Wall, DoorFarAwayKeepsTheFarSideOutOfReach) {
  FreeSpaceGrid g = room(20, 10, 0.25);
  g.fill_rect(9.8, 0, 10.2, 8.5, CellState::Occupied);  // opening at the top
  std::vector<Fingerprint> fps;
  for (double y = 0.5; y < 4; y += 1.0)
    for (double x = 0.5; x < 10; x += 1.0) fps.push_back(fingerprint(x, y, {reading(kAp, -40)}));
  RadioLayerConfig cfg = ap_layer(InterpolationMethod::Idw);
  cfg.interpolation.max_distance_m = 6.0;
  const auto layer = compute_radio_layer(g, RadioSamples::from_fingerprints(fps), cfg);
  // (10.5, 1) is 1 m from (9.5, 1) through the wall but > 14 m around it.
  EXPECT_TRUE(std::isnan(layer.raster.sample(10.5, 1.0)));
  EXPECT_NEAR(layer.raster.sample(9.5, 1.0), -40.0, 1e-3);
}

TEST(Layers, StrongestSecondCountAndCoverage) {
  const FreeSpaceGrid g = room(20, 6, 0.25);
  const Mac a = 1, b = 2;
  std::vector<Fingerprint> fps;
  for (double x = 0.5; x < 20; x += 1.0)
    for (double y = 0.5; y < 6; y += 1.0)
      fps.push_back(fingerprint(x, y, {reading(a, x < 10 ? -50 : -80), reading(b, x < 10 ? -70 : -60)}));
  const auto s = RadioSamples::from_fingerprints(fps);
  RadioLayerConfig c;
  c.interpolation.max_distance_m = 1.2;  // only the nearest samples: values are exact away from x = 10
  c.mode = HeatmapMode::Strongest;
  EXPECT_NEAR(compute_radio_layer(g, s, c).raster.sample(3, 3), -50, 1e-3);
  EXPECT_NEAR(compute_radio_layer(g, s, c).raster.sample(17, 3), -60, 1e-3);
  c.mode = HeatmapMode::Second;
  EXPECT_NEAR(compute_radio_layer(g, s, c).raster.sample(3, 3), -70, 1e-3);
  EXPECT_NEAR(compute_radio_layer(g, s, c).raster.sample(17, 3), -80, 1e-3);
  c.mode = HeatmapMode::Count;
  c.threshold_dbm = -75;
  EXPECT_EQ(compute_radio_layer(g, s, c).raster.sample(3, 3), 2.0f);
  EXPECT_EQ(compute_radio_layer(g, s, c).raster.sample(17, 3), 1.0f);
  c.mode = HeatmapMode::Coverage;
  c.threshold_dbm = -55;
  EXPECT_EQ(compute_radio_layer(g, s, c).raster.sample(3, 3), 1.0f);
  EXPECT_EQ(compute_radio_layer(g, s, c).raster.sample(17, 3), 0.0f);
  // SSID lookup picks the strongest AP of that SSID; an unknown AP is a usage error.
  c.mode = HeatmapMode::Ap;
  c.ap = "net";
  EXPECT_EQ(compute_radio_layer(g, s, c).aps_used.at(0), a);
  c.ap = "nope";
  EXPECT_THROW(compute_radio_layer(g, s, c), radiomap::UsageError);
}

TEST(Gaps, FingerprintFreeRegionHasTheRightArea) {
  const double res = 0.1;
  const FreeSpaceGrid g = room(30, 20, res);
  // Fingerprints on a 0.5 m grid everywhere except the 10 m x 8 m rectangle R = [10, 20] x [6, 14], plus a dense
  // ring just outside R so that the distance from inside R to the nearest fingerprint is the distance to R's edge.
  std::vector<Eigen::Vector2d> pts;
  auto in_r = [](double x, double y) { return x > 10 && x < 20 && y > 6 && y < 14; };
  for (double y = 0.25; y < 20; y += 0.5)
    for (double x = 0.25; x < 30; x += 0.5)
      if (!in_r(x, y)) pts.push_back({x, y});
  for (double t = 9.95; t <= 20.05; t += 0.1) {
    pts.push_back({t, 5.95});
    pts.push_back({t, 14.05});
  }
  for (double t = 5.95; t <= 14.05; t += 0.1) {
    pts.push_back({9.95, t});
    pts.push_back({20.05, t});
  }
  std::vector<Fingerprint> fps;
  for (const auto& p : pts) fps.push_back(fingerprint(p.x(), p.y(), {}));
  GapConfig cfg;
  cfg.max_fingerprint_distance_m = 0.95;  // between cell-centre distances (multiples of 0.1 m): no ties
  cfg.min_rssi_dbm = NAN;
  const auto res_gaps = find_coverage_gaps(g, RadioSamples::from_fingerprints(fps), cfg);
  ASSERT_EQ(res_gaps.gaps.size(), 1u);
  const Gap& gap = res_gaps.gaps[0];
  // R's fingerprint ring lies 0.05 m outside R: the gap is R grown by 0.05 m and eroded by the distance.
  const double expected = (10.1 - 2 * 0.95) * (8.1 - 2 * 0.95);
  EXPECT_NEAR(gap.area_m2, expected, 0.05 * expected);
  EXPECT_NEAR(gap.centroid.x(), 15.0, 0.1);
  EXPECT_NEAR(gap.centroid.y(), 10.0, 0.1);
  EXPECT_NEAR(gap.min.x(), 10.9, 0.15);
  EXPECT_NEAR(gap.max.x(), 19.1, 0.15);
  EXPECT_NEAR(gap.min.y(), 6.9, 0.15);
  EXPECT_NEAR(gap.max.y(), 13.1, 0.15);
}

TEST(Gaps, WeakSignalAndTooFewApsHalves) {
  const FreeSpaceGrid g = room(20, 10, 0.25);
  std::vector<Fingerprint> fps;
  for (double y = 0.25; y < 10; y += 0.5)
    for (double x = 0.25; x < 20; x += 0.5) {
      std::vector<ApReading> r;
      if (x < 10) r.push_back(reading(1, -50));
      fps.push_back(fingerprint(x, y, r));
    }
  GapConfig cfg;
  cfg.max_fingerprint_distance_m = 0;
  cfg.min_rssi_dbm = -75;  // -50 on the left, the floor (-100) on the right: the crossing is at x = 10
  cfg.radio.interpolation.max_distance_m = 2.0;
  const auto weak = find_coverage_gaps(g, RadioSamples::from_fingerprints(fps), cfg);
  ASSERT_EQ(weak.gaps.size(), 1u);
  EXPECT_NEAR(weak.gaps[0].area_m2, 100.0, 5.0);
  EXPECT_NEAR(weak.gaps[0].centroid.x(), 15.0, 0.3);
  cfg.min_rssi_dbm = NAN;
  cfg.min_aps = 1;
  cfg.count_rssi_dbm = -75;
  const auto few = find_coverage_gaps(g, RadioSamples::from_fingerprints(fps), cfg);
  ASSERT_EQ(few.gaps.size(), 1u);
  EXPECT_NEAR(few.gaps[0].area_m2, 100.0, 5.0);
  EXPECT_EQ(few.gaps[0].cells_weak, 0u);
  EXPECT_EQ(few.gaps[0].cells_few_aps, few.gaps[0].cells);
}

TEST(FreeSpace, FromCloudCarvesTheRoomInside) {
  // A 10 m x 6 m room: wall points every 5 cm at sensor height (z = 0.5), floor points (z = -0.4) are ignored.
  std::vector<Eigen::Vector3f> cloud;
  for (double t = 0; t <= 10; t += 0.05) {
    cloud.emplace_back(t, 0, 0.5);
    cloud.emplace_back(t, 6, 0.5);
    cloud.emplace_back(t, 3, -0.4);
  }
  for (double t = 0; t <= 6; t += 0.05) {
    cloud.emplace_back(0, t, 0.5);
    cloud.emplace_back(10, t, 0.5);
  }
  Trajectory traj;
  for (int k = 0; k <= 10; ++k) {
    StampedPose p;
    p.stamp = k;
    p.T_map_robot.translation() = Eigen::Vector3d(2 + 0.6 * k, 3, 0.5);
    traj.push_back(p);
  }
  FreeSpaceConfig cfg;
  cfg.resolution_m = 0.1;
  cfg.occupied_dilation = 0;
  const auto g = free_space_from_cloud(cloud, traj, cfg);
  const double free_area = g.free_count() * 0.01;
  EXPECT_NEAR(free_area, 10.0 * 6.0, 0.05 * 60.0);
  EXPECT_TRUE(g.is_free(g.geometry.col_of(5), g.geometry.row_of(3)));  // floor points do not block
  EXPECT_EQ(g.at(g.geometry.col_of(5), g.geometry.row_of(6.02)), CellState::Occupied);
  EXPECT_FALSE(g.is_free(g.geometry.col_of(5), g.geometry.row_of(7.5)));  // behind the wall: not seen
}

TEST(FreeSpace, FromSurveyIsTheDiscsAroundTheFingerprints) {
  // Two fingerprints 10 m apart and one between them: the free cells are exactly those whose centre lies within
  // the radius of one of them (brute force over every cell), their area about the union of the discs.
  const std::vector<Eigen::Vector3d> pts = {{0, 0, 0}, {10, 0, 0}, {5, 0.5, 0}};
  FreeSpaceConfig cfg;
  cfg.resolution_m = 0.1;
  cfg.survey_radius_m = 2.0;
  const auto g = radio::free_space_from_survey(pts, cfg);
  EXPECT_EQ(g.source, "survey");
  std::size_t expect = 0;
  for (int j = 0; j < g.geometry.height; ++j)
    for (int i = 0; i < g.geometry.width; ++i) {
      bool in = false;
      for (const auto& p : pts)
        in = in || std::hypot(g.geometry.cell_x(i) - p.x(), g.geometry.cell_y(j) - p.y()) <= 2.0;
      EXPECT_EQ(g.at(i, j), in ? CellState::Free : CellState::Unknown) << i << " " << j;
      expect += in ? 1 : 0;
    }
  EXPECT_EQ(g.free_count(), expect);
  EXPECT_NEAR(g.free_count() * 0.01, 3 * M_PI * 4.0, 0.03 * 3 * M_PI * 4.0);  // three disjoint discs
  // The grid spans the discs and the margin.
  EXPECT_LE(g.geometry.origin_x, -2.0 - cfg.margin_m + 1e-9);
  EXPECT_GE(g.geometry.max_x(), 12.0 + cfg.margin_m - 1e-9);
  EXPECT_THROW(radio::free_space_from_survey({}, cfg), UsageError);
  cfg.survey_radius_m = 0;
  EXPECT_THROW(radio::free_space_from_survey(pts, cfg), UsageError);
}

TEST(FreeSpace, FromOctomapTakesTheSensorBand) {
  octomap::OcTree tree(0.2);
  // Free box [0, 8] x [0, 4] at z in [0, 1]; occupied walls at x = 8.1 and x = -0.1; a free cell high up (z = 3)
  // outside the band at x = 12 that must not appear.
  for (double x = 0.1; x < 8; x += 0.2)
    for (double y = 0.1; y < 4; y += 0.2)
      for (double z = 0.1; z < 1; z += 0.2) tree.updateNode(octomap::point3d(x, y, z), false);
  for (double y = 0.1; y < 4; y += 0.2)
    for (double z = 0.1; z < 1; z += 0.2) {
      tree.updateNode(octomap::point3d(8.1, y, z), true);
      tree.updateNode(octomap::point3d(-0.1, y, z), true);
    }
  tree.updateNode(octomap::point3d(12.1, 2.1, 3.1), false);
  const auto dir = temp_dir("octomap");
  const std::string path = dir + "/room.bt";
  ASSERT_TRUE(tree.writeBinary(path));
  Trajectory traj(1);
  traj[0].T_map_robot.translation() = Eigen::Vector3d(4, 2, 0.5);
  FreeSpaceConfig cfg;
  cfg.resolution_m = 0.2;
  const auto g = free_space_from_octomap(path, traj, cfg);
  EXPECT_EQ(g.source, "octomap");
  EXPECT_NEAR(g.free_count() * 0.04, 8.0 * 4.0, 0.05 * 32.0);
  EXPECT_TRUE(g.is_free(g.geometry.col_of(4.0), g.geometry.row_of(2.0)));
  EXPECT_EQ(g.at(g.geometry.col_of(8.1), g.geometry.row_of(2.0)), CellState::Occupied);
  EXPECT_LT(g.geometry.max_x(), 11.0);  // the high free leaf is outside the band
  EXPECT_THROW(free_space_from_octomap(dir + "/missing.bt", traj, cfg), radiomap::InputError);
}

TEST(FreeSpace, GlassReturnsInTheCloudCloseAnOctomapThatSeesThroughIt) {
  // A 12 m x 4 m free box in the OctoMap, cleared right through a glass pane at x = 8 (what ray casting does when
  // most beams pass the pane): the 4 m beyond it look free and connected. The map cloud holds the pane's few
  // returns (every 0.3 m, in the sensor band) and one floor point below the band that must not count.
  octomap::OcTree tree(0.2);
  for (double x = 0.1; x < 12; x += 0.2)
    for (double y = 0.1; y < 4; y += 0.2)
      for (double z = 0.1; z < 1; z += 0.2) tree.updateNode(octomap::point3d(x, y, z), false);
  const auto dir = temp_dir("glass");
  const std::string path = dir + "/glass.bt";
  ASSERT_TRUE(tree.writeBinary(path));
  std::vector<Eigen::Vector3f> cloud;
  for (double y = 0.05; y < 4; y += 0.3) cloud.emplace_back(8.05f, static_cast<float>(y), 0.6f);
  cloud.emplace_back(4.05f, 2.05f, 0.0f);  // floor: 0.5 m below the sensor, outside the band
  Trajectory traj;
  for (int k = 0; k <= 6; ++k) {
    StampedPose p;
    p.stamp = k;
    p.T_map_robot.translation() = Eigen::Vector3d(1 + k, 2, 0.5);  // x in [1, 7]: never beyond the pane
    traj.push_back(p);
  }
  FreeSpaceConfig cfg;
  cfg.resolution_m = 0.1;
  cfg.cloud_obstacle_dilation = 1;  // closes the 0.3 m spacing of the returns (a 0.1 m grid)
  FreeSpaceGrid g = free_space_from_octomap(path, traj, cfg);
  const auto& G = g.geometry;
  ASSERT_TRUE(g.is_free(G.col_of(10.0), G.row_of(2.0)));  // the OctoMap alone sees through the pane
  const std::size_t free_before = g.free_count();

  const std::size_t walled = add_cloud_obstacles(g, cloud, traj, cfg);
  EXPECT_EQ(g.at(G.col_of(8.05), G.row_of(2.0)), CellState::Occupied);
  EXPECT_TRUE(g.is_free(G.col_of(4.05), G.row_of(2.05)));  // the floor point did not make a wall
  // The pane's column of cells, 3 cells wide after one dilation step, over the 4 m: 3 x 40 cells.
  EXPECT_NEAR(static_cast<double>(walled), 3.0 * 40.0, 6.0);
  EXPECT_EQ(g.cloud_obstacle_cells, walled);

  const std::size_t dropped = keep_reachable_free_space(g, traj);
  // Beyond the walled cells (x < 8.2): x in [8.2, 12] x [0, 4] = 38 x 40 cells of 0.1 m; this side stays.
  EXPECT_NEAR(static_cast<double>(dropped), 38.0 * 40.0, 0.02 * 38.0 * 40.0);
  EXPECT_EQ(g.unreachable_cells, dropped);
  EXPECT_EQ(g.free_count() + walled + dropped, free_before);
  EXPECT_FALSE(g.is_free(G.col_of(10.0), G.row_of(2.0)));
  EXPECT_EQ(g.at(G.col_of(10.0), G.row_of(2.0)), CellState::Unknown);
  EXPECT_TRUE(g.is_free(G.col_of(7.5), G.row_of(3.5)));
}

TEST(FreeSpace, ReachabilityIsFourConnected) {
  // Two free rooms joined only through a diagonal step between wall cells: not walkable, so not reached.
  FreeSpaceGrid g = room(10, 4, 0.5);  // free cells i = 1..20, j = 1..8 (walls around)
  const auto& G = g.geometry;
  for (int j = 0; j < G.height; ++j) g.cells[G.index(11, j)] = CellState::Occupied;  // wall column i = 11
  g.cells[G.index(11, 4)] = CellState::Free;  // a hole in it whose 4-neighbours are all walls:
  g.cells[G.index(10, 4)] = CellState::Occupied;
  g.cells[G.index(12, 4)] = CellState::Occupied;  // (10, 3) -> (11, 4) -> (12, 5) is a diagonal-only path
  Trajectory traj(1);
  traj[0].T_map_robot.translation() = Eigen::Vector3d(2.25, 2.25, 0.5);  // cell (5, 5), left room
  ASSERT_EQ(g.free_count(), 79u + 1u + 71u);                             // left room, the hole, right room (i = 12..20)
  EXPECT_EQ(keep_reachable_free_space(g, traj), 71u + 1u);
  EXPECT_EQ(g.free_count(), 79u);
  EXPECT_FALSE(g.is_free(15, 2));
  EXPECT_FALSE(g.is_free(11, 4));
  EXPECT_TRUE(g.is_free(1, 1));
  EXPECT_TRUE(g.is_free(10, 8));
  EXPECT_THROW(keep_reachable_free_space(g, Trajectory{}), radiomap::UsageError);
}

// The issue's lobby: a place nobody surveyed is "not measured", not "weak". Fingerprints (at cell centres, every
// 0.5 m) at -45 dBm for x < 7 m, none for 7 < x < 13 m, at -90 dBm for x > 13 m; reach 2 m. Analytic: covered up
// to 6.625 + 2 = 8.625 m; not measured from there to 13.125 - 2 = 11.125 m (25 m^2); measured weak from 11.125 to
// 20 m (88.75 m^2); one gap. Tolerance: one column of 0.25 m cells (2.5 m^2) at each reach limit.
TEST(Gaps, NotMeasuredIsToldApartFromMeasuredWeak) {
  const FreeSpaceGrid g = room(20, 10, 0.25);
  std::vector<Fingerprint> fps;
  for (double y = 0.125; y < 10; y += 0.5)
    for (double x = 0.125; x < 20; x += 0.5) {
      if (x > 7 && x < 13) continue;
      fps.push_back(fingerprint(x, y, {reading(1, x < 7 ? -45 : -90)}));
    }
  GapConfig cfg;
  cfg.max_fingerprint_distance_m = 0;
  cfg.min_rssi_dbm = -75;
  cfg.radio.interpolation.max_distance_m = 2.0;
  const auto r = find_coverage_gaps(g, RadioSamples::from_fingerprints(fps), cfg);
  ASSERT_EQ(r.gaps.size(), 1u);
  const Gap& gap = r.gaps[0];
  EXPECT_NEAR(gap.area_not_measured_m2, 25.0, 2.6);
  EXPECT_NEAR(gap.area_measured_weak_m2, 88.75, 2.6);
  EXPECT_EQ(gap.area_measured_few_aps_m2, 0.0);
  EXPECT_NEAR(gap.area_not_measured_m2 + gap.area_measured_weak_m2, gap.area_m2, 1e-9);
  EXPECT_EQ(gap.main_reason(), "measured weak");
  EXPECT_NEAR(r.not_measured_area_m2, gap.area_not_measured_m2, 1e-9);
  // Per cell: the middle of the unsurveyed band is "not measured" (1), the far right "measured weak" (2), the left
  // covered (0).
  EXPECT_EQ(r.reason[g.geometry.index(g.geometry.col_of(10.0), g.geometry.row_of(5.0))], 1);
  EXPECT_EQ(r.reason[g.geometry.index(g.geometry.col_of(17.0), g.geometry.row_of(5.0))], 2);
  EXPECT_EQ(r.reason[g.geometry.index(g.geometry.col_of(3.0), g.geometry.row_of(5.0))], 0);
  // With no fingerprint at all on the right, the whole right part is not measured: nothing there is "weak".
  std::vector<Fingerprint> left;
  for (const auto& f : fps)
    if (f.position_map.x() < 7) left.push_back(f);
  const auto lobby = find_coverage_gaps(g, RadioSamples::from_fingerprints(left), cfg);
  ASSERT_EQ(lobby.gaps.size(), 1u);
  EXPECT_EQ(lobby.gaps[0].main_reason(), "not measured");
  EXPECT_EQ(lobby.gaps[0].cells_measured_weak, 0u);
  EXPECT_NEAR(lobby.gaps[0].area_m2, (20.0 - 8.625) * 10.0, 2.6);
}

// The co-channel layer against a brute-force count from each AP's own interpolated raster: per cell, the strongest
// 2.4 GHz AP at or above the threshold, then the others at or above it on channels within 4 of its own.
TEST(Layers, CoChannelCountsTheApsOnOverlappingChannelsOfTheStrongest) {
  const FreeSpaceGrid g = room(30, 6, 0.25);
  // Five APs along the room: channels 1, 3 (overlaps 1), 6 (overlaps 3, not 1), 11, and 40 (5 GHz: never counted).
  const std::vector<std::pair<Mac, int>> aps = {{1, 1}, {2, 3}, {3, 6}, {4, 11}, {5, 40}};
  const std::vector<double> ap_x = {3, 9, 15, 21, 27};
  std::vector<Fingerprint> fps;
  for (double x = 0.5; x < 30; x += 1.0)
    for (double y = 0.5; y < 6; y += 1.0) {
      std::vector<ApReading> rs;
      for (std::size_t k = 0; k < aps.size(); ++k) {
        ApReading r = reading(aps[k].first, static_cast<int>(std::lround(log_distance(std::abs(x - ap_x[k]) + 1.0))));
        r.channel = aps[k].second;
        rs.push_back(r);
      }
      fps.push_back(fingerprint(x, y, rs));
    }
  const auto s = RadioSamples::from_fingerprints(fps);
  ASSERT_EQ(s.channels, (std::vector<int>{1, 3, 6, 11, 40}));
  RadioLayerConfig c;
  c.mode = HeatmapMode::CoChannel;
  c.threshold_dbm = -70;
  const RadioLayerResult layer = compute_radio_layer(g, s, c);
  EXPECT_EQ(layer.quantity, "cochannel_aps");
  EXPECT_EQ(layer.aps_used.size(), 4u);  // the 5 GHz AP is not a 2.4 GHz competitor
  const RadioInterpolator interp(g, s, c.interpolation);
  std::vector<Raster> per_ap;
  for (std::size_t a = 0; a < s.macs.size(); ++a) per_ap.push_back(interp.interpolate_ap(a));
  std::size_t checked = 0, nonzero = 0;
  for (std::size_t cell = 0; cell < g.geometry.size(); ++cell) {
    if (!interp.reached()[cell]) {
      EXPECT_TRUE(std::isnan(layer.raster.values[cell]));
      continue;
    }
    int serving = -1;
    for (std::size_t a = 0; a < 4; ++a)
      if (per_ap[a].values[cell] >= -70 && (serving < 0 || per_ap[a].values[cell] > per_ap[serving].values[cell]))
        serving = static_cast<int>(a);
    int expected = 0;
    if (serving >= 0)
      for (std::size_t a = 0; a < 4; ++a)
        if (static_cast<int>(a) != serving && per_ap[a].values[cell] >= -70 &&
            std::abs(aps[a].second - aps[serving].second) <= 4)
          ++expected;
    EXPECT_EQ(layer.raster.values[cell], static_cast<float>(expected)) << "cell " << cell;
    ++checked;
    nonzero += expected > 0;
  }
  EXPECT_GT(checked, 1000u);
  EXPECT_GT(nonzero, 50u);  // the test exercises overlaps, not only clean channels
  EXPECT_TRUE(channels_overlap_24ghz(1, 5));
  EXPECT_FALSE(channels_overlap_24ghz(1, 6));
  EXPECT_FALSE(channels_overlap_24ghz(6, 40));
}

// A 20 x 6 m room: the left half hears AP a at -50 and AP b at -70, the right half a at -80 and b at -60 (the
// Layers test's survey). Against the profile "strongest >= -65, second >= -75": the left half passes, the right half
// fails as one area on the second AP only; the passing share is the left half's.
TEST(Requirements, TheFailingHalfIsOneAreaOfTheRightSizeAndCause) {
  const FreeSpaceGrid g = room(20, 6, 0.25);
  std::vector<Fingerprint> fps;
  for (double x = 0.5; x < 20; x += 1.0)
    for (double y = 0.5; y < 6; y += 1.0)
      fps.push_back(fingerprint(x, y, {reading(1, x < 10 ? -50 : -80), reading(2, x < 10 ? -70 : -60)}));
  const auto s = RadioSamples::from_fingerprints(fps);
  InterpolationConfig ic;
  ic.max_distance_m = 1.2;  // only the nearest samples: the halves' values are exact
  RequirementsProfile p;
  p.min_rssi_dbm = -65;
  p.min_second_rssi_dbm = -75;
  p.min_area_share = 0.4;
  const RequirementsResult r = check_requirements(g, s, p, ic);
  const double free_m2 = static_cast<double>(g.free_count()) * 0.0625;
  EXPECT_NEAR(r.measured_m2 + r.not_measured_m2, free_m2, 1e-9);
  ASSERT_EQ(r.failing.size(), 1u);
  const RequirementArea& a = r.failing[0];
  // The right half of the measured space, to within the strip between the last left and the first right fingerprint
  // (x 9.5 .. 10.5: 1 m x 6 m), where the interpolation blends the two halves.
  EXPECT_NEAR(a.area_m2, r.measured_m2 / 2, 6.0);
  EXPECT_NEAR(a.centroid.x(), 15.0, 0.3);
  EXPECT_NEAR(a.centroid.y(), 3.0, 0.3);
  EXPECT_NEAR(a.no_second_m2, a.area_m2, 1e-9);  // the strongest is -60 there: only the second AP misses
  EXPECT_EQ(a.weak_m2, 0.0);
  EXPECT_NEAR(r.passing_m2, r.measured_m2 - a.area_m2, 1e-9);
  EXPECT_TRUE(r.passed);  // ~50 % >= 40 %
  p.min_area_share = 0.6;
  EXPECT_FALSE(check_requirements(g, s, p, ic).passed);
  // Two APs at -75 or better: the left half has -50/-70, the right -80/-60: only the left passes.
  RequirementsProfile q;
  q.min_aps = 2;
  q.aps_rssi_dbm = -75;
  const RequirementsResult rq = check_requirements(g, s, q, ic);
  ASSERT_EQ(rq.failing.size(), 1u);
  EXPECT_NEAR(rq.failing[0].few_aps_m2, rq.failing[0].area_m2, 1e-9);
  EXPECT_NEAR(rq.failing[0].centroid.x(), 15.0, 0.3);
}

TEST(Requirements, TheProfileFileIsValidatedFieldByField) {
  const RequirementsProfile p =
      parse_requirements(R"({"name": "voice", "min_rssi_dbm": -67, "min_aps": 2, "min_area_share": 0.9})", "v.json");
  EXPECT_EQ(p.name, "voice");
  EXPECT_EQ(p.min_rssi_dbm, -67);
  EXPECT_EQ(p.min_aps, 2);
  EXPECT_TRUE(std::isnan(p.min_second_rssi_dbm));
  const auto err = [](const std::string& text) {
    return test_util::input_error_of([&] { parse_requirements(text, "r.json"); });
  };
  EXPECT_NE(err(R"({"min_rssi_dbn": -67})").find("r.json: field 'min_rssi_dbn': unknown key"), std::string::npos)
      << err(R"({"min_rssi_dbn": -67})");
  EXPECT_NE(err(R"({"min_rssi_dbm": 5})").find("min_rssi_dbm"), std::string::npos);
  EXPECT_NE(err(R"({"min_rssi_dbm": 1e400})").find("r.json"), std::string::npos);
  EXPECT_NE(err(R"({"name": "x"})").find("no criterion"), std::string::npos);
  EXPECT_NE(err("[1]").find("expected a JSON object"), std::string::npos);
}

// ---- the interpolator against brute force ---------------------------------------------------------------------

namespace {

// A 30 m x 14 m hall with random wall pieces (a fixed seed), 0.2 m cells.
FreeSpaceGrid walled_hall(unsigned seed) {
  FreeSpaceGrid g = room(30, 14, 0.2);
  std::uint32_t x = seed;
  auto next = [&x] {  // xorshift32: the same walls on every platform
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    return x;
  };
  for (int k = 0; k < 18; ++k) {
    const double cx = 1.0 + (next() % 2800) / 100.0, cy = 1.0 + (next() % 1200) / 100.0;
    const double len = 1.0 + (next() % 500) / 100.0;
    if (next() % 2)
      g.fill_rect(cx, cy, cx + len, cy + 0.3, CellState::Occupied);
    else
      g.fill_rect(cx, cy, cx + 0.3, cy + len, CellState::Occupied);
  }
  return g;
}

// Fingerprints at random places (some inside walls: they snap, or are dropped), hearing 5 APs at random, with
// random RSSI.
std::vector<Fingerprint> random_survey(unsigned seed, int n) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(-0.5, 30.5), uy(-0.5, 14.5);
  std::uniform_int_distribution<int> rssi(-95, -35), heard(0, 2);
  std::vector<Fingerprint> out;
  for (int k = 0; k < n; ++k) {
    std::vector<ApReading> rs;
    for (Mac a = 1; a <= 5; ++a)
      if (heard(rng) > 0) rs.push_back(reading(0x024f1a000000ULL + a, rssi(rng)));
    const double x = ux(rng), y = uy(rng);
    out.push_back(fingerprint(x, y, rs));
  }
  return out;
}

}  // namespace

// The interpolator's windowed Dijkstra, reached-cell numbering and precomputed weights give what the definitions
// give computed the slow way: one full-grid geodesic_distance() per fingerprint, then the IDW / GP formulas of
// InterpolationConfig in double, cell by cell.
TEST(Interpolator, MatchesTheFormulasComputedByBruteForce) {
  for (const unsigned seed : {1u, 2u, 3u}) {
    const FreeSpaceGrid g = walled_hall(seed);
    const auto samples = RadioSamples::from_fingerprints(random_survey(seed, 60));
    for (const auto method : {InterpolationMethod::Idw, InterpolationMethod::Gp}) {
      InterpolationConfig cfg;
      cfg.method = method;
      cfg.max_distance_m = 4.0;
      // brute force: distances from every fingerprint that snaps onto the free space
      std::vector<std::vector<float>> d;
      std::vector<std::size_t> used;
      for (std::size_t s = 0; s < samples.positions.size(); ++s) {
        auto ds = geodesic_distance(g, {samples.positions[s]}, cfg.max_distance_m, cfg.snap_m);
        if (std::none_of(ds.begin(), ds.end(), [](float v) { return std::isfinite(v); })) continue;
        d.push_back(std::move(ds));
        used.push_back(s);
      }
      const RadioInterpolator interp(g, samples, cfg, 3);
      ASSERT_EQ(interp.result().samples_used, used.size());
      // GP weights: alpha = (K + sn^2 I)^-1 (s - mu) per AP, K from the symmetrised fingerprint distances
      const double l2 = 2 * cfg.gp_length_scale_m * cfg.gp_length_scale_m, sf2 = 400.0, c = cfg.max_distance_m;
      auto k = [&](double x) {
        if (!(x < c)) return 0.0;
        const double r = x / c, t = 1 - r;
        return sf2 * std::exp(-x * x / l2) * t * t * t * t * (4 * r + 1);
      };
      const std::size_t n = used.size();
      Eigen::MatrixXd K(n, n);
      // the snapped cell of each used fingerprint: where its own distance field is smallest
      std::vector<std::size_t> seed_cell(n);
      for (std::size_t a = 0; a < n; ++a)
        seed_cell[a] = static_cast<std::size_t>(std::min_element(d[a].begin(), d[a].end()) - d[a].begin());
      for (std::size_t a = 0; a < n; ++a)
        for (std::size_t b = 0; b < n; ++b) {
          const double dab = d[a][seed_cell[b]], dba = d[b][seed_cell[a]];
          const double x = std::isfinite(dab) && std::isfinite(dba) ? 0.5 * (dab + dba) : std::min(dab, dba);
          K(a, b) = k(x) + (a == b ? cfg.gp_noise_sigma_db * cfg.gp_noise_sigma_db : 0.0);
        }
      const Eigen::LLT<Eigen::MatrixXd> llt(K);
      ASSERT_EQ(llt.info(), Eigen::Success);
      for (std::size_t ap = 0; ap < samples.macs.size(); ++ap) {
        const Raster got = interp.interpolate_ap(ap);
        Eigen::VectorXd y = Eigen::VectorXd::Zero(n);
        for (std::size_t a = 0; a < n; ++a) {
          const float v = samples.rssi[ap][used[a]];
          if (!std::isnan(v)) y(a) = v - cfg.missing_rssi_dbm;
        }
        const Eigen::VectorXd alpha = llt.solve(y);
        std::size_t reached = 0;
        for (std::size_t cell = 0; cell < g.geometry.size(); ++cell) {
          double num = 0, den = 0, gp = 0;
          bool any = false;
          for (std::size_t a = 0; a < n; ++a) {
            if (!std::isfinite(d[a][cell])) continue;
            any = true;
            const double w = 1.0 / std::pow(std::max<double>(d[a][cell], cfg.idw_min_distance_m), cfg.idw_power);
            const float v = samples.rssi[ap][used[a]];
            den += w;
            if (!std::isnan(v)) num += w * (v - cfg.missing_rssi_dbm);
            gp += k(d[a][cell]) * alpha(a);
          }
          ASSERT_EQ(any, interp.reached()[cell] == 1) << "cell " << cell;
          if (!any) {
            EXPECT_TRUE(std::isnan(got.values[cell]));
            continue;
          }
          ++reached;
          const double want = cfg.missing_rssi_dbm + (method == InterpolationMethod::Idw ? num / den : gp);
          // float sums: IDW of terms up to 60 dB, GP of terms up to ~3000 dB that cancel
          ASSERT_NEAR(got.values[cell], want, method == InterpolationMethod::Idw ? 1e-3 : 1e-2)
              << "seed " << seed << " " << to_string(method) << " AP " << ap << " cell " << cell;
        }
        EXPECT_EQ(reached, interp.reached_count());
        EXPECT_GT(reached, g.free_count() / 4);
      }
    }
  }
}

// The result does not depend on the number of threads, bit for bit (each fingerprint's reach is computed alone and
// the sums are taken in fingerprint order).
TEST(Interpolator, TheSameBitsOnOneOrManyThreads) {
  const FreeSpaceGrid g = walled_hall(7);
  const auto samples = RadioSamples::from_fingerprints(random_survey(7, 80));
  for (const auto method : {InterpolationMethod::Idw, InterpolationMethod::Gp}) {
    InterpolationConfig cfg;
    cfg.method = method;
    const RadioInterpolator one(g, samples, cfg, 1), four(g, samples, cfg, 4);
    ASSERT_EQ(one.reached_cells(), four.reached_cells());
    for (std::size_t ap = 0; ap < samples.macs.size(); ++ap) {
      const Raster a = one.interpolate_ap(ap), b = four.interpolate_ap(ap);
      ASSERT_EQ(0, std::memcmp(a.values.data(), b.values.data(), a.values.size() * sizeof(float))) << ap;
    }
  }
}

// ---- the free-space grid as bytes (the store's cache) ---------------------------------------------------------

TEST(FreeSpace, EncodedGridReadsBackCellForCellAndDamageIsAnError) {
  FreeSpaceGrid g = walled_hall(5);
  g.source = "octomap+map_cloud";
  g.cloud_obstacle_cells = 123;
  g.unreachable_cells = 4567;
  g.fill_rect(3, 3, 5, 5, CellState::Unknown);
  const std::string bytes = encode_free_space(g);
  EXPECT_LT(bytes.size(), g.cells.size());  // run-length encoded
  const FreeSpaceGrid back = decode_free_space(bytes, "grid.bin");
  EXPECT_EQ(back.geometry.origin_x, g.geometry.origin_x);
  EXPECT_EQ(back.geometry.origin_y, g.geometry.origin_y);
  EXPECT_EQ(back.geometry.resolution, g.geometry.resolution);
  EXPECT_EQ(back.geometry.width, g.geometry.width);
  EXPECT_EQ(back.geometry.height, g.geometry.height);
  EXPECT_EQ(back.cells, g.cells);
  EXPECT_EQ(back.source, g.source);
  EXPECT_EQ(back.cloud_obstacle_cells, 123u);
  EXPECT_EQ(back.unreachable_cells, 4567u);
  EXPECT_EQ(encode_free_space(back), bytes);
  // truncated anywhere, a byte more, a bad state, a wrong magic: InputError naming the file
  for (const std::size_t cut : {std::size_t{0}, std::size_t{5}, std::size_t{40}, bytes.size() - 1}) {
    EXPECT_THROW(decode_free_space(bytes.substr(0, cut), "grid.bin"), InputError) << cut;
  }
  EXPECT_THROW(decode_free_space(bytes + "x", "grid.bin"), InputError);
  std::string bad = bytes;
  bad[0] = 'X';
  try {
    decode_free_space(bad, "grid.bin");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("grid.bin"), std::string::npos) << e.what();
  }
  bad = bytes;
  bad[bytes.size() - 5] = 7;  // the last run's state
  EXPECT_THROW(decode_free_space(bad, "grid.bin"), InputError);
}
