// ILC path files (waypoints + Wi-Fi + Bluetooth LE): io::read_ilc_path, with and without the stale-reading filter,
// and with the Bluetooth records attached to the scans (io::add_ble_readings).
#include "fuzz_common.hpp"
#include "radiomap/io/ilc.hpp"

namespace {
void read_with_bluetooth(const std::string& path) {
  radiomap::io::IlcPath p = radiomap::io::read_ilc_path(path, 2.0, true);
  radiomap::io::add_ble_readings(p.scans, p.ble, 10.0);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace radiomap;
  const std::string path = fuzz::scratch_file(fuzz::as_text(data, size), "path.txt");
  RADIOMAP_FUZZ_EXPECT_ONLY_RADIOMAP_ERRORS(io::read_ilc_path(path, 2.0));
  RADIOMAP_FUZZ_EXPECT_ONLY_RADIOMAP_ERRORS(io::read_ilc_path(path, -1.0));
  RADIOMAP_FUZZ_EXPECT_ONLY_RADIOMAP_ERRORS(read_with_bluetooth(path));
  return 0;
}
