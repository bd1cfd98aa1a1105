// Exports of the store's layers into peer formats (maps/export.hpp).
#include "radiomap/maps/export.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "layers.hpp"
#include "radiomap/error.hpp"
#include "radiomap/io/atomic_file.hpp"
#include "radiomap/io/cloud.hpp"
#include "radiomap/io/wigle.hpp"

namespace radiomap::maps {
namespace {

constexpr double kEarthRadiusM = 6378137.0;
constexpr double kDegPerRad = 57.29577951308232;

}  // namespace

std::size_t export_wigle_csv(const Store& store, const std::string& path, const GeoOrigin& origin) {
  std::vector<io::WigleRow> rows;
  const double lat0 = origin.latitude_deg / kDegPerRad;
  for (const auto& fp : store.fingerprints())
    for (const auto& r : fp.readings) {
      io::WigleRow w;
      w.reading = r;
      w.first_seen_unix = fp.stamp;
      w.latitude_deg = origin.latitude_deg + fp.position_map.y() / kEarthRadiusM * kDegPerRad;
      w.longitude_deg = origin.longitude_deg + fp.position_map.x() / (kEarthRadiusM * std::cos(lat0)) * kDegPerRad;
      w.altitude_m = origin.altitude_m + fp.position_map.z();
      w.accuracy_m = 1.0;
      if (r.channel == 0) {  // a Bluetooth LE advertiser (no Wi-Fi channel): WiGLE's BLE record
        w.type = "BLE";
        w.auth_mode = "Misc [LE]";
      }
      rows.push_back(std::move(w));
    }
  io::publish_file(path, [&](const std::string& tmp) { io::write_wigle_csv(tmp, rows); });
  return rows.size();
}

std::size_t export_uji_matrix(const Store& store, const std::string& path) {
  const auto& aps = store.aps();
  std::string s;
  for (std::size_t a = 0; a < aps.size(); ++a) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "WAP%03zu,", a + 1);
    s += buf;
  }
  s += "X_M,Y_M,Z_M,SESSION,TIMESTAMP\n";
  std::vector<int> row(aps.size());
  for (const auto& fp : store.fingerprints()) {
    std::fill(row.begin(), row.end(), 100);
    for (const auto& r : fp.readings) {
      const auto it = std::lower_bound(aps.begin(), aps.end(), r.mac, [](const ApInfo& a, Mac m) { return a.mac < m; });
      if (it != aps.end() && it->mac == r.mac) row[static_cast<std::size_t>(it - aps.begin())] = r.rssi_dbm;
    }
    for (const int v : row) s += std::to_string(v) + ",";
    s += detail::fmt(fp.position_map.x()) + "," + detail::fmt(fp.position_map.y()) + "," +
         detail::fmt(fp.position_map.z()) + "," + std::to_string(fp.session) + "," + detail::fmt(fp.stamp) + "\n";
  }
  std::string waps = "WAP,MAC,SSID,CHANNEL\n";
  for (std::size_t a = 0; a < aps.size(); ++a) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "WAP%03zu", a + 1);
    waps += std::string(buf) + "," + format_mac(aps[a].mac) + "," + io::csv_field(aps[a].ssid) + "," +
            std::to_string(aps[a].channel) + "\n";
  }
  io::write_file_atomic(path + ".waps.csv", waps);
  io::write_file_atomic(path, s);
  return store.fingerprints().size();
}

std::size_t export_map_ply(const Store& store, const std::string& path) {
  const auto points = store.load_map_cloud();
  io::publish_file(path, [&](const std::string& tmp) { io::write_ply_binary(tmp, points); });
  return points.size();
}

}  // namespace radiomap::maps
