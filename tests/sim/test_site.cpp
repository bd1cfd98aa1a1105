// Site files: the example sites parse, bad files give InputError naming the field; trajectories from waypoints.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "radiomap/angles.hpp"
#include "radiomap/error.hpp"
#include "radiomap/sim/geometry.hpp"
#include "radiomap/sim/site.hpp"
#include "radiomap/sim/trajectory.hpp"
#include "sim_test_util.hpp"

using namespace radiomap;
using namespace radiomap::sim;
using nlohmann::json;
using radiomap::sim::test::error_of;

namespace {
json minimal_site() {
  return json::parse(R"({
    "format": "radiomap-site v1", "name": "mini",
    "geometry": {"ceiling_z_m": 3.0, "spaces": [{"corridor": [[0, 0], [20, 0]], "width_m": 2.0}]},
    "access_points": [{"mac": "02:00:00:00:00:01", "ssid": "a", "channel": 6, "position": [5, 0, 2.5]}],
    "runs": [{"name": "run0", "waypoints": [[1, 0], [19, 0]], "speed_mps": 1.0, "lidar_model": "vlp16-hires"}]
  })");
}
}  // namespace

TEST(SiteFile, MinimalSiteParses) {
  const Site s = parse_site(minimal_site().dump(), "site.json");
  EXPECT_EQ(s.name, "mini");
  ASSERT_EQ(s.runs.size(), 1u);
  EXPECT_EQ(s.runs[0].lidar.name, "vlp16-hires");
  EXPECT_EQ(s.runs[0].lidar.rings, 16);
  ASSERT_EQ(s.access_points.size(), 1u);
  EXPECT_EQ(s.access_points[0].mac, 0x020000000001ULL);
}

TEST(SiteFile, BadFieldsNameTheField) {
  json j = minimal_site();
  j["runs"][0].erase("speed_mps");
  EXPECT_NE(error_of(j).find("site.json: field 'runs[0].speed_mps': missing"), std::string::npos) << error_of(j);

  j = minimal_site();
  j["runs"][0]["speed_mps"] = "fast";
  EXPECT_NE(error_of(j).find("field 'runs[0].speed_mps': expected a number, found a string"), std::string::npos)
      << error_of(j);

  j = minimal_site();
  j["geometry"]["spaces"][0]["wall"] = "cheese";
  EXPECT_NE(error_of(j).find("field 'geometry.spaces[0].wall': unknown material 'cheese'"), std::string::npos)
      << error_of(j);

  j = minimal_site();
  j["access_points"][0]["channel"] = 14;
  EXPECT_NE(error_of(j).find("field 'access_points[0].channel'"), std::string::npos) << error_of(j);

  j = minimal_site();
  j["access_points"][0]["mac"] = "02:00:00:00:00";
  EXPECT_NE(error_of(j).find("field 'access_points[0].mac': not a MAC address"), std::string::npos) << error_of(j);

  j = minimal_site();
  j["runs"][0]["lidar_model"] = "hdl64";
  EXPECT_NE(error_of(j).find("field 'runs[0].lidar_model': unknown LiDAR model"), std::string::npos) << error_of(j);

  j = minimal_site();
  j["runs"][0]["waypoints"][1] = json::array({19, 5});
  EXPECT_NE(error_of(j).find("field 'runs[0].waypoints[1]': the path leaves the free space"), std::string::npos)
      << error_of(j);

  j = minimal_site();
  j["geometry"]["spaces"][0]["widht_m"] = 2.0;
  EXPECT_NE(error_of(j).find("field 'geometry.spaces[0].widht_m': unknown key"), std::string::npos) << error_of(j);

  j = minimal_site();
  j["access_points"][0]["runs"] = json::array({"run7"});
  EXPECT_NE(error_of(j).find("field 'access_points[0].runs[0]': no run named 'run7'"), std::string::npos)
      << error_of(j);

  j = minimal_site();
  j["runs"].push_back(j["runs"][0]);
  EXPECT_NE(error_of(j).find("field 'runs[1].name': duplicate run name"), std::string::npos) << error_of(j);

  EXPECT_THROW(parse_site("{\"name\": ", "broken.json"), InputError);
  EXPECT_THROW(load_site("/nonexistent/site.json"), InputError);
}

TEST(SiteFile, ExampleSitesParseAndMatchTheIssue) {
  const Site c = load_site(std::string(RADIOMAP_SOURCE_DIR) + "/examples/sites/corridors.json");
  const Site m = load_site(std::string(RADIOMAP_SOURCE_DIR) + "/examples/sites/mine.json");
  auto corridor_length = [](const Site& s) {
    double len = 0;
    for (const auto& sp : s.spaces)
      for (std::size_t i = 0; i + 1 < sp.path.size(); ++i) len += (sp.path[i + 1] - sp.path[i]).norm();
    return len;
  };
  EXPECT_NEAR(corridor_length(c), 500.0, 60.0);
  EXPECT_NEAR(corridor_length(m), 1000.0, 150.0);
  for (const Site* s : {&c, &m}) {
    EXPECT_GE(s->runs.size(), 2u);
    int temporary = 0;
    for (const auto& ap : s->access_points) temporary += ap.runs.empty() ? 0 : 1;
    EXPECT_GE(temporary, 2);
    EXPECT_FALSE(build_geometry(*s).walls.empty());
  }
  EXPECT_GE(c.access_points.size(), 20u);
  EXPECT_LE(c.access_points.size(), 40u);
  for (const auto& r : c.runs) {
    EXPECT_EQ(r.lidar.name, "vlp16-hires");
    EXPECT_NEAR(r.speed_mps * 3.6, 5.0, 0.1);
  }
  for (const auto& r : m.runs) {
    EXPECT_EQ(r.lidar.name, "os1-32");
    EXPECT_GE(r.speed_mps * 3.6, 15.0);
    EXPECT_LE(r.speed_mps * 3.6, 20.0);
  }
}

TEST(Trajectory, GroundTruthFollowsTheWaypointsAtTheSpeed) {
  RunSpec run;
  run.waypoints = {{0, 0}, {20, 0}, {20, 10}};
  run.speed_mps = 2.0;
  run.sensor_height_m = 0.6;
  run.start_time_s = 50.0;
  run.motion.corner_radius_m = 2.0;
  run.motion.max_yaw_rate_deg_s = 1000.0;
  const PathPlan plan(run.waypoints, run.speed_mps, run.motion);
  // A 90 deg corner of radius 2 cuts 2 m from each leg and adds a quarter circle: 30 - 4 + pi.
  const double pi = kPi;
  EXPECT_NEAR(plan.length_m(), 26.0 + pi, 1e-9);
  EXPECT_NEAR(plan.duration_s(), (26.0 + pi) / 2.0, 1e-9);
  const Trajectory gt = generate_ground_truth(run, 0.0, 10.0, 1);
  EXPECT_EQ(gt.size(), static_cast<std::size_t>(std::floor(plan.duration_s() * 10)) + 1);
  EXPECT_NEAR(gt.front().stamp, 50.0, 1e-12);
  EXPECT_NEAR(gt[1].stamp - gt[0].stamp, 0.1, 1e-12);
  // Straight legs: 0.2 m per frame, heading along the leg, height 0.6 (no body motion set).
  EXPECT_NEAR((gt[10].T_map_robot.translation() - gt[9].T_map_robot.translation()).norm(), 0.2, 1e-9);
  EXPECT_NEAR(gt[10].T_map_robot.translation().z(), 0.6, 1e-12);
  EXPECT_NEAR(gt.back().T_map_robot.translation().y(), 10.0, 0.2 + 1e-9);
  const Eigen::Vector3d x_last = gt.back().T_map_robot.rotation() * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(x_last.y(), 1.0, 1e-9);
  // The estimate starts at the truth and drifts a little.
  const Trajectory est = generate_estimate(gt, DriftConfig{}, 2);
  ASSERT_EQ(est.size(), gt.size());
  EXPECT_TRUE(est.front().T_map_robot.isApprox(gt.front().T_map_robot));
  const double err = (est.back().T_map_robot.translation() - gt.back().T_map_robot.translation()).norm();
  EXPECT_GT(err, 0.0);
  EXPECT_LT(err, 0.5);
  for (std::size_t i = 0; i < est.size(); ++i) EXPECT_EQ(est[i].stamp, gt[i].stamp);
}

TEST(Trajectory, UTurnReachesTheWaypointAndTurnsInPlace) {
  MotionConfig m;
  m.max_yaw_rate_deg_s = 90.0;
  const PathPlan plan({{0, 0}, {10, 0}, {0, 0}}, 1.0, m);
  EXPECT_NEAR(plan.length_m(), 20.0, 1e-9);
  EXPECT_NEAR(plan.duration_s(), 20.0 + 2.0, 1e-9);  // 180 deg at 90 deg/s
  EXPECT_NEAR(plan.at(10.0).xy.x(), 10.0, 1e-9);
  EXPECT_NEAR(plan.at(12.0).xy.x(), 10.0, 1e-9);
  EXPECT_NEAR(std::abs(plan.at(12.0).yaw), kPi, 1e-9);
}
