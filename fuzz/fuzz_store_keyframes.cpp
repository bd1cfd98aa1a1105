// Store layer keyframes.csv (keyframe poses): its reader, detail::read_keyframes_csv (maps/src/layers.hpp).
#include "fuzz_common.hpp"
#include "layers.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace radiomap;
  const std::string path = fuzz::scratch_file(fuzz::as_text(data, size), "keyframes.csv");
  RADIOMAP_FUZZ_EXPECT_ONLY_RADIOMAP_ERRORS(maps::detail::read_keyframes_csv(path));
  return 0;
}
