// radiomap import ilc: an Indoor Location Competition 2.0 floor folder -> a map run and a query run (argument
// parsing only; io/ilc_import.hpp).
#include <cstdio>
#include <memory>

#include "cli.hpp"
#include "radiomap/io/ilc_import.hpp"
#include "radiomap/maps/build.hpp"

namespace radiomap::cli {

void register_import_ilc(CLI::App& import, Registry& reg) {
  auto* sub = import.add_subcommand(
      "ilc",
      "An Indoor Location Competition 2.0 floor folder (FLOOR/paths/*.txt: phone Wi-Fi scans and the surveyors' "
      "waypoints) -> two Wi-Fi-only runs, OUT/map (the radio map's walks: build it) and OUT/query (the query walks, "
      "with ground truth at each scan: eval against it). Walks are sorted by file name; walk i is a query walk when "
      "i % --query-every == 0 (the floor README's protocol). Page: docs/import.md.");
  struct Opts {
    std::string floor, out;
    io::IlcImportOptions o;
  };
  auto a = std::make_shared<Opts>();
  a->o.max_age_s = maps::BuildConfig{}.radio.ilc_max_age_s;  // the same records build keeps from ILC files
  a->o.ble_window_s = maps::BuildConfig{}.radio.ilc_ble_window_s;
  sub->add_option("FLOOR", a->floor, "The floor folder (holding paths/*.txt)")->required();
  sub->add_option("--out", a->out, "The folder to write (map/ and query/; must not exist unless --force)")->required();
  sub->add_option("--max-age", a->o.max_age_s,
                  "Drop records whose last_seen is older than their scan by more than this [s] (stale phone cache; "
                  "negative keeps all; the default is build's radio.ilc_max_age_s)")
      ->capture_default_str();
  sub->add_option("--ble-window", a->o.ble_window_s,
                  "Add to each Wi-Fi scan the Bluetooth LE advertisers the phone heard this long before it [s] "
                  "(TYPE_BLUE / TYPE_BEACON records, strongest reading per MAC, channel 0 in wifi.log); 0 = Wi-Fi "
                  "only (the default is build's radio.ilc_ble_window_s)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--query-every", a->o.query_every, "Walk i is a query walk when i % N == 0")
      ->check(CLI::Range(2, 1000000))
      ->capture_default_str();
  sub->add_flag("--force", a->o.force, "Replace the output folder if it exists");
  reg.add(sub, [a, &reg]() {
    io::IlcImportOptions o = a->o;
    o.progress = stderr_progress(reg);
    const io::IlcImportResult r = io::import_ilc_floor(a->floor, a->out, o);
    std::printf("imported %s (%zu walks) into %s\n", r.floor_dir.c_str(), r.walks, r.out_dir.c_str());
    for (const auto* run : {&r.map, &r.query})
      std::printf("  %-5s %4zu walks, %6zu Wi-Fi scans, %8zu records, %7zu BLE readings, %6zu waypoints\n",
                  run->name.c_str(), run->walks, run->scans, run->records, run->ble_readings, run->waypoints);
    std::printf(
        "  dropped: %zu stale records (last_seen > %.3g s before the scan), %zu records on another band, "
        "%zu scans outside their walk's waypoints\n",
        r.records_stale_dropped, o.max_age_s, r.records_other_band_dropped, r.scans_outside_waypoints);
    if (r.walks_without_wifi > 0 && !reg.quiet)
      say("note: " + std::to_string(r.walks_without_wifi) + " walks have no usable scan");
    return kOk;
  });
}

}  // namespace radiomap::cli
