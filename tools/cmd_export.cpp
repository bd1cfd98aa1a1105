// radiomap export: layers of a store in peer formats. Argument parsing only.
#include <cstdio>
#include <memory>

#include "cli.hpp"
#include "radiomap/error.hpp"
#include "radiomap/maps/export.hpp"
#include "radiomap/maps/store.hpp"

namespace radiomap::cli {

void register_export(CLI::App& app, Registry& reg) {
  auto* sub = app.add_subcommand("export",
                                 "Export a store's layers: the radio layer as WiGLE CSV (wigle) or as a "
                                 "UJIIndoorLoc-style matrix (uji: one column per AP, +100 = not heard), the map "
                                 "cloud as PLY (ply).");
  struct Opts {
    std::string store, format, out;
    double lat = 0, lon = 0;
  };
  auto o = std::make_shared<Opts>();
  sub->add_option("store", o->store, "The store directory")->required();
  sub->add_option("--format", o->format, "wigle, uji or ply")
      ->required()
      ->check(CLI::IsMember({"wigle", "uji", "ply"}));
  sub->add_option("--out", o->out, "Output file")->required();
  sub->add_option("--origin-lat", o->lat, "wigle: latitude of the map origin [deg]")->capture_default_str();
  sub->add_option("--origin-lon", o->lon, "wigle: longitude of the map origin [deg]")->capture_default_str();
  reg.add(sub, [o]() {
    const auto s = maps::Store::open(o->store);
    std::size_t n = 0;
    if (o->format == "wigle") {
      maps::GeoOrigin g;
      g.latitude_deg = o->lat;
      g.longitude_deg = o->lon;
      n = maps::export_wigle_csv(s, o->out, g);
      std::printf("%s: %zu WiGLE rows\n", o->out.c_str(), n);
    } else if (o->format == "uji") {
      n = maps::export_uji_matrix(s, o->out);
      std::printf("%s: %zu fingerprints x %zu APs (+ %s.waps.csv)\n", o->out.c_str(), n, s.aps().size(),
                  o->out.c_str());
    } else {
      n = maps::export_map_ply(s, o->out);
      std::printf("%s: %zu points\n", o->out.c_str(), n);
    }
    return kOk;
  });
}

}  // namespace radiomap::cli
