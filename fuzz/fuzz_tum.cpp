// TUM trajectories: io::read_tum.
#include "fuzz_common.hpp"
#include "radiomap/io/tum.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = radiomap::fuzz::scratch_file(radiomap::fuzz::as_text(data, size), "t.tum");
  RADIOMAP_FUZZ_EXPECT_ONLY_RADIOMAP_ERRORS(radiomap::io::read_tum(path));
  return 0;
}
