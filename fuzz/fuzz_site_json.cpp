// Site files: sim::parse_site (every field and limit), then the wall geometry the simulator builds from a valid site.
#include "fuzz_common.hpp"
#include "radiomap/sim/geometry.hpp"
#include "radiomap/sim/site.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace radiomap;
  RADIOMAP_FUZZ_EXPECT_ONLY_RADIOMAP_ERRORS({
    const sim::Site site = sim::parse_site(std::string(fuzz::as_text(data, size)), "fuzz-site.json");
    (void)sim::build_geometry(site);
  });
  return 0;
}
