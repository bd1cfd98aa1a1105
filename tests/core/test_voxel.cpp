// The one voxel key / downsampler (radiomap/voxel.hpp) against brute force, and its refusals of bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <tuple>
#include <vector>

#include "radiomap/error.hpp"
#include "radiomap/voxel.hpp"

namespace radiomap {
namespace {

using Ijk = std::tuple<long, long, long>;

// Brute force: group by floor(p / leaf) in an ordered map (x, y, z), mean in double.
std::map<Ijk, std::pair<Eigen::Vector3d, int>> brute_force(const std::vector<Eigen::Vector3f>& pts, double leaf) {
  std::map<Ijk, std::pair<Eigen::Vector3d, int>> ref;
  for (const auto& p : pts) {
    if (!p.allFinite()) continue;
    const Ijk key{static_cast<long>(std::floor(p.x() / leaf)), static_cast<long>(std::floor(p.y() / leaf)),
                  static_cast<long>(std::floor(p.z() / leaf))};
    auto& e = ref.emplace(key, std::make_pair(Eigen::Vector3d::Zero().eval(), 0)).first->second;
    e.first += p.cast<double>();
    ++e.second;
  }
  return ref;
}

TEST(VoxelGrid, MatchesBruteForceInBothOrdersAndSurvivesExtentsPclRejects) {
  std::mt19937_64 rng(3);
  // Extent 20 km at a 2 cm leaf: (1e6)^3 voxels overflow PCL's int32 index (it would return the input).
  std::uniform_real_distribution<float> u(-10000.0f, 10000.0f), small(-0.05f, 0.05f);
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector3f c(u(rng), u(rng), u(rng) * 0.01f);
    for (int k = 0; k < 5; ++k) pts.push_back(c + Eigen::Vector3f(small(rng), small(rng), small(rng)));
  }
  const double leaf = 0.02;
  VoxelGrid grid(leaf);
  for (const auto& p : pts) grid.add(p);
  const auto ref = brute_force(pts, leaf);
  ASSERT_EQ(grid.voxels(), ref.size());
  // kXyz: the std::map's own (x, y, z) order; kZyx: the same centroids ordered by (z, y, x).
  std::vector<std::pair<Ijk, Eigen::Vector3f>> expect;
  for (const auto& [k, e] : ref) expect.emplace_back(k, (e.first / e.second).cast<float>());
  const auto xyz = grid.centroids(VoxelOrder::kXyz);
  ASSERT_EQ(xyz.size(), expect.size());
  for (std::size_t i = 0; i < xyz.size(); ++i) ASSERT_EQ(xyz[i], expect[i].second) << i;
  std::sort(expect.begin(), expect.end(), [](const auto& a, const auto& b) {
    return std::tie(std::get<2>(a.first), std::get<1>(a.first), std::get<0>(a.first)) <
           std::tie(std::get<2>(b.first), std::get<1>(b.first), std::get<0>(b.first));
  });
  const auto zyx = grid.centroids(VoxelOrder::kZyx);
  for (std::size_t i = 0; i < zyx.size(); ++i) ASSERT_EQ(zyx[i], expect[i].second) << i;
}

TEST(VoxelGrid, AddingAVectorEqualsAddingItsPointsOneByOneAndStopsAtABadPoint) {
  // Scan-like input (runs in one voxel, jumps, revisits) in batches, against brute force over all points in order;
  // enough voxels that the table grows several times inside one batch.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<float> u(-30.0f, 30.0f), step(-0.03f, 0.03f);
  std::vector<Eigen::Vector3f> all;
  VoxelGrid batched(0.1), single(0.1);
  for (int batch = 0; batch < 6; ++batch) {
    std::vector<Eigen::Vector3f> pts;
    Eigen::Vector3f p(u(rng), u(rng), u(rng) * 0.1f);
    for (int i = 0; i < 20000; ++i) {
      p += Eigen::Vector3f(step(rng), step(rng), step(rng));
      if (i % 37 == 0) p = Eigen::Vector3f(u(rng), u(rng), u(rng) * 0.1f);
      pts.push_back(p);
    }
    batched.add(pts);
    for (const auto& q : pts) single.add(q);
    all.insert(all.end(), pts.begin(), pts.end());
  }
  const auto ref = brute_force(all, 0.1);
  ASSERT_EQ(batched.voxels(), ref.size());
  const auto b = batched.centroids(VoxelOrder::kXyz), s = single.centroids(VoxelOrder::kXyz);
  ASSERT_EQ(b.size(), ref.size());
  std::size_t i = 0;
  for (const auto& [k, e] : ref) {
    ASSERT_EQ(b[i], (e.first / e.second).cast<float>()) << i;
    ASSERT_EQ(s[i], b[i]) << i;
    ++i;
  }
  EXPECT_EQ(batched.centroids(VoxelOrder::kZyx), single.centroids(VoxelOrder::kZyx));
  // A NaN in the middle of a batch: the points before it are in, then the error.
  VoxelGrid grid(1.0);
  const std::vector<Eigen::Vector3f> bad = {
      {0.5f, 0.5f, 0.5f}, {3.5f, 0.5f, 0.5f}, {std::numeric_limits<float>::quiet_NaN(), 0, 0}, {7.5f, 0, 0}};
  EXPECT_THROW(grid.add(bad), UsageError);
  EXPECT_EQ(grid.voxels(), 2u);
}

TEST(VoxelDownsample, IsTheCentroidPerVoxelSortedByKeyAndSkipsNonFinitePoints) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<Eigen::Vector3f> pts = {
      {1.5f, 0.2f, 0.2f}, {0.1f, 0.1f, 0.1f}, {nan, 0.0f, 0.0f}, {0.3f, 0.3f, 0.3f}, {-0.5f, 3.0f, 0.0f}};
  const auto out = voxel_downsample(pts, 1.0);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0], Eigen::Vector3f(-0.5f, 3.0f, 0.0f));  // voxel (-1, 3, 0) first
  EXPECT_TRUE(out[1].isApprox(Eigen::Vector3f(0.2f, 0.2f, 0.2f)));
  EXPECT_EQ(out[2], Eigen::Vector3f(1.5f, 0.2f, 0.2f));
  EXPECT_TRUE(voxel_downsample({}, 0.5).empty());
}

TEST(VoxelGrid, RefusesABadLeafANonFinitePointAndOneOutsideTheKeyRange) {
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  for (const double leaf : {0.0, -0.1, nan, inf}) {
    EXPECT_THROW(VoxelGrid{leaf}, UsageError) << leaf;
    EXPECT_THROW(VoxelKeyer{leaf}, UsageError) << leaf;
    // No pass-through of the input: a leaf <= 0 is an error, also with points.
    EXPECT_THROW(voxel_downsample({Eigen::Vector3f(1, 2, 3)}, leaf), UsageError) << leaf;
  }
  VoxelGrid grid(0.1);
  EXPECT_THROW(grid.add(Eigen::Vector3f(std::numeric_limits<float>::quiet_NaN(), 0, 0)), UsageError);
  EXPECT_EQ(grid.voxels(), 0u);
  VoxelGrid tiny(1e-6);
  EXPECT_THROW(tiny.add(Eigen::Vector3f(10.0f, 0, 0)), UsageError);  // 1e7 voxels out: beyond 2^20
  EXPECT_NO_THROW(tiny.add(Eigen::Vector3f(1.0f, -1.0f, 0.5f)));     // 1e6 voxels: inside
  EXPECT_THROW(voxel_downsample({Eigen::Vector3f(0, 0, 10.0f)}, 1e-6), UsageError);
}

TEST(VoxelKey, SortsByXYZAndStepsToNeighboursAsDocumented) {
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<long> c(-VoxelKey::kHalf + 1, VoxelKey::kHalf - 2);
  std::vector<Ijk> ijk;
  for (int i = 0; i < 2000; ++i) ijk.emplace_back(c(rng), c(rng), c(rng));
  ijk.emplace_back(-VoxelKey::kHalf, -VoxelKey::kHalf, -VoxelKey::kHalf);
  ijk.emplace_back(VoxelKey::kHalf - 1, VoxelKey::kHalf - 1, VoxelKey::kHalf - 1);
  for (std::size_t i = 0; i + 1 < ijk.size(); ++i) {
    const auto [ax, ay, az] = ijk[i];
    const auto [bx, by, bz] = ijk[i + 1];
    const std::int64_t ka = VoxelKey::pack(ax, ay, az), kb = VoxelKey::pack(bx, by, bz);
    EXPECT_EQ(ka < kb, ijk[i] < ijk[i + 1]);
    const auto back = VoxelKey::unpack(ka);
    EXPECT_EQ(Ijk(back[0], back[1], back[2]), ijk[i]);
    if (i + 2 < ijk.size()) {
      EXPECT_EQ(VoxelKey::pack(ax + 1, ay, az), ka + VoxelKey::kStepX);
      EXPECT_EQ(VoxelKey::pack(ax, ay - 1, az), ka - VoxelKey::kStepY);
      EXPECT_EQ(VoxelKey::pack(ax, ay, az + 1), ka + VoxelKey::kStepZ);
    }
  }
  const VoxelKeyer keyer(0.5);
  EXPECT_EQ(keyer.key(Eigen::Vector3f(-0.25f, 1.0f, 0.75f)), VoxelKey::pack(-1, 2, 1));
}

}  // namespace
}  // namespace radiomap
