#pragma once
/// @file export.hpp
/// `radiomap export`: the radio layer as WiGLE CSV or as a UJIIndoorLoc-style matrix, the map cloud as PLY.
/// Every export is written to a temporary name and renamed into place (nothing partial on failure).
#include <string>

#include "radiomap/maps/store.hpp"

namespace radiomap::maps {

/// Where the map frame sits on the globe, for formats that want latitude/longitude (WiGLE). The map is placed
/// on a local tangent plane at the origin: x east, y north (equirectangular, Earth radius 6378137 m).
struct GeoOrigin {
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
  double altitude_m = 0.0;
};

/// One WiGLE row per (fingerprint, AP reading), FirstSeen = the fingerprint's stamp as UTC unix seconds,
/// position from the fingerprint. Returns the rows written.
std::size_t export_wigle_csv(const Store& store, const std::string& path, const GeoOrigin& origin = {});

/// UJIIndoorLoc-style matrix: header "WAP001..WAPnnn,X_M,Y_M,Z_M,SESSION,TIMESTAMP", one row per fingerprint,
/// one column per AP of the inventory (aps() order = ascending MAC), RSSI [dBm] or +100 when not heard.
/// A second file `<path>.waps.csv` maps each WAPnnn column to its MAC and SSID. Returns the rows written.
std::size_t export_uji_matrix(const Store& store, const std::string& path);

/// The map cloud (map frame, metres) as a binary little-endian PLY. Returns the points written.
std::size_t export_map_ply(const Store& store, const std::string& path);

}  // namespace radiomap::maps
