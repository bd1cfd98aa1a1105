// OctoMap .bt files (issue 15): maps::check_octomap_file, run before OctoMap's own reader, must count nodes and leaves
// as OctoMap itself does (OcTree::readBinary is the reference) and refuse what OctoMap's writer never writes.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "common/test_util.hpp"
#include "radiomap/error.hpp"
#include "radiomap/maps/octomap_file.hpp"

namespace fs = std::filesystem;
using namespace radiomap;

namespace {

std::string write_bt(const std::string& name, std::size_t size, const std::string& data) {
  const fs::path& d = test_util::suite_dir("octomap");
  const std::string p = (d / name).string();
  std::ofstream(p, std::ios::binary) << "# Octomap OcTree binary file\nid OcTree\nsize " << size << "\nres 0.1\ndata\n"
                                     << data;
  return p;
}

std::string bytes(std::initializer_list<unsigned> b) {
  std::string s;
  for (unsigned v : b) s.push_back(static_cast<char>(v));
  return s;
}

}  // namespace

TEST(OctomapFile, CountsNodesAndLeavesAsOctoMapDoes) {
  // A real tree written by OctoMap, a tree pruned to its root (written as one node without children) and a root
  // with one occupied and one free leaf: the check's counts equal OctoMap's own reading of each file.
  octomap::OcTree real(0.1);
  for (int i = 0; i < 50; ++i) real.updateNode(octomap::point3d(0.05f * i, 0.3f, -0.2f * (i % 7)), i % 3 != 0);
  const fs::path real_path = test_util::suite_dir("octomap") / "real.ot";
  ASSERT_TRUE(real.writeBinary(real_path.string()));
  const std::vector<std::string> files = {real_path.string(), write_bt("root_only.bt", 1, bytes({0, 0})),
                                          write_bt("two_leaves.bt", 3, bytes({0x01 | (0x02 << 2), 0}))};
  for (const auto& f : files) {
    const maps::OctomapFileInfo info = maps::check_octomap_file(f);
    octomap::OcTree tree(0.1);
    ASSERT_TRUE(tree.readBinary(f)) << f;
    EXPECT_EQ(info.nodes, tree.size()) << f;
    EXPECT_EQ(info.leaves, tree.getNumLeafNodes()) << f;
  }
  fs::remove(real_path);
}

TEST(OctomapFile, AnInnerNodeWithoutChildrenIsRefused) {
  // Found by the store_octomap fuzz target: a child marked "has children" (code 11) whose own child bytes are zero.
  // OctoMap's writer never writes that (and then counts that node as a leaf, the check as an inner node).
  const std::string f = write_bt("empty_inner.bt", 2, bytes({0x03, 0x00, 0x00, 0x00}));
  EXPECT_THROW(maps::check_octomap_file(f), InputError);
  // A node count that does not fit OctoMap's unsigned int is refused by name.
  const std::string big = write_bt("big.bt", 4294967297ull, bytes({0, 0}));
  try {
    maps::check_octomap_file(big);
    FAIL() << "accepted a size of 2^32 + 1";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("size"), std::string::npos) << e.what();
  }
}

TEST(OctomapFile, AHeaderWithoutItsIdIsRefusedAsOctoMapRefusesIt) {
  // Found by the store_octomap fuzz target (round 5): the id line commented out ("#id OcTree"); the check passed
  // the file, OctoMap's reader refuses it ("ID not set").
  const fs::path p = test_util::suite_dir("octomap") / "no_id.bt";
  std::ofstream(p, std::ios::binary) << "# Octomap OcTree binary file\n#id OcTree\nsize 1\nres 0.1\ndata\n"
                                     << bytes({0, 0});
  octomap::OcTree tree(0.1);
  EXPECT_FALSE(tree.readBinary(p.string()));  // the reference
  try {
    maps::check_octomap_file(p.string());
    FAIL() << "accepted a header without its id";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'id OcTree'"), std::string::npos) << e.what();
  }
}
