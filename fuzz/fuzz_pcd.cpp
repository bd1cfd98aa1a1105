// PCD (ascii, binary, binary_compressed): io::read_pcd (our header check, then PCL) and io::check_pcd_bytes.
#include "fuzz_common.hpp"
#include "radiomap/io/cloud.hpp"
#include "radiomap/io/pcd_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace radiomap;
  const std::string_view in = fuzz::as_text(data, size);
  RADIOMAP_FUZZ_EXPECT_ONLY_RADIOMAP_ERRORS(io::check_pcd_bytes(in, "fuzz.pcd"));
  const std::string path = fuzz::scratch_file(in, "f.pcd");
  io::CloudReadOptions opt;
  opt.allow_empty = true;
  RADIOMAP_FUZZ_EXPECT_ONLY_RADIOMAP_ERRORS(io::read_pcd(path, opt));
  return 0;
}
