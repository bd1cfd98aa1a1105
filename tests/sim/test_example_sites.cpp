// The example sites beyond corridors and mine: each parses, has a map run and a query run, and a feature of its kind
// that the ray caster reproduces at the range the site's plan gives (hand-computed from the site file).
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "radiomap/angles.hpp"
#include "radiomap/sim/geometry.hpp"
#include "radiomap/sim/site.hpp"

using namespace radiomap;
using namespace radiomap::sim;

namespace {
Site example(const std::string& name) {
  return load_site(std::string(RADIOMAP_SOURCE_DIR) + "/examples/sites/" + name + ".json");
}

std::optional<RayHit> horizontal(const RayCaster& c, double x, double y, double z, double az_deg, double t_min = 0,
                                 int ignore = -1) {
  const double a = az_deg * kPi / 180.0;
  return c.cast({x, y, z}, {std::cos(a), std::sin(a), 0.0}, 200.0, t_min, ignore);
}

void expect_two_runs_with_temporary_aps(const Site& s) {
  ASSERT_GE(s.runs.size(), 2u) << s.name;
  int temporary = 0;
  for (const auto& ap : s.access_points) temporary += ap.runs.empty() ? 0 : 1;
  EXPECT_GE(temporary, 1) << s.name;
  EXPECT_GE(s.access_points.size(), 8u) << s.name;
}
}  // namespace

TEST(ExampleSites, ApartmentIsNineBySevenMetresWithAPlanarScanner) {
  const Site s = example("apartment");
  expect_two_runs_with_temporary_aps(s);
  Eigen::AlignedBox2d box;
  for (const Space& sp : s.spaces)
    if (sp.is_room) box.extend(sp.min), box.extend(sp.max);
  EXPECT_NEAR(box.sizes().x(), 8.8, 1e-9);
  EXPECT_NEAR(box.sizes().y(), 6.8, 1e-9);
  for (const RunSpec& r : s.runs) {
    EXPECT_EQ(r.lidar.rings, 1);
    EXPECT_EQ(r.lidar.azimuth_bins, 360);
    EXPECT_DOUBLE_EQ(r.lidar.max_range_m, 12.0);
    EXPECT_LT(r.sensor_height_m, 0.3);
  }
  // Six anchors of at most 8 dBm.
  int anchors = 0;
  for (const auto& ap : s.access_points)
    if (ap.ssid.rfind("anchor-", 0) == 0) anchors += ap.tx_power_dbm <= 8.0 ? 1 : 0;
  EXPECT_EQ(anchors, 6);
  // From the hall (8.0, 3.7) at the scanner's height: the hall's east wall at x = 8.9 (0.9 m); west, through the
  // living-room door (y 3.2-4.0), across the living room to its west wall at x = 0.1 past the TV stand (x 0.55,
  // y 3.5-5.3): the stand at 7.45 m.
  const RayCaster c(build_geometry(s));
  auto hit = horizontal(c, 8.0, 3.7, 0.2, 0);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->range_m, 0.9, 1e-9);
  hit = horizontal(c, 8.0, 3.7, 0.2, 180);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->range_m, 8.0 - 0.55, 1e-9);
  // The coffee table's legs: a 0.025 m hexagon at (1.4, 4.9); seen along y = 4.9 from x = 0.9 at 0.475 m.
  hit = horizontal(c, 0.9, 4.9, 0.2, 0);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->range_m, 0.475, 1e-9);
}

TEST(ExampleSites, OfficeCorridorsFormALoopWithIdenticalOffices) {
  const Site s = example("office");
  expect_two_runs_with_temporary_aps(s);
  std::set<std::pair<long, long>> sizes;
  int offices = 0;
  for (const Space& sp : s.spaces)
    if (sp.is_room && sp.name.rfind("office-S", 0) == 0) {
      ++offices;
      sizes.insert({std::lround(100 * (sp.max.x() - sp.min.x())), std::lround(100 * (sp.max.y() - sp.min.y()))});
    }
  EXPECT_EQ(offices, 14);
  EXPECT_EQ(sizes.size(), 1u);  // all 3.5 x 5.4 m
  // Along the south corridor's centre line from x = 5: no wall until the east corridor's far wall at x = 58.9 (the
  // junction is open, the corridor's own end cap coincides with it).
  const RayCaster c(build_geometry(s));
  const auto hit = horizontal(c, 5.0, 11.0, 1.0, 0);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->range_m, 53.9, 1e-9);
}

TEST(ExampleSites, WarehouseAislesAreBetweenRackFaces) {
  const Site s = example("warehouse");
  expect_two_runs_with_temporary_aps(s);
  int bays = 0;
  for (const Obstacle& o : s.obstacles)
    if (o.name.rfind("rack ", 0) == 0) {
      ++bays;
      EXPECT_FALSE(o.full_height);
      EXPECT_DOUBLE_EQ(o.top_z_m, 9.0);
    }
  EXPECT_EQ(bays, 2 * 22 * 7);
  // In the first aisle (x 9.2-12.4) at y = 18 (inside a bay: 16.55-19.25), at the OS1's height: both rack faces
  // at 1.6 m.
  const RayCaster c(build_geometry(s));
  auto hit = horizontal(c, 10.8, 18.0, 2.3, 0);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->range_m, 1.6, 1e-9);
  hit = horizontal(c, 10.8, 18.0, 2.3, 180);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->range_m, 1.6, 1e-9);
  // Above the racks (z 10 m) the same beam crosses the hall to its west wall at x = 0.
  hit = horizontal(c, 10.8, 18.0, 10.0, 180);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->range_m, 10.8, 1e-9);
  // At 30 deg down from 10 m: over the rack row's side (z 10 - 1.6 tan 30 = 9.08 > 9) onto its top at
  // 1.0 / sin 30 = 2.0 m (horizontally 1.73 m, inside the row's 1.1 m depth from x = 9.2).
  const double a = 30 * kPi / 180;
  const auto down = c.cast({10.8, 18.0, 10.0}, {-std::cos(a), 0, -std::sin(a)}, 100.0);
  ASSERT_TRUE(down);
  EXPECT_TRUE(down->top);
  EXPECT_NEAR(down->range_m, 2.0, 1e-9);
}

TEST(ExampleSites, TunnelsHaveAStoppingAndDeadEndFaces) {
  const Site s = example("tunnels");
  expect_two_runs_with_temporary_aps(s);
  for (const auto& ap : s.access_points) {
    if (ap.runs.empty() && !ap.hidden) {
      EXPECT_LE(ap.tx_power_dbm, 10.0) << ap.ssid;  // sparse, low power
    }
  }
  EXPECT_GE(s.radio.shadowing_sigma_db, 6.0);
  const RayCaster c(build_geometry(s));
  // In crosscut 3 (x = 60) from y = 44 towards -y: the block stopping at y = 36.
  const auto stop = horizontal(c, 60.0, 44.0, 1.0, -90);
  ASSERT_TRUE(stop);
  EXPECT_NEAR(stop->range_m, 8.0, 1e-9);
  EXPECT_EQ(c.geometry().materials[static_cast<std::size_t>(stop->material)].name, "block");
  // Entry 3's face: its centre line ends at x = 150, the tunnel 3 m further (a rough end wall, pushed out by at
  // most 0.25 m).
  const auto face = horizontal(c, 140.0, 48.0, 1.0, 0);
  ASSERT_TRUE(face);
  EXPECT_GE(face->range_m, 13.0 - 1e-9);
  EXPECT_LE(face->range_m, 13.25 + 1e-9);
}

TEST(ExampleSites, AtriumBeamsMeetTheGlassFacadeThenTheStreet) {
  const Site s = example("atrium");
  expect_two_runs_with_temporary_aps(s);
  const RayCaster c(build_geometry(s));
  // From (18.75, 4) south (between two mullions): the coated facade at y = 0 (4 m); a beam that passes it goes on
  // over the forecourt (no bollard or tree on x = 18.75) to the building across the street at y = -26.
  const auto glass = horizontal(c, 18.75, 4.0, 1.0, -90);
  ASSERT_TRUE(glass);
  EXPECT_NEAR(glass->range_m, 4.0, 1e-9);
  const Material& m = c.geometry().materials[static_cast<std::size_t>(glass->material)];
  EXPECT_EQ(m.name, "facade-glass");
  EXPECT_TRUE(m.glass);
  EXPECT_DOUBLE_EQ(m.attenuation_db, 22.0);
  const auto street = horizontal(c, 18.75, 4.0, 1.0, -90, glass->range_m + 1e-6, glass->wall);
  ASSERT_TRUE(street);
  EXPECT_NEAR(street->range_m, 30.0, 1e-9);
  // At x = 18 a mullion (0.06 m wide, 0.16 m deep, outside the glass) stands in the way: past the pane the beam
  // meets its outer face at 4.16 m, metal.
  const auto mullion = horizontal(c, 18.0, 4.0, 1.0, -90, 4.0 + 1e-6);
  ASSERT_TRUE(mullion);
  EXPECT_NEAR(mullion->range_m, 4.16, 1e-9);
  EXPECT_EQ(c.geometry().materials[static_cast<std::size_t>(mullion->material)].name, "metal");
}

// The held-out site (examples/holdout: never used to choose a default) is what issue 11 describes: identical
// drywall corridors 30 m apart with doors every 6 m on both sides. Across the corridor h0 (y = 0, 2.2 m wide): a
// door's recess 0.15 m deep at its centre (doors 1 m wide from x = 3 + 6 k), the bare wall between doors; 8 APs
// at 10 dBm.
TEST(ExampleSites, HeldOutGridHasIdenticalCorridorsWithDoorsEverySixMetres) {
  const Site s = load_site(std::string(RADIOMAP_SOURCE_DIR) + "/examples/holdout/grid.json");
  ASSERT_GE(s.runs.size(), 2u);
  EXPECT_EQ(s.access_points.size(), 8u);
  for (const auto& ap : s.access_points) EXPECT_EQ(ap.tx_power_dbm, 10.0);
  const RayCaster c(build_geometry(s));
  for (const double x : {9.5, 15.5, 21.5, 69.5}) {
    const auto door = horizontal(c, x, 0.0, 1.0, 90);
    ASSERT_TRUE(door) << x;
    EXPECT_NEAR(door->range_m, 1.1 + 0.15, 1e-9) << x;
    const auto wall = horizontal(c, x + 3.0, 0.0, 1.0, -90);
    ASSERT_TRUE(wall) << x;
    EXPECT_NEAR(wall->range_m, 1.1, 1e-9) << x;
  }
}
