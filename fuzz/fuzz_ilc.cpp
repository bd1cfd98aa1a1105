// ILC path files (waypoints + Wi-Fi): io::read_ilc_path, with and without the stale-reading filter.
#include "fuzz_common.hpp"
#include "radiomap/io/ilc.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace radiomap;
  const std::string path = fuzz::scratch_file(fuzz::as_text(data, size), "path.txt");
  RADIOMAP_FUZZ_EXPECT_ONLY_RADIOMAP_ERRORS(io::read_ilc_path(path, 2.0));
  RADIOMAP_FUZZ_EXPECT_ONLY_RADIOMAP_ERRORS(io::read_ilc_path(path, -1.0));
  return 0;
}
