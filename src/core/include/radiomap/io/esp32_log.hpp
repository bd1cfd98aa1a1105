#pragma once
/// @file esp32_log.hpp
/// radiomap's ESP32 serial log: what the paper's ESP32 scanner prints over USB serial, one AP record per line.
///
///     # radiomap-esp32-log v1
///     # t_s,scan,mac,rssi_dbm,channel,ssid
///     12.085000,0,02:4f:1a:00:00:07,-61,1,"corridor-net"
///     12.085000,0,02:4f:1a:00:00:09,-83,1,""
///
/// - `t_s`: seconds on the survey clock when the record's channel was scanned (the scan is ~1445 ms long).
/// - `scan`: the scan counter; consecutive records with the same counter form one scan (non-decreasing).
/// - `mac`: BSSID, "aa:bb:cc:dd:ee:ff". `rssi_dbm`: integer dBm in [-127, 0]. `channel`: 1-14 (2.4 GHz, what the
///   paper's ESP32 scans), 32-177 (5 GHz: dual-band scanners, phone scans brought in by `radiomap import ilc`) or
///   0: no Wi-Fi channel, a Bluetooth LE advertiser heard with the scan (its MAC; `radiomap import ilc` adds the
///   phone's, and an ESP32 scans BLE too). The engine takes it as one more transmitter of the radio layer.
/// - `ssid`: double-quoted; empty for a hidden network; '"' and '\' are escaped with '\', other bytes below
///   0x20 as \xHH.
/// Lines starting with '#' and blank lines are skipped. A scan's stamp is the mean of its record times.
#include <string>
#include <vector>

#include "radiomap/types.hpp"

namespace radiomap::io {

/// Reads a log into scans (in file order). Throws InputError naming file, line and field on any malformed
/// record, a decreasing scan counter, a record time earlier than the one before it, a scan whose stamp is not
/// after the previous scan's, a MAC repeated within one scan, or a file with no record.
std::vector<WifiScan> read_esp32_log(const std::string& path);

/// Writes scans; `record_stamps[i][j]` is the time of scans[i].readings[j] (empty: use the scan stamp).
void write_esp32_log(const std::string& path, const std::vector<WifiScan>& scans,
                     const std::vector<std::vector<double>>& record_stamps = {});

/// SSID quoting used by the log (exposed for tests and other writers).
std::string quote_ssid(const std::string& ssid);
/// Inverse of quote_ssid; returns false when `quoted` is not a valid quoted SSID.
bool unquote_ssid(const std::string& quoted, std::string& out);

}  // namespace radiomap::io
