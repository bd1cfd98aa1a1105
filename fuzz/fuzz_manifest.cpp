// manifest.json: Store::open and verify_store on the seed store (fuzz/make_seeds.cpp) with the input as its manifest.
// verify must never throw for a broken store (it reports it), and a store that verifies must open.
#include <filesystem>

#include "fuzz_common.hpp"
#include "radiomap/maps/store.hpp"
#include "radiomap/maps/verify.hpp"

namespace fs = std::filesystem;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace radiomap;
  static const fs::path store = [] {
    const fs::path d = fuzz::scratch_dir() / "store";
    fs::copy(RADIOMAP_FUZZ_SEED_STORE, d, fs::copy_options::recursive);
    return d;
  }();
  fuzz::scratch_file(fuzz::as_text(data, size), "store/manifest.json");
  const maps::VerifyResult v = maps::verify_store(store.string());
  if (v.ok) (void)maps::Store::open(store.string());  // verified: must open without throwing
  RADIOMAP_FUZZ_EXPECT_ONLY_RADIOMAP_ERRORS(maps::Store::open(store.string()));
  return 0;
}
