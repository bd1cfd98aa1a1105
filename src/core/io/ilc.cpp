#include "radiomap/io/ilc.hpp"

#include <algorithm>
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

IlcPath read_ilc_path(const std::string& path, double max_age_s) {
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
    }
    // Other record types (TYPE_BEACON, sensors) are not used.
  }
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

}  // namespace radiomap::io
