// `radiomap check` thresholds: check::parse_thresholds.
#include "fuzz_common.hpp"
#include "radiomap/check/thresholds.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace radiomap;
  RADIOMAP_FUZZ_EXPECT_ONLY_RADIOMAP_ERRORS(
      check::parse_thresholds(std::string(fuzz::as_text(data, size)), "fuzz-thresholds.json"));
  return 0;
}
