// GICP recovers a known perturbation (0.5 m, 10 deg) within 5 cm / 0.5 deg (issue 5), on an exactly ray-cast scene.
#include <gtest/gtest.h>

#include <cmath>

#include "radiomap/angles.hpp"
#include "radiomap/reloc/registration.hpp"
#include "synthetic.hpp"

namespace radiomap {
namespace {

using test::pose;

TEST(Registration, GicpRecoversAKnownPerturbation) {
  const test::Scene scene;
  LidarModel model = LidarModel::vlp16_hires();
  model.azimuth_bins = 900;
  // The map: scans from a few survey poses, in the map frame.
  std::vector<Eigen::Vector3f> map;
  for (const auto& [x, y] : std::vector<std::pair<double, double>>{{-8, 0}, {-3, 5}, {2, -1}, {7, 3}, {12, 0}}) {
    const Eigen::Isometry3d T = pose(x, y, 0.3 * x);
    for (const auto& p : test::cast_scan(scene, model, x, y, 0.3 * x).points) map.push_back((T.cast<float>() * p));
  }
  const Eigen::Isometry3d T_true = pose(0.7, 1.8, 0.4);
  const LidarScan scan = test::cast_scan(scene, model, 0.7, 1.8, 0.4, 0.1 * kPi / 180);
  reloc::RegistrationConfig cfg;
  cfg.voxel_m = 0.25;
  for (const auto& [dx, dy, dyaw] : std::vector<std::tuple<double, double, double>>{
           {0.5, 0.0, 10.0}, {0.0, -0.5, -10.0}, {-0.35, 0.35, 10.0}, {0.35, 0.35, -10.0}}) {
    const Eigen::Isometry3d guess = T_true * pose(dx, dy, dyaw * kPi / 180);
    const auto r = reloc::register_scan(scan.points, map, guess, cfg);
    ASSERT_TRUE(r.attempted) << r.reason;
    EXPECT_TRUE(r.converged) << r.reason;
    const Eigen::Isometry3d err = T_true.inverse() * r.T_map_robot;
    EXPECT_LT(err.translation().norm(), 0.05) << dx << " " << dy << " " << dyaw;
    EXPECT_LT(Eigen::AngleAxisd(err.linear()).angle() * 180 / kPi, 0.5) << dx << " " << dy << " " << dyaw;
    EXPECT_GT(r.iterations, 0);
  }
  // Too few points: not attempted, and the guess is returned as is.
  const auto none = reloc::register_scan({}, map, T_true, cfg);
  EXPECT_FALSE(none.attempted);
  EXPECT_TRUE(none.T_map_robot.isApprox(T_true));
}

}  // namespace
}  // namespace radiomap
