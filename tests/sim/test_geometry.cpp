// Ray casting and LiDAR sweeps against analytic references and a brute-force caster; wall construction of the
// union of spaces against hand-computed boundaries.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "radiomap/angles.hpp"
#include "radiomap/sim/geometry.hpp"
#include "radiomap/sim/random.hpp"
#include "sim_test_util.hpp"

using namespace radiomap;
using namespace radiomap::sim;
using radiomap::sim::test::no_noise;

namespace {
constexpr double kDeg = kPi / 180.0;

SiteGeometry box_room(double half, double floor_z, double ceiling_z) {
  SiteGeometry g;
  g.materials = default_materials();
  g.floor_z_m = floor_z;
  g.ceiling_z_m = ceiling_z;
  const Eigen::Vector2d c[4] = {{-half, -half}, {half, -half}, {half, half}, {-half, half}};
  for (int i = 0; i < 4; ++i) g.walls.push_back({c[i], c[(i + 1) % 4], 0, -1});
  return g;
}

double seg_length(const Wall& w) { return (w.b - w.a).norm(); }
}  // namespace

TEST(LidarSweep, RingCountAndElevationsPerModel) {
  const RayCaster caster(box_room(15.0, 0.0, 6.0));
  for (const LidarModel& model : {LidarModel::vlp16_hires(), LidarModel::os1_32()}) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(0.3, -0.2, 2.0);
    const LidarScan scan = caster.sweep(T, model, no_noise(), 7);
    ASSERT_EQ(scan.points.size(), scan.ring.size());
    ASSERT_EQ(scan.points.size(), scan.intensity.size());
    // A closed room with floor and ceiling: every beam returns.
    EXPECT_EQ(scan.points.size(), static_cast<std::size_t>(model.rings) * model.azimuth_bins) << model.name;
    std::set<int> rings;
    for (std::size_t i = 0; i < scan.points.size(); ++i) {
      const Eigen::Vector3f& p = scan.points[i];
      const double el = std::atan2(p.z(), std::hypot(p.x(), p.y())) / kDeg;
      ASSERT_NEAR(el, model.ring_elevation_deg(scan.ring[i]), 1e-3) << model.name << " point " << i;
      rings.insert(scan.ring[i]);
    }
    EXPECT_EQ(static_cast<int>(rings.size()), model.rings) << model.name;
    EXPECT_NEAR(model.elevation_max_deg - model.elevation_min_deg, model.name == "os1-32" ? 45.0 : 20.0, 1e-12);
  }
}

TEST(LidarSweep, RangesMatchAKnownWallDistance) {
  // One long wall at x = d, floor and ceiling far away: the beams near azimuth 0 hit it at d / (cos el cos az).
  const double d = 12.0;
  SiteGeometry g;
  g.materials = default_materials();
  g.floor_z_m = -200.0;
  g.ceiling_z_m = 200.0;
  g.walls.push_back({{d, -100.0}, {d, 100.0}, 0, -1});
  const RayCaster caster(g);
  const LidarModel model = LidarModel::vlp16_hires();
  LidarNoiseConfig noise = no_noise();
  noise.range_sigma_m = 0.02;
  const LidarScan scan = caster.sweep(Eigen::Isometry3d::Identity(), model, noise, 11);
  double sum = 0, sum2 = 0;
  int n = 0;
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const Eigen::Vector3d p = scan.points[i].cast<double>();
    const double az = std::atan2(p.y(), p.x());
    if (std::abs(az) > 30 * kDeg) continue;
    const double el = model.ring_elevation_deg(scan.ring[i]) * kDeg;
    const double expected = d / (std::cos(el) * std::cos(az));
    const double err = p.norm() - expected;
    ASSERT_LT(std::abs(err), 6 * noise.range_sigma_m) << "point " << i;
    sum += err;
    sum2 += err * err;
    ++n;
  }
  ASSERT_GT(n, 1000);
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_LT(std::abs(mean), 4 * noise.range_sigma_m / std::sqrt(n));
  EXPECT_NEAR(sd, noise.range_sigma_m, 0.1 * noise.range_sigma_m);
  // The horizontal-most ring at azimuth 0 (column 0).
  bool found = false;
  for (std::size_t i = 0; i < scan.points.size(); ++i)
    if (scan.points[i].y() == 0.0f && scan.points[i].x() > 0 &&
        std::abs(model.ring_elevation_deg(scan.ring[i])) < 1.0) {
      EXPECT_NEAR(scan.points[i].cast<double>().norm(), d / std::cos(model.ring_elevation_deg(scan.ring[i]) * kDeg),
                  6 * noise.range_sigma_m);
      found = true;
    }
  EXPECT_TRUE(found);
}

TEST(LidarSweep, MaxRangeAndFloorHits) {
  // No walls: only the floor returns, at h / sin(-el) for the downward rings, within max range.
  SiteGeometry g;
  g.materials = default_materials();
  g.floor_z_m = 0.0;
  g.ceiling_z_m = 1000.0;
  const RayCaster caster(g);
  const LidarModel model = LidarModel::os1_32();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation().z() = 1.8;
  const LidarScan scan = caster.sweep(T, model, no_noise(), 3);
  std::set<int> rings;
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const double el = model.ring_elevation_deg(scan.ring[i]) * kDeg;
    ASSERT_LT(el, 0.0);
    const double expected = 1.8 / std::sin(-el);
    if (expected > model.max_range_m) ADD_FAILURE() << "return beyond max range";
    EXPECT_NEAR(scan.points[i].cast<double>().norm(), expected, 1e-3 * expected);
    rings.insert(scan.ring[i]);
  }
  // Downward rings with h / sin(-el) <= 120 m: elevation below -asin(1.8 / 120) = -0.86 deg.
  int expect_rings = 0;
  for (int r = 0; r < model.rings; ++r)
    if (model.ring_elevation_deg(r) < -std::asin(1.8 / model.max_range_m) / kDeg) ++expect_rings;
  EXPECT_EQ(static_cast<int>(rings.size()), expect_rings);
}

TEST(LidarSweep, GlassReturnsDropsOrPassesWithItsProbabilities) {
  SiteGeometry g;
  g.materials = default_materials();
  g.floor_z_m = -500;
  g.ceiling_z_m = 500;
  const int glass = 3;
  ASSERT_TRUE(g.materials[glass].glass);
  g.walls.push_back({{5.0, -50.0}, {5.0, 50.0}, glass, -1});
  g.walls.push_back({{10.0, -50.0}, {10.0, 50.0}, 0, -1});
  const RayCaster caster(g);
  LidarModel model = LidarModel::vlp16_hires();
  const LidarScan scan = caster.sweep(Eigen::Isometry3d::Identity(), model, no_noise(), 5);
  // Beams within +-45 deg of +x: each crosses the pane first.
  int beams = 0;
  for (int c = 0; c < model.azimuth_bins; ++c) {
    double az = 360.0 * c / model.azimuth_bins;
    if (az >= 180) az -= 360;
    if (std::abs(az) < 45.0) beams += model.rings;
  }
  int at_glass = 0, at_wall = 0;
  for (const auto& p : scan.points) {
    if (p.x() <= 0 || std::abs(std::atan2(p.y(), p.x())) >= 45 * kDeg) continue;
    if (std::abs(p.x() - 5.0) < 1e-3) ++at_glass;
    if (std::abs(p.x() - 10.0) < 1e-3) ++at_wall;
  }
  const Material& m = g.materials[glass];
  const double p_ret = m.glass_return_p, p_pass = 1 - m.glass_return_p - m.glass_dropout_p;
  EXPECT_NEAR(at_glass / double(beams), p_ret, 4 * std::sqrt(p_ret * (1 - p_ret) / beams));
  EXPECT_NEAR(at_wall / double(beams), p_pass, 4 * std::sqrt(p_pass * (1 - p_pass) / beams));
}

TEST(RayCaster, NearestHitEqualsBruteForce) {
  Rng rng(42);
  SiteGeometry g;
  g.materials = default_materials();
  g.floor_z_m = 0;
  g.ceiling_z_m = 4;
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector2d a(rng.uniform(-40, 40), rng.uniform(-40, 40));
    const double ang = rng.uniform(0, 6.283185307179586), len = rng.uniform(0.2, 8);
    g.walls.push_back({a, a + len * Eigen::Vector2d(std::cos(ang), std::sin(ang)), 0, -1});
  }
  for (double cell : {0.5, 1.0, 3.0}) {
    const RayCaster caster(g, RayCaster::Config{cell});
    for (int k = 0; k < 3000; ++k) {
      const Eigen::Vector3d o(rng.uniform(-45, 45), rng.uniform(-45, 45), rng.uniform(0.2, 3.8));
      const double az = rng.uniform(0, 6.283185307179586), el = rng.uniform(-0.3, 0.3);
      const Eigen::Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      const double max_range = 60;
      // Brute force: every wall, then the planes.
      double best = max_range;
      bool any = false;
      for (const Wall& w : g.walls) {
        const Eigen::Vector2d e = w.b - w.a, q = w.a - o.head<2>();
        const double den = d.x() * e.y() - d.y() * e.x();
        if (std::abs(den) < 1e-15) continue;
        const double t = (q.x() * e.y() - q.y() * e.x()) / den;
        const double u = (q.x() * d.y() - q.y() * d.x()) / den;
        if (t > 0 && u >= 0 && u <= 1 && t < best) {
          best = t;
          any = true;
        }
      }
      const double t_plane = d.z() < 0   ? (g.floor_z_m - o.z()) / d.z()
                             : d.z() > 0 ? (g.ceiling_z_m - o.z()) / d.z()
                                         : 1e300;
      if (t_plane < best) {
        best = t_plane;
        any = true;
      }
      const auto hit = caster.cast(o, d, max_range);
      ASSERT_EQ(hit.has_value(), any) << "ray " << k << " cell " << cell;
      if (any) {
        ASSERT_NEAR(hit->range_m, best, 1e-9) << "ray " << k << " cell " << cell;
      }
    }
  }
}

namespace {
Site corridor_site(std::vector<std::vector<Eigen::Vector2d>> paths, double width) {
  Site s;
  s.materials = default_materials();
  for (auto& p : paths) {
    Space sp;
    sp.path = p;
    sp.width_m = width;
    s.spaces.push_back(sp);
  }
  return s;
}
double total_length(const SiteGeometry& g) {
  double len = 0;
  for (const auto& w : g.walls) len += seg_length(w);
  return len;
}
// Every wall separates free space (on one side) from solid (on the other).
void expect_walls_on_boundary(const Site& s, const SiteGeometry& g) {
  for (const auto& w : g.walls) {
    const Eigen::Vector2d m = 0.5 * (w.a + w.b), e = (w.b - w.a).normalized(), n(-e.y(), e.x());
    const bool l = in_free_space(s, m + 1e-3 * n), r = in_free_space(s, m - 1e-3 * n);
    EXPECT_NE(l, r) << "wall (" << w.a.transpose() << ") - (" << w.b.transpose() << ") is not on the boundary";
  }
}
}  // namespace

TEST(SiteGeometry, LCorridorBoundaryIsTheHandComputedPolygon) {
  // (0,0) -> (10,0) -> (10,10), width 2: outer 12 + 12, inner 10 + 10, two end caps of 2: 48 m of wall.
  const Site s = corridor_site({{{0, 0}, {10, 0}, {10, 10}}}, 2.0);
  const SiteGeometry g = build_geometry(s);
  EXPECT_NEAR(total_length(g), 48.0, 1e-9);
  expect_walls_on_boundary(s, g);
}

TEST(SiteGeometry, CrossingCorridorsOpenJunctionsAndKeepSharedWallsOnce) {
  // A plus sign of two 20 m corridors, width 2, plus a collinear corridor sharing its side lines with the first:
  // boundary = 4 arms * (2 sides of 10 m + a 2 m cap) = 88 m.
  const Site s = corridor_site({{{-10, 0}, {10, 0}}, {{0, -10}, {0, 10}}, {{-10, 0}, {-5, 0}}}, 2.0);
  const SiteGeometry g = build_geometry(s);
  EXPECT_NEAR(total_length(g), 4 * (2 * 10.0 + 2.0), 1e-9);
  expect_walls_on_boundary(s, g);
}

TEST(SiteGeometry, DoorsAreRecessedAtTheirSpacing) {
  Site s = corridor_site({{{0, 0}, {30, 0}}}, 2.0);
  WallFeature door;
  door.every_m = 5.0;
  door.offset_m = 2.0;
  door.width_m = 1.0;
  door.depth_m = 0.2;
  door.material = s.material_index("door");
  door.left = true;
  door.right = false;
  s.spaces[0].features.push_back(door);
  const SiteGeometry g = build_geometry(s);
  // Doors at s = 2, 7, ..., 27 (fits before 30 - margin): 6 panels at y = 1 + 0.2.
  std::vector<double> starts;
  for (const auto& w : g.walls)
    if (w.material == door.material) {
      EXPECT_NEAR(w.a.y(), 1.2, 1e-9);
      EXPECT_NEAR(w.b.y(), 1.2, 1e-9);
      EXPECT_NEAR(std::abs(w.b.x() - w.a.x()), 1.0, 1e-9);
      starts.push_back(std::min(w.a.x(), w.b.x()));
    }
  std::sort(starts.begin(), starts.end());
  ASSERT_EQ(starts.size(), 6u);
  for (std::size_t i = 0; i < starts.size(); ++i) EXPECT_NEAR(starts[i], 2.0 + 5.0 * i, 1e-9);
  // Wall length: the plain boundary (2 * 32 + 2 * 2 = 68 m) plus two 0.2 m jambs per door.
  EXPECT_NEAR(total_length(g), 68.0 + 6 * 0.4, 1e-9);
}

TEST(SiteGeometry, RoughWallsStayWithinTheirAmplitudeAndConnected) {
  Site s = corridor_site({{{0, 0}, {50, 0}}}, 5.0);
  s.spaces[0].roughness.amplitude_m = 0.4;
  const SiteGeometry g = build_geometry(s);
  double max_out = 0;
  for (const auto& w : g.walls) {
    for (const Eigen::Vector2d& p : {w.a, w.b}) {
      // Distance outside the nominal rectangle [-2.5, 52.5] x [-2.5, 2.5].
      const double dx = std::max({-2.5 - p.x(), p.x() - 52.5, 0.0}), dy = std::max({std::abs(p.y()) - 2.5, 0.0});
      max_out = std::max(max_out, std::hypot(dx, dy));
      // Never inside the nominal free space.
      EXPECT_FALSE(p.x() > -2.5 + 1e-9 && p.x() < 52.5 - 1e-9 && std::abs(p.y()) < 2.5 - 1e-9);
    }
  }
  EXPECT_LE(max_out, 0.4 + 1e-9);
  EXPECT_GT(max_out, 0.1);
  // Connected: every end point is shared by exactly two walls (a closed loop).
  std::map<std::pair<long, long>, int> ends;
  for (const auto& w : g.walls)
    for (const Eigen::Vector2d& p : {w.a, w.b}) ++ends[{std::lround(p.x() * 1e6), std::lround(p.y() * 1e6)}];
  for (const auto& [k, c] : ends) EXPECT_EQ(c, 2);
}
