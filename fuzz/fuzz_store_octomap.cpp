// Store layer octomap.bt, opened the way radiomap opens it: maps::check_octomap_file, then OctoMap's own
// OcTree::readBinary on what passed.
#include <octomap/OcTree.h>

#include "fuzz_common.hpp"
#include "radiomap/maps/octomap_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace radiomap;
  const std::string path = fuzz::scratch_file(fuzz::as_text(data, size), "octomap.bt");
  RADIOMAP_FUZZ_EXPECT_ONLY_RADIOMAP_ERRORS({
    const maps::OctomapFileInfo info = maps::check_octomap_file(path);
    octomap::OcTree tree(0.1);
    if (!tree.readBinary(path)) std::abort();  // the check passed it: OctoMap must read it
    if (tree.size() != info.nodes || tree.getNumLeafNodes() != info.leaves) std::abort();
  });
  return 0;
}
