// Obstacles (pillars, racks, low boxes with a flat top, per-run obstacles) and planar scanners in the simulator,
// against analytic ranges and hand-computed footprints; site-file errors that name the field.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "radiomap/angles.hpp"
#include "radiomap/error.hpp"
#include "radiomap/sim/geometry.hpp"
#include "radiomap/sim/simulate.hpp"
#include "radiomap/sim/site.hpp"
#include "radiomap/sim/wifi.hpp"
#include "sim_test_util.hpp"

using namespace radiomap;
using namespace radiomap::sim;
using nlohmann::json;
using radiomap::sim::test::error_of;
using radiomap::sim::test::no_noise;

namespace {
constexpr double kDeg = kPi / 180.0;

// A 30 x 20 m hall (ceiling 6 m), a 2 x 2 grid of 0.6 m pillars, a 1.2 m high box, a cylinder and a pallet that
// is there in run "b" only.
json hall_site() {
  return json::parse(R"({
    "format": "radiomap-site v1", "name": "hall",
    "geometry": {"ceiling_z_m": 6.0,
      "spaces": [{"name": "hall", "room": {"min": [0, 0], "max": [30, 20]}, "wall": "concrete"}],
      "obstacles": [
        {"name": "pillars", "shape": "box", "center": [10, 5], "size_m": [0.6, 0.6], "grid": {"count": [2, 2], "every_m": [10, 10]}},
        {"name": "crate", "shape": "box", "center": [5, 15], "size_m": [2, 1], "yaw_deg": 90, "height_m": 1.2, "material": "metal"},
        {"name": "column", "shape": "cylinder", "center": [25, 10], "radius_m": 0.5, "sides": 16},
        {"name": "pallet", "center": [15, 10], "size_m": [1.2, 1.0], "height_m": 1.5, "runs": ["b"]}]},
    "access_points": [{"mac": "02:00:00:00:00:01", "ssid": "a", "channel": 6, "position": [2, 10, 1.0]}],
    "runs": [{"name": "a", "waypoints": [[1, 10], [12, 10]], "speed_mps": 1.0, "lidar_model": "vlp16-hires"},
             {"name": "b", "waypoints": [[1, 12], [29, 12]], "speed_mps": 1.0, "lidar_model": "planar-360-360-12",
              "sensor_height_m": 0.3}]
  })");
}

Eigen::Vector3d unit(double az_deg, double el_deg) {
  return {std::cos(el_deg * kDeg) * std::cos(az_deg * kDeg), std::cos(el_deg * kDeg) * std::sin(az_deg * kDeg),
          std::sin(el_deg * kDeg)};
}
}  // namespace

TEST(Obstacles, GridsExpandToTheirFootprints) {
  const Site s = parse_site(hall_site().dump(), "hall.json");
  ASSERT_EQ(s.obstacles.size(), 7u);  // 4 pillars, crate, column, pallet
  // Pillar copies at (10, 5), (20, 5), (10, 15), (20, 15): x fastest.
  const Eigen::Vector2d centres[4] = {{10, 5}, {20, 5}, {10, 15}, {20, 15}};
  for (int k = 0; k < 4; ++k) {
    const Obstacle& o = s.obstacles[static_cast<std::size_t>(k)];
    EXPECT_EQ(o.group, 0);
    EXPECT_TRUE(o.full_height);
    ASSERT_EQ(o.footprint.size(), 4u);
    EXPECT_NEAR((o.footprint[0] - (centres[k] + Eigen::Vector2d(-0.3, -0.3))).norm(), 0.0, 1e-12);
    EXPECT_NEAR((o.footprint[2] - (centres[k] + Eigen::Vector2d(0.3, 0.3))).norm(), 0.0, 1e-12);
  }
  // The crate turned by 90 deg: 1 m along x, 2 m along y, 1.2 m high.
  const Obstacle& crate = s.obstacles[4];
  EXPECT_FALSE(crate.full_height);
  EXPECT_DOUBLE_EQ(crate.top_z_m, 1.2);
  EXPECT_NEAR((crate.footprint[0] - Eigen::Vector2d(5.5, 14.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((crate.footprint[2] - Eigen::Vector2d(4.5, 16.0)).norm(), 0.0, 1e-12);
  // The cylinder: 16 vertices on the 0.5 m circle.
  const Obstacle& column = s.obstacles[5];
  ASSERT_EQ(column.footprint.size(), 16u);
  for (const auto& v : column.footprint) EXPECT_NEAR((v - Eigen::Vector2d(25, 10)).norm(), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(distance_to_footprint(crate, {5.0, 15.0}), 0.0);
  EXPECT_NEAR(distance_to_footprint(crate, {7.5, 15.0}), 2.0, 1e-12);
  EXPECT_NEAR(distance_to_footprint(crate, {6.5, 17.0}), std::sqrt(2.0), 1e-12);
}

TEST(Obstacles, BeamsHitAPillarAtTheAnalyticRange) {
  const Site s = parse_site(hall_site().dump(), "hall.json");
  const RayCaster caster(build_geometry(s));
  // From (5, 5, 1): the pillar at (10, 5) has its near face at x = 9.7; the ray at azimuth a hits it at
  // 4.7 / cos(a) while |4.7 tan(a)| < 0.3.
  const Eigen::Vector3d o(5, 5, 1);
  for (double az : {0.0, 1.0, 2.5, -3.0}) {
    const auto hit = caster.cast(o, unit(az, 0), 100);
    ASSERT_TRUE(hit);
    EXPECT_NEAR(hit->range_m, 4.7 / std::cos(az * kDeg), 1e-9) << az;
    EXPECT_NEAR(hit->cos_incidence, std::cos(az * kDeg), 1e-9);
  }
  // Past the pillar's edge (|4.7 tan a| > 0.3 at 4 deg) the ray reaches the hall's wall at x = 30.
  const auto wall = caster.cast(o, unit(4.0, 0), 100);
  ASSERT_TRUE(wall);
  EXPECT_NEAR(wall->range_m, 25.0 / std::cos(4.0 * kDeg), 1e-9);
  // The cylinder (inscribed 16-gon of r = 0.5 m at (25, 10)) seen along y = 10: its vertex at (24.5, 10).
  const auto col = caster.cast(Eigen::Vector3d(20, 10, 1), unit(0, 0), 100);
  ASSERT_TRUE(col);
  EXPECT_NEAR(col->range_m, 4.5, 1e-9);
}

TEST(Obstacles, ALowBoxIsHitOnItsSideBelowTheTopAndOnItsTopFromAbove) {
  const Site s = parse_site(hall_site().dump(), "hall.json");
  const RayCaster caster(build_geometry(s));
  // The crate spans x in [4.5, 5.5], y in [14, 16], top at 1.2 m. From (1, 15.5, h) towards +x (beside the
  // pillar at (10, 15)):
  //   at h = 0.6, horizontal: the side x = 4.5 at 3.5 m.
  auto hit = caster.cast(Eigen::Vector3d(1, 15.5, 0.6), unit(0, 0), 100);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->range_m, 3.5, 1e-9);
  EXPECT_FALSE(hit->top);
  //   at h = 2.0, down at el: the beam is at z = 2 - 3.5 tan(el) over the side; below 1.2 m it hits the side,
  //   above it lands on the top at horizontal distance 0.8 / tan(el) if that is within [3.5, 4.5], else it goes on
  //   to the floor at 2 / tan(el).
  for (double el : {-8.0, -10.0, -12.0, -14.0, -20.0}) {
    const double te = std::tan(-el * kDeg), ce = std::cos(el * kDeg);
    hit = caster.cast(Eigen::Vector3d(1, 15.5, 2.0), unit(0, el), 100);
    ASSERT_TRUE(hit);
    double expect = 0;
    bool top = false;
    if (2.0 - 3.5 * te <= 1.2) {
      expect = 3.5 / ce;
    } else if (0.8 / te <= 4.5) {
      expect = 0.8 / te / ce;
      top = true;
    } else {
      expect = 2.0 / te / ce;  // floor
    }
    EXPECT_NEAR(hit->range_m, expect, 1e-9) << el;
    EXPECT_EQ(hit->top, top) << el;
    if (top) {
      EXPECT_NEAR(hit->cos_incidence, std::sin(-el * kDeg), 1e-9);
    }
  }
  // -12 deg lands on the top, -10 deg just misses it (0.8 / tan 10 deg = 4.54 m); both kinds occur in a fan.
  int tops = 0, sides = 0;
  for (double el = -30; el <= 0; el += 0.5) {
    const auto h = caster.cast(Eigen::Vector3d(1, 15.5, 2.0), unit(0, el), 100);
    if (h && h->top) ++tops;
    if (h && !h->top && std::abs(h->range_m * std::cos(el * kDeg) - 3.5) < 1e-9) ++sides;
  }
  EXPECT_GT(tops, 0);
  EXPECT_GT(sides, 0);
}

TEST(Obstacles, PerRunObstaclesAreSeenInTheirRunOnlyAndTheRadioIgnoresThem) {
  const Site s = parse_site(hall_site().dump(), "hall.json");
  const SiteSimulator sim(s, 3);
  // The pallet at (15, 10), 1.2 x 1.0 m, 1.5 m high: along y = 10 from x = 12 its face x = 14.4 is at 2.4 m.
  const Eigen::Vector3d o(12, 10, 0.3);
  const auto in_a = sim.caster(0).cast(o, unit(0, 0), 100);
  const auto in_b = sim.caster(1).cast(o, unit(0, 0), 100);
  ASSERT_TRUE(in_a && in_b);
  EXPECT_NEAR(in_b->range_m, 2.4, 1e-9);
  EXPECT_NEAR(in_a->range_m, 12.5, 1e-9);  // the column's vertex at (24.5, 10)
  EXPECT_EQ(&sim.caster(0), &sim.caster());
  // Radio: the line from the AP (2, 10, 1.0) to (29, 10.2, 1.0) crosses the column (2 sides, concrete 12 dB) and
  // the pallet only in run b's geometry, which the radio does not use.
  EXPECT_NEAR(sim.radio().wall_loss_db(0, Eigen::Vector3d(29, 10.2, 1.0)), 24.0, 1e-9);
  // The crate (metal, 20 dB a side, top 1.2 m): crossed below the top only.
  RadioModel radio(s.access_points, s.radio, sim.caster().geometry(), sim.caster().grid(), 3);
  EXPECT_NEAR(radio.wall_loss_db(0, Eigen::Vector3d(8, 16.5, 1.0)), 0.0, 1e-9);  // passes beside it
  std::vector<AccessPoint> low = s.access_points;
  low[0].position = Eigen::Vector3d(2, 15, 1.0);
  RadioModel radio_low(low, s.radio, sim.caster().geometry(), sim.caster().grid(), 3);
  EXPECT_NEAR(radio_low.wall_loss_db(0, Eigen::Vector3d(8, 15, 1.0)), 40.0, 1e-9);  // through both sides at 1 m
  // To (8, 15, 1.4) the line is at z 1.17 m over the near side, 1.23 m over the far one; to 2.5 m above both.
  EXPECT_NEAR(radio_low.wall_loss_db(0, Eigen::Vector3d(8, 15, 1.4)), 20.0, 1e-9);
  EXPECT_NEAR(radio_low.wall_loss_db(0, Eigen::Vector3d(8, 15, 2.5)), 0.0, 1e-9);
}

TEST(Obstacles, APlanarScannerSeesTheHallAtItsHeight) {
  const Site s = parse_site(hall_site().dump(), "hall.json");
  const RunSpec& b = s.runs[1];
  EXPECT_EQ(b.lidar.name, "planar-360-360-12");  // run.json writes what the site says
  EXPECT_EQ(b.lidar.rings, 1);
  EXPECT_EQ(b.lidar.azimuth_bins, 360);
  EXPECT_DOUBLE_EQ(b.lidar.max_range_m, 12.0);
  const LidarModel back = LidarModel::by_name(b.lidar.name);
  EXPECT_EQ(back.azimuth_bins, b.lidar.azimuth_bins);
  EXPECT_DOUBLE_EQ(back.max_range_m, b.lidar.max_range_m);
  const SiteSimulator sim(s, 3);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(11.9, 10, 0.3);
  const LidarScan scan = sim.caster(1).sweep(T, b.lidar, no_noise(), 9);
  // Every point in the scan plane; ranges: the pallet ahead (2.5 m), the hall's walls within 12 m.
  int ahead = 0;
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const Eigen::Vector3f& p = scan.points[i];
    EXPECT_EQ(p.z(), 0.0f);
    EXPECT_LE(p.norm(), 12.0f);
    const double az = std::atan2(p.y(), p.x()) / kDeg;
    if (std::abs(az) < 9.5) {
      EXPECT_NEAR(p.x(), 2.5, 1e-4);
      ++ahead;
    }
  }
  EXPECT_EQ(ahead, 19);  // azimuths -9..9 deg
  // Behind, within +-20 deg: the x = 0 wall is 11.9 / cos(az) m away, within the 12 m range up to 7.4 deg off
  // (15 beams, 180 +- 7 deg); the y = 0 / 20 walls (10 / sin(az) m), the crate and the pillars are off these lines.
  int behind = 0;
  for (const auto& p : scan.points) {
    const double az = std::atan2(p.y(), p.x()) / kDeg;
    if (std::abs(std::abs(az) - 180) < 20) {
      EXPECT_NEAR(p.x(), -11.9, 1e-4);
      ++behind;
    }
  }
  EXPECT_EQ(behind, 15);
}

TEST(Obstacles, BadObstaclesNameTheField) {
  json j = hall_site();
  j["geometry"]["obstacles"][0]["shape"] = "sphere";
  EXPECT_NE(error_of(j).find("field 'geometry.obstacles[0].shape': unknown shape 'sphere'"), std::string::npos)
      << error_of(j);
  j = hall_site();
  j["geometry"]["obstacles"][1]["height_m"] = 7.0;
  EXPECT_NE(error_of(j).find("field 'geometry.obstacles[1].height_m': higher than the ceiling"), std::string::npos)
      << error_of(j);
  j = hall_site();
  j["geometry"]["obstacles"][0]["grid"]["count"] = json::array({2.5, 1});
  EXPECT_NE(error_of(j).find("field 'geometry.obstacles[0].grid.count'"), std::string::npos) << error_of(j);
  j = hall_site();
  j["geometry"]["obstacles"][3]["runs"] = json::array({"c"});
  EXPECT_NE(error_of(j).find("field 'geometry.obstacles[3].runs[0]': no run named 'c'"), std::string::npos)
      << error_of(j);
  j = hall_site();
  j["geometry"]["obstacles"][2]["size_m"] = json::array({1, 1});
  EXPECT_NE(error_of(j).find("field 'geometry.obstacles[2].size_m': a cylinder has radius_m"), std::string::npos)
      << error_of(j);
  // Run a walks y = 10 from x = 1 to 12: a pillar moved to (8, 10.4) is 0.1 m from its path.
  j = hall_site();
  j["geometry"]["obstacles"][0]["center"] = json::array({8, 10.4});
  EXPECT_NE(error_of(j).find("field 'runs[0].waypoints[1]': the path passes within 0.20 m of obstacle 0 ('pillars')"),
            std::string::npos)
      << error_of(j);
  // The pallet is in run b only; run a may pass where it stands.
  j = hall_site();
  j["geometry"]["obstacles"][3]["center"] = json::array({6, 10});
  EXPECT_EQ(error_of(j), "");
  j["geometry"]["obstacles"][3]["runs"] = json::array({"a"});
  EXPECT_NE(error_of(j).find("field 'runs[0].waypoints[1]': the path passes within 0.20 m of obstacle 3"),
            std::string::npos)
      << error_of(j);
  j = hall_site();
  j["runs"][1]["lidar_model"] = "planar-x";
  EXPECT_NE(error_of(j).find("field 'runs[1].lidar_model': unknown LiDAR model 'planar-x'"), std::string::npos)
      << error_of(j);
}

TEST(RoomSides, EachSideHasItsOwnMaterial) {
  json j = hall_site();
  j["geometry"]["spaces"][0]["wall"] = json::parse(R"({"south": "glass", "east": "metal", "north": "brick"})");
  const Site s = parse_site(j.dump(), "hall.json");
  const SiteGeometry g = build_geometry(s);
  // The hall's boundary: four walls of space 0, one per side (no other space touches it).
  int seen = 0;
  for (const Wall& w : g.walls) {
    if (w.space != 0) continue;
    ++seen;
    const Eigen::Vector2d mid = (w.a + w.b) / 2;
    const std::string expect = mid.y() == 0.0    ? "glass"
                               : mid.x() == 30.0 ? "metal"
                               : mid.y() == 20.0 ? "brick"
                                                 : "concrete";
    EXPECT_EQ(g.materials[static_cast<std::size_t>(w.material)].name, expect) << mid.transpose();
  }
  EXPECT_EQ(seen, 4);
  j["geometry"]["spaces"].push_back(json::parse(R"({"corridor": [[30, 10], [40, 10]], "wall": {"south": "glass"}})"));
  EXPECT_NE(error_of(j).find("field 'geometry.spaces[1].wall': only a room's wall may name a material per side"),
            std::string::npos)
      << error_of(j);
  j = hall_site();
  j["geometry"]["spaces"][0]["wall"] = json::parse(R"({"up": "glass"})");
  EXPECT_NE(error_of(j).find("field 'geometry.spaces[0].wall.up': unknown key"), std::string::npos) << error_of(j);
}
