// Store layer descriptors.npy (NumPy float32 (n, 128)): its reader, detail::read_descriptors_npy (maps/src/layers.hpp).
#include "fuzz_common.hpp"
#include "layers.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace radiomap;
  const std::string path = fuzz::scratch_file(fuzz::as_text(data, size), "descriptors.npy");
  RADIOMAP_FUZZ_EXPECT_ONLY_RADIOMAP_ERRORS(maps::detail::read_descriptors_npy(path));
  return 0;
}
