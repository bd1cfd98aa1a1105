// The store's keyframes layer under many read -> write cycles, as `build --append` does once per append: the
// poses stay what they were (against the first ones) and the layer stays readable (the kill trials found a store
// that stopped verifying after 42 appends: each cycle took the quaternion's norm further from 1).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/test_util.hpp"
#include "layers.hpp"
#include "radiomap/maps/store.hpp"

namespace fs = std::filesystem;
using namespace radiomap;

TEST(KeyframesLayer, HundredsOfRewritesKeepThePosesAndTheLayerReadable) {
  const fs::path d = test_util::fresh_dir("layers", "keyframes");
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<maps::Keyframe> first;
  for (std::uint32_t i = 0; i < 200; ++i) {
    maps::Keyframe k;
    k.id = i;
    k.session = i % 3;
    k.stamp = 100.0 + 0.1 * i;
    Eigen::Quaterniond q(u(rng), u(rng), u(rng), u(rng));
    q.normalize();
    k.T_map_robot = Eigen::Isometry3d::Identity();
    k.T_map_robot.linear() = q.toRotationMatrix();
    k.T_map_robot.translation() = Eigen::Vector3d(50 * u(rng), 50 * u(rng), u(rng));
    k.cloud_file = "keyframes/" + std::to_string(i) + ".pcd";
    first.push_back(k);
  }
  const std::string path = (d / "keyframes.csv").string();
  std::vector<maps::Keyframe> now = first;
  for (int cycle = 0; cycle < 300; ++cycle) {
    maps::detail::write_keyframes_csv(path, now);
    ASSERT_NO_THROW(now = maps::detail::read_keyframes_csv(path)) << "after " << cycle + 1 << " rewrites";
  }
  ASSERT_EQ(now.size(), first.size());
  for (std::size_t i = 0; i < first.size(); ++i) {
    const Eigen::Matrix3d R = now[i].T_map_robot.linear();
    EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-12) << i;
    EXPECT_LT((R - first[i].T_map_robot.linear()).norm(), 1e-12) << i;
    EXPECT_LT((now[i].T_map_robot.translation() - first[i].T_map_robot.translation()).norm(), 1e-12) << i;
  }
}
