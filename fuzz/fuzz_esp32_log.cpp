// ESP32 Wi-Fi logs: io::read_esp32_log.
#include "fuzz_common.hpp"
#include "radiomap/io/esp32_log.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = radiomap::fuzz::scratch_file(radiomap::fuzz::as_text(data, size), "wifi.log");
  RADIOMAP_FUZZ_EXPECT_ONLY_RADIOMAP_ERRORS(radiomap::io::read_esp32_log(path));
  return 0;
}
