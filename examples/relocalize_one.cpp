// Load a store and answer one query through the library (no command line parsing beyond argv).
//   relocalize_one STORE SCAN.pcd WIFI.log
#include <cstdio>

#include "radiomap/eval/eval_json.hpp"
#include "radiomap/eval/store_binding.hpp"
#include "radiomap/io/cloud.hpp"
#include "radiomap/io/esp32_log.hpp"
#include "radiomap/maps/store.hpp"
#include "radiomap/reloc/relocalizer.hpp"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: relocalize_one STORE SCAN WIFI_LOG\n");
    return 2;
  }
  try {
    const auto store = radiomap::maps::Store::open(argv[1]);
    const radiomap::reloc::Relocalizer engine(radiomap::eval::map_data_from_store(store), {});
    const auto result = engine.query(radiomap::io::read_scan(argv[2]), radiomap::io::read_esp32_log(argv[3]).front());
    std::printf("%s\n", radiomap::eval::query_to_json(result).c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "relocalize_one: error: %s\n", e.what());
    return 3;
  }
  return 0;
}
