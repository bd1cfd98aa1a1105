#include "radiomap/io/ilc.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "radiomap/error.hpp"
#include "radiomap/io/text.hpp"

namespace radiomap::io {

int channel_of_frequency(int freq_mhz) {
  if (freq_mhz == 2484) return 14;
  if (freq_mhz >= 2412 && freq_mhz <= 2472 && (freq_mhz - 2407) % 5 == 0) return (freq_mhz - 2407) / 5;
  if (freq_mhz >= 5000 && freq_mhz <= 5900 && freq_mhz % 5 == 0) return (freq_mhz - 5000) / 5;
  if (freq_mhz >= 5955 && freq_mhz <= 7115 && (freq_mhz - 5950) % 5 == 0) return (freq_mhz - 5950) / 5;  // 6 GHz
  return 0;
}

int band_of_frequency(int freq_mhz) {
  const int ch = channel_of_frequency(freq_mhz);
  if (ch == 0) return 0;
  if (freq_mhz <= 2484) return 2;
  if (freq_mhz <= 5900) return 5;
  return 6;
}

IlcPath read_ilc_path(const std::string& path, double max_age_s, bool read_ble) {
  const auto lines = read_lines(path);
  IlcPath out;
  std::map<long long, std::vector<std::pair<double, double>>> waypoints;  // unix_ms -> positions (merged)
  std::map<long long, WifiScan> scans;                                    // unix_ms -> scan
  std::map<long long, std::vector<int>> freqs;                            // unix_ms -> freq_MHz per reading
  bool any_record = false;
  for (std::size_t n = 0; n < lines.size(); ++n) {
    const std::size_t ln = n + 1;
    const std::string& line = lines[n];
    if (line.empty() || line[0] == '#') continue;
    const auto f = split_char(line, '\t');
    if (f.size() < 2) throw InputError(path, ln, "", "expected tab-separated 'unix_ms<TAB>TYPE_...' fields");
    if (f[1] == "TYPE_WAYPOINT") {
      if (f.size() < 4) throw InputError(path, ln, "", "TYPE_WAYPOINT needs 'unix_ms TYPE_WAYPOINT x y'");
      const long long t = parse_int(f[0], path, ln, "unix_ms");
      const double x = parse_double(f[2], path, ln, "x");
      const double y = parse_double(f[3], path, ln, "y");
      waypoints[t].emplace_back(x, y);
      any_record = true;
    } else if (f[1] == "TYPE_WIFI") {
      if (f.size() < 7)
        throw InputError(path, ln, "",
                         "TYPE_WIFI needs 'unix_ms TYPE_WIFI ssid bssid rssi freq_MHz last_seen_unix_ms', found " +
                             std::to_string(f.size()) + " fields");
      const long long t = parse_int(f[0], path, ln, "unix_ms");
      ApReading r;
      r.ssid = f[2];
      if (!parse_mac(f[3], r.mac)) throw InputError(path, ln, "bssid", "not a MAC address ('" + f[3] + "')");
      const long long rssi = parse_int(f[4], path, ln, "rssi");
      if (rssi < -127 || rssi > 0) throw InputError(path, ln, "rssi", "out of range [-127, 0] (" + f[4] + ")");
      r.rssi_dbm = static_cast<int>(rssi);
      const long long freq = parse_int(f[5], path, ln, "freq_MHz");
      r.channel = channel_of_frequency(static_cast<int>(freq));
      const long long last_seen = parse_int(f[6], path, ln, "last_seen_unix_ms");
      any_record = true;
      WifiScan& scan = scans[t];
      std::vector<int>& scan_freq = freqs[t];
      scan.stamp = static_cast<double>(t) / 1000.0;
      if (max_age_s >= 0 && static_cast<double>(t - last_seen) > max_age_s * 1000.0) {
        ++out.stale_dropped;
        continue;
      }
      // A BSSID listed twice in one scan keeps its strongest reading.
      auto it =
          std::find_if(scan.readings.begin(), scan.readings.end(), [&](const ApReading& a) { return a.mac == r.mac; });
      if (it == scan.readings.end()) {
        scan.readings.push_back(std::move(r));
        scan_freq.push_back(static_cast<int>(freq));
      } else if (r.rssi_dbm > it->rssi_dbm) {
        scan_freq[static_cast<std::size_t>(it - scan.readings.begin())] = static_cast<int>(freq);
        *it = std::move(r);
      }
    } else if (read_ble && (f[1] == "TYPE_BLUE" || f[1] == "TYPE_BEACON")) {
      const bool beacon = f[1] == "TYPE_BEACON";
      const std::size_t need = beacon ? 9 : 5, mac_at = beacon ? 8 : 3, rssi_at = beacon ? 6 : 4;
      if (f.size() < need)
        throw InputError(path, ln, "",
                         beacon ? "TYPE_BEACON needs 'unix_ms TYPE_BEACON uuid major minor tx_power rssi distance "
                                  "mac', found " +
                                      std::to_string(f.size()) + " fields"
                                : "TYPE_BLUE needs 'unix_ms TYPE_BLUE name mac rssi', found " +
                                      std::to_string(f.size()) + " fields");
      BleRecord b;
      b.stamp = static_cast<double>(parse_int(f[0], path, ln, "unix_ms")) / 1000.0;
      if (!parse_mac(f[mac_at], b.mac)) throw InputError(path, ln, "mac", "not a MAC address ('" + f[mac_at] + "')");
      const long long rssi = parse_int(f[rssi_at], path, ln, "rssi");
      if (rssi < -127 || rssi > 0) throw InputError(path, ln, "rssi", "out of range [-127, 0] (" + f[rssi_at] + ")");
      b.rssi_dbm = static_cast<int>(rssi);
      if (!beacon) b.name = f[2];
      out.ble.push_back(std::move(b));
    }
    // Other record types (sensors; Bluetooth unless read_ble) are not used.
  }
  std::stable_sort(out.ble.begin(), out.ble.end(),
                   [](const BleRecord& a, const BleRecord& b) { return a.stamp < b.stamp; });
  if (!any_record) throw InputError(path, "no TYPE_WAYPOINT or TYPE_WIFI record in the file");
  for (const auto& [t, pts] : waypoints) {
    StampedPose p;
    p.stamp = static_cast<double>(t) / 1000.0;
    double x = 0, y = 0;
    for (const auto& [px, py] : pts) {
      x += px;
      y += py;
    }
    p.T_map_robot.translation() = Eigen::Vector3d(x / pts.size(), y / pts.size(), 0.0);
    out.waypoints.push_back(p);
  }
  for (auto& [t, scan] : scans)
    if (!scan.readings.empty()) {
      out.scans.push_back(std::move(scan));
      out.freq_mhz.push_back(std::move(freqs[t]));
    }
  return out;
}

std::size_t add_ble_readings(std::vector<WifiScan>& scans, const std::vector<BleRecord>& ble, double window_s) {
  if (!std::isfinite(window_s)) throw UsageError("add_ble_readings: window_s must be finite");
  if (window_s <= 0) return 0;
  for (std::size_t i = 1; i < ble.size(); ++i)
    if (ble[i].stamp < ble[i - 1].stamp) throw UsageError("add_ble_readings: the records are not sorted by stamp");
  std::size_t added = 0;
  for (WifiScan& scan : scans) {
    // (stamp - window_s, stamp]: the first record after the window's start up to the last one at the stamp.
    const auto not_after = [](const BleRecord& b, double t) { return b.stamp <= t; };
    const auto lo = std::lower_bound(ble.begin(), ble.end(), scan.stamp - window_s, not_after);
    const auto hi = std::lower_bound(lo, ble.end(), scan.stamp, not_after);
    std::map<Mac, const BleRecord*> strongest;
    for (auto it = lo; it != hi; ++it) {
      const BleRecord*& s = strongest[it->mac];
      if (s == nullptr || it->rssi_dbm > s->rssi_dbm) s = &*it;
    }
    for (const auto& [mac, b] : strongest) {
      const Mac m = mac;  // (a structured binding cannot be captured in C++17)
      if (std::any_of(scan.readings.begin(), scan.readings.end(), [m](const ApReading& a) { return a.mac == m; }))
        continue;
      ApReading r;
      r.mac = mac;
      r.ssid = b->name;
      r.rssi_dbm = b->rssi_dbm;
      r.channel = 0;
      scan.readings.push_back(std::move(r));
      ++added;
    }
  }
  return added;
}

}  // namespace radiomap::io
