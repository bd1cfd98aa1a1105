// Build configs (--config C.json) and the LiDAR-model JSON of run.json / the manifest: BuildConfig::from_json,
// its round trip, lidar_model_from_json.
#include "fuzz_common.hpp"
#include "radiomap/maps/build.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace radiomap;
  const std::string text(fuzz::as_text(data, size));
  RADIOMAP_FUZZ_EXPECT_ONLY_RADIOMAP_ERRORS({
    const maps::BuildConfig c = maps::BuildConfig::from_json(text, "fuzz-config.json");
    const std::string back = c.to_json();
    if (maps::BuildConfig::from_json(back, "round trip").to_json() != back) std::abort();  // to_json is a fixed point
  });
  RADIOMAP_FUZZ_EXPECT_ONLY_RADIOMAP_ERRORS(lidar_model_from_json(text, "fuzz-model.json"));
  return 0;
}
