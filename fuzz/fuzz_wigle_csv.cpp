// WiGLE CSV exports: io::read_wigle_csv (and the rows beneath it).
#include "fuzz_common.hpp"
#include "radiomap/io/wigle.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace radiomap;
  const std::string path = fuzz::scratch_file(fuzz::as_text(data, size), "wigle.csv");
  io::WigleStats stats;
  RADIOMAP_FUZZ_EXPECT_ONLY_RADIOMAP_ERRORS(io::read_wigle_csv(path, &stats));
  return 0;
}
