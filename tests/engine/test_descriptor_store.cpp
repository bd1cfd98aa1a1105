// The fast descriptor path (issue 12) on the keyframes of stores built before it: every keyframe's descriptor
// recomputed from its stored cloud against the one the store holds (written by the previous implementation).
// The stores are named by RADIOMAP_DESCRIPTOR_STORES (store directories separated by ':'; e.g. the sweep's
// simulated stores, /work/sweep/base/cache/stores/<site>-*/store); without it the test skips.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>

#include "radiomap/angles.hpp"
#include "radiomap/descriptor.hpp"
#include "radiomap/maps/store.hpp"

namespace radiomap {
namespace {

// q bit for bit (so the k-d tree retrieves the same keyframes in the same order); w within 5e-7 (it now holds the
// exact mean of the logs, tests/engine/test_descriptor_fast_path.cpp), and the yaw between consecutive keyframes
// from w within 0.01 deg of the stored descriptors' yaw.
TEST(FastPath, ReproducesTheDescriptorsOfExistingStores) {
  const char* env = std::getenv("RADIOMAP_DESCRIPTOR_STORES");
  if (env == nullptr || *env == '\0') GTEST_SKIP() << "set RADIOMAP_DESCRIPTOR_STORES=store[:store...]";
  std::stringstream list(env);
  std::string dir;
  int stores = 0;
  while (std::getline(list, dir, ':')) {
    if (dir.empty()) continue;
    const maps::Store store = maps::Store::open(dir);
    const auto ex = make_extractor(store.extractor_name(), store.lidar_model(), store.extractor_params_json());
    const std::vector<Descriptor>& stored = store.descriptors();
    ASSERT_EQ(stored.size(), store.keyframes().size()) << dir;
    ASSERT_GT(stored.size(), 1u) << dir;
    std::vector<Descriptor> now;
    double w_err = 0.0, yaw_err = 0.0;
    std::size_t q_diff = 0, points = 0;
    for (std::size_t k = 0; k < stored.size(); ++k) {
      const LidarScan cloud = store.load_keyframe_cloud(k);
      points += cloud.points.size();
      now.push_back(ex->extract(cloud));
      q_diff += std::memcmp(now.back().q.data(), stored[k].q.data(), sizeof(float) * kDescriptorDim) != 0;
      w_err = std::max(w_err, static_cast<double>((now.back().w - stored[k].w).cwiseAbs().maxCoeff()));
      if (k > 0)
        yaw_err = std::max(
            yaw_err, rad_to_deg(std::abs(std::remainder(
                         ex->yaw_between(now[k - 1], now[k]) - ex->yaw_between(stored[k - 1], stored[k]), 2 * kPi))));
    }
    EXPECT_EQ(q_diff, 0u) << dir << ": keyframes whose q changed";
    EXPECT_LT(w_err, 5e-7) << dir;
    EXPECT_LT(yaw_err, 0.01) << dir;
    std::printf(
        "%s: %zu keyframes (%s, %.0f points each), q identical in %zu, w max diff %.2g, yaw max diff %.3g deg\n",
        dir.c_str(), stored.size(), store.lidar_model().name.c_str(),
        static_cast<double>(points) / static_cast<double>(stored.size()), stored.size() - q_diff, w_err, yaw_err);
    ++stores;
  }
  EXPECT_GT(stores, 0);
}

}  // namespace
}  // namespace radiomap
