// KITTI poses and their times file: io::read_kitti_poses (strict and skipping) and io::read_times. The input is the
// poses file, a NUL byte, then the times file.
#include "fuzz_common.hpp"
#include "radiomap/io/kitti_poses.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace radiomap;
  const std::string_view in = fuzz::as_text(data, size);
  const std::size_t nul = in.find('\0');
  const std::string poses = fuzz::scratch_file(in.substr(0, nul), "poses.txt");
  const std::string times = fuzz::scratch_file(nul == std::string_view::npos ? "" : in.substr(nul + 1), "times.txt");
  RADIOMAP_FUZZ_EXPECT_ONLY_RADIOMAP_ERRORS(io::read_times(times));
  for (const bool skip : {false, true}) {
    std::size_t skipped = 0;
    RADIOMAP_FUZZ_EXPECT_ONLY_RADIOMAP_ERRORS(io::read_kitti_poses(poses, times, skip, &skipped));
  }
  return 0;
}
