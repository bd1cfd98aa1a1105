// PLY clouds: io::read_ply (PCL's PLY reader behind our checks).
#include "fuzz_common.hpp"
#include "radiomap/io/cloud.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace radiomap;
  const std::string path = fuzz::scratch_file(fuzz::as_text(data, size), "f.ply");
  io::CloudReadOptions opt;
  opt.allow_empty = true;
  RADIOMAP_FUZZ_EXPECT_ONLY_RADIOMAP_ERRORS(io::read_ply(path, opt));
  return 0;
}
