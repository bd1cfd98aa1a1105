// KITTI Velodyne .bin scans: io::read_kitti_bin (and read_scan's .bin path).
#include "fuzz_common.hpp"
#include "radiomap/io/cloud.hpp"
#include "radiomap/io/kitti_bin.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace radiomap;
  const std::string path = fuzz::scratch_file(fuzz::as_text(data, size), "f.bin");
  RADIOMAP_FUZZ_EXPECT_ONLY_RADIOMAP_ERRORS(io::read_kitti_bin(path));
  io::CloudReadOptions opt;
  opt.allow_empty = true;
  RADIOMAP_FUZZ_EXPECT_ONLY_RADIOMAP_ERRORS(io::read_scan(path, opt));
  return 0;
}
