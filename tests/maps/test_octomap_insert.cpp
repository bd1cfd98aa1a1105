// ScanInserter against OctoMap's own insertion (the reference): the same simulated scans inserted with
// OcTree::insertPointCloud(cloud, origin, max_range, lazy_eval = false, discretize = true) + prune() and with
// ScanInserter on 1, 2 and 3 threads + finish() (and its cells cast on an empty tree of the same resolution, then
// applied, as the build's lanes do) must give the same leaves (key, depth, log-odds) and the same writeBinary bytes.
// Real-size scans of the example sites (the simulator's VLP-16 Hi-Res in the corridors, OS1-32 in the mine, whose
// tunnels have returns far beyond the 30 m range limit), onto an empty tree and onto a tree read back from a previous
// build's binary file (pruned nodes that the new scans expand).
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "radiomap/maps/octomap_insert.hpp"
#include "radiomap/sim/simulate.hpp"
#include "radiomap/sim/site.hpp"

namespace radiomap {
namespace {

struct Frame {
  std::vector<Eigen::Vector3f> points_map;
  Eigen::Vector3d origin;
};

std::vector<Frame> simulate_frames(const std::string& site_file, std::size_t first, std::size_t count,
                                   std::size_t step) {
  const sim::Site site = sim::load_site(std::string(RADIOMAP_SOURCE_DIR) + "/examples/sites/" + site_file);
  const sim::SiteSimulator simulator(site, 3);
  const sim::RunTracks tracks = simulator.tracks(0);
  std::vector<Frame> frames;
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t f = first + k * step;
    const StampedPose& pose = tracks.ground_truth.at(f);
    const LidarScan s = simulator.frame(0, pose, f);
    Frame fr;
    const Eigen::Isometry3f T = pose.T_map_robot.cast<float>();
    for (const auto& p : s.points) fr.points_map.push_back(T * p);
    fr.origin = pose.T_map_robot.translation();
    frames.push_back(std::move(fr));
  }
  return frames;
}

void insert_reference(octomap::OcTree& tree, const std::vector<Frame>& frames, double max_range) {
  for (const Frame& f : frames) {
    octomap::Pointcloud pc;
    for (const auto& p : f.points_map) pc.push_back(p.x(), p.y(), p.z());
    tree.insertPointCloud(pc,
                          octomap::point3d(static_cast<float>(f.origin.x()), static_cast<float>(f.origin.y()),
                                           static_cast<float>(f.origin.z())),
                          max_range, false, true);
  }
  tree.prune();
}

void insert_ours(octomap::OcTree& tree, const std::vector<Frame>& frames, double max_range, int threads) {
  maps::ScanInserter inserter(threads);
  for (const Frame& f : frames) inserter.insert(tree, f.points_map, f.origin, max_range);
  maps::ScanInserter::finish(tree);
}

// As the build does it: the cells cast on an empty tree of the same resolution, then applied to the real one.
void insert_ours_split(octomap::OcTree& tree, const std::vector<Frame>& frames, double max_range) {
  maps::ScanInserter inserter(1);
  const octomap::OcTree key_tree(tree.getResolution());
  maps::ScanInserter::Cells cells;
  for (const Frame& f : frames) {
    inserter.cells(key_tree, f.points_map, f.origin, max_range, cells);
    maps::ScanInserter::apply(tree, cells);
  }
  maps::ScanInserter::finish(tree);
}

using Leaf = std::tuple<double, double, double, unsigned, float>;  // centre, depth, log-odds
std::vector<Leaf> leaves(const octomap::OcTree& tree) {
  std::vector<Leaf> out;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it)
    out.emplace_back(it.getX(), it.getY(), it.getZ(), it.getDepth(), it->getLogOdds());
  return out;
}

std::string binary(octomap::OcTree& tree) {
  std::stringstream s;
  EXPECT_TRUE(tree.writeBinary(s));
  return s.str();
}

void expect_same_as_octomap(const std::vector<Frame>& frames, double max_range, const std::string* previous_bt) {
  auto fresh = [&] {
    auto t = std::make_unique<octomap::OcTree>(0.2);
    if (previous_bt) {
      std::stringstream s(*previous_bt);
      EXPECT_TRUE(t->readBinary(s));
    }
    return t;
  };
  auto reference = fresh();
  insert_reference(*reference, frames, max_range);
  const std::vector<Leaf> ref_leaves = leaves(*reference);
  ASSERT_GT(ref_leaves.size(), 1000u);
  const std::size_t ref_nodes = reference->size();
  const std::string ref_bytes = binary(*reference);
  for (int threads : {1, 2, 3, 0}) {  // 0: cells() on an empty tree, then apply()
    SCOPED_TRACE("threads " + std::to_string(threads));
    auto ours = fresh();
    if (threads > 0)
      insert_ours(*ours, frames, max_range, threads);
    else
      insert_ours_split(*ours, frames, max_range);
    EXPECT_EQ(ours->size(), ref_nodes);
    const std::vector<Leaf> our_leaves = leaves(*ours);
    ASSERT_EQ(our_leaves.size(), ref_leaves.size());
    std::size_t differ = 0;
    for (std::size_t i = 0; i < ref_leaves.size(); ++i) differ += our_leaves[i] != ref_leaves[i];
    EXPECT_EQ(differ, 0u);
    EXPECT_TRUE(binary(*ours) == ref_bytes);
  }
}

TEST(ScanInserter, CorridorsScansGiveOctomapsOwnTree) {
  expect_same_as_octomap(simulate_frames("corridors.json", 300, 6, 15), 30.0, nullptr);
}

TEST(ScanInserter, MineScansBeyondTheRangeLimitGiveOctomapsOwnTree) {
  const auto frames = simulate_frames("mine.json", 500, 4, 20);
  std::size_t beyond = 0;
  for (const auto& f : frames)
    for (const auto& p : f.points_map) beyond += (p.cast<double>() - f.origin).norm() > 30.0;
  ASSERT_GT(beyond, 500u);  // the range limit is exercised
  expect_same_as_octomap(frames, 30.0, nullptr);
  expect_same_as_octomap(frames, -1.0, nullptr);  // no limit
}

TEST(ScanInserter, OntoAPreviousPrunedTreeGivesOctomapsOwnTree) {
  // A previous build's tree (pruned, maximum likelihood, as read back from a store's octomap.bt), then more scans
  // of the same place: the new rays expand pruned nodes.
  const auto before = simulate_frames("corridors.json", 300, 4, 15);
  octomap::OcTree previous(0.2);
  insert_reference(previous, before, 30.0);
  const std::string bt = binary(previous);
  expect_same_as_octomap(simulate_frames("corridors.json", 310, 4, 15), 30.0, &bt);
}

}  // namespace
}  // namespace radiomap
