#pragma once
/// @file wigle.hpp
/// WiGLE CSV (the WiGLE WiFi Wardriving app's export, "WigleWifi-1.4" and later):
///
///     WigleWifi-1.4,appRelease=2.26,model=Pixel 3,release=9,device=blueline,display=...,board=...,brand=google
///     MAC,SSID,AuthMode,FirstSeen,Channel,RSSI,CurrentLatitude,CurrentLongitude,AltitudeMeters,AccuracyMeters,Type
///     f8:1a:67:12:34:56,home-net,[WPA2-PSK-CCMP][ESS],2019-11-20 05:59:01,6,-61,30.1,120.1,12.0,5.0,WIFI
///
/// - Fields follow RFC 4180 (a field with ',' or '"' is double-quoted; '"' doubled). Columns are found by their
///   header names, so later versions' extra columns (Frequency, RCOIs, MfgrId) are accepted.
/// - FirstSeen is "YYYY-MM-DD HH:MM:SS", read as UTC; whole seconds.
/// - Rows whose Type is another radio of WiGLE's (BT, BLE, GSM, CDMA, WCDMA, LTE, NR) are skipped and counted; so
///   are rows of an empty MAC. A Type WiGLE does not write (a junk row) is an error naming the line.
/// - For survey input there is no scan counter: rows with the same FirstSeen second form one scan (a MAC seen
///   twice in one second keeps its strongest RSSI).
#include <string>
#include <vector>

#include "radiomap/types.hpp"

namespace radiomap::io {

struct WigleRow {
  ApReading reading;
  std::string auth_mode = "[ESS]";  ///< e.g. "[WPA2-PSK-CCMP][ESS]"
  double first_seen_unix = 0.0;     ///< [s] UTC, whole seconds in the file
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
  double altitude_m = 0.0;
  double accuracy_m = 0.0;
  std::string type = "WIFI";
};

struct WigleStats {
  std::size_t rows = 0;          ///< data rows read
  std::size_t skipped_rows = 0;  ///< rows of another radio type or without a MAC (not Wi-Fi readings)
};

/// Reads every row (all types but rows without a MAC, which are counted in `stats`). Throws InputError (file, line,
/// field) on a missing header, a missing column, an unknown Type, a malformed MAC / number / date in a WIFI row, or
/// a file without a WIFI row.
std::vector<WigleRow> read_wigle_rows(const std::string& path, WigleStats* stats = nullptr);

/// Reads a WiGLE CSV into scans grouped by FirstSeen (WIFI rows only), sorted by stamp.
std::vector<WifiScan> read_wigle_csv(const std::string& path, WigleStats* stats = nullptr);
/// Writes a WiGLE 1.4 CSV (pre-header with appRelease=radiomap-<version>). Throws IoError.
void write_wigle_csv(const std::string& path, const std::vector<WigleRow>& rows);

/// "YYYY-MM-DD HH:MM:SS" (UTC) <-> unix seconds (fraction dropped when formatting). parse returns false on error.
std::string format_utc(double unix_s);
bool parse_utc(const std::string& text, double& unix_s);

/// Splits one CSV line per RFC 4180 (quoted fields, "" = '"'); returns false on an unterminated quote.
bool split_csv(const std::string& line, std::vector<std::string>& fields);
/// Quotes a CSV field when it contains ',', '"', '\n' or leading/trailing spaces.
std::string csv_field(const std::string& text);

}  // namespace radiomap::io
