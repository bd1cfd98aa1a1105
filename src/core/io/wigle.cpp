#include "radiomap/io/wigle.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <map>

#include "radiomap/error.hpp"
#include "radiomap/io/file_writer.hpp"
#include "radiomap/io/text.hpp"
#include "radiomap/version.hpp"

namespace radiomap::io {

bool split_csv(const std::string& line, std::vector<std::string>& fields) {
  fields.clear();
  std::string cur;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"') {
        if (i + 1 < line.size() && line[i + 1] == '"') {
          cur += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        cur += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.push_back(std::move(cur));
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (quoted) return false;
  fields.push_back(std::move(cur));
  return true;
}

std::string csv_field(const std::string& text) {
  const bool needs = text.find_first_of(",\"\n\r") != std::string::npos ||
                     (!text.empty() && (text.front() == ' ' || text.back() == ' '));
  if (!needs) return text;
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string format_utc(double unix_s) {
  const std::time_t t = static_cast<std::time_t>(std::floor(unix_s));
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S", &tm);
  return buf;
}

bool parse_utc(const std::string& text, double& unix_s) {
  int Y, M, D, h, m, s;
  char tail;
  if (std::sscanf(text.c_str(), "%4d-%2d-%2d %2d:%2d:%2d%c", &Y, &M, &D, &h, &m, &s, &tail) != 6) return false;
  if (M < 1 || M > 12 || D < 1 || D > 31 || h < 0 || h > 23 || m < 0 || m > 59 || s < 0 || s > 60) return false;
  std::tm tm{};
  tm.tm_year = Y - 1900;
  tm.tm_mon = M - 1;
  tm.tm_mday = D;
  tm.tm_hour = h;
  tm.tm_min = m;
  tm.tm_sec = s;
  unix_s = static_cast<double>(timegm(&tm));
  return true;
}

std::vector<WigleRow> read_wigle_rows(const std::string& path, WigleStats* stats) {
  WigleStats st;
  const auto lines = read_lines(path);
  std::size_t n = 0;
  while (n < lines.size() && lines[n].empty()) ++n;
  if (n >= lines.size() || lines[n].rfind("WigleWifi-", 0) != 0)
    throw InputError(path, n + 1, "", "not a WiGLE CSV: the first line must start with 'WigleWifi-'");
  ++n;
  if (n >= lines.size()) throw InputError(path, n, "", "no column header line after the WigleWifi pre-header");
  std::vector<std::string> header;
  if (!split_csv(lines[n], header)) throw InputError(path, n + 1, "", "unterminated quote in the header");
  const std::size_t header_line = n + 1;
  auto col = [&](const std::string& name, bool required) -> int {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    if (required) throw InputError(path, header_line, name, "column missing from the header");
    return -1;
  };
  const int c_mac = col("MAC", true), c_ssid = col("SSID", true), c_auth = col("AuthMode", false),
            c_first = col("FirstSeen", true), c_ch = col("Channel", true), c_rssi = col("RSSI", true),
            c_lat = col("CurrentLatitude", false), c_lon = col("CurrentLongitude", false),
            c_alt = col("AltitudeMeters", false), c_acc = col("AccuracyMeters", false), c_type = col("Type", false);
  std::vector<WigleRow> rows;
  std::vector<std::string> f;
  bool any_wifi = false;
  for (++n; n < lines.size(); ++n) {
    const std::size_t ln = n + 1;
    if (lines[n].empty()) continue;
    ++st.rows;
    if (!split_csv(lines[n], f)) throw InputError(path, ln, "", "unterminated quoted field");
    if (f.size() < header.size())
      throw InputError(path, ln, "",
                       "expected " + std::to_string(header.size()) + " fields, found " + std::to_string(f.size()));
    WigleRow r;
    r.type = c_type >= 0 ? f[c_type] : "WIFI";
    if (r.type != "WIFI") {
      static const char* kOtherRadios[] = {"BT", "BLE", "GSM", "CDMA", "WCDMA", "LTE", "NR"};
      if (std::none_of(std::begin(kOtherRadios), std::end(kOtherRadios), [&](const char* t) { return r.type == t; }))
        throw InputError(path, ln, "Type",
                         "'" + r.type.substr(0, 40) + (r.type.size() > 40 ? "...'" : "'") +
                             " is not a WiGLE record type (WIFI, BT, BLE, GSM, CDMA, WCDMA, LTE, NR)");
      ++st.skipped_rows;
      rows.push_back(std::move(r));
      continue;
    }
    if (f[c_mac].empty()) {
      ++st.skipped_rows;
      continue;
    }
    if (!parse_mac(f[c_mac], r.reading.mac))
      throw InputError(path, ln, "MAC", "not a MAC address ('" + f[c_mac] + "')");
    r.reading.ssid = f[c_ssid];
    if (c_auth >= 0) r.auth_mode = f[c_auth];
    if (!parse_utc(f[c_first], r.first_seen_unix))
      throw InputError(path, ln, "FirstSeen", "not a date 'YYYY-MM-DD HH:MM:SS' ('" + f[c_first] + "')");
    r.reading.channel = static_cast<int>(parse_int(f[c_ch], path, ln, "Channel"));
    const long long rssi = parse_int(f[c_rssi], path, ln, "RSSI");
    if (rssi < -127 || rssi > 0) throw InputError(path, ln, "RSSI", "out of range [-127, 0] (" + f[c_rssi] + ")");
    r.reading.rssi_dbm = static_cast<int>(rssi);
    if (c_lat >= 0) r.latitude_deg = parse_double(f[c_lat], path, ln, "CurrentLatitude");
    if (c_lon >= 0) r.longitude_deg = parse_double(f[c_lon], path, ln, "CurrentLongitude");
    if (c_alt >= 0) r.altitude_m = parse_double(f[c_alt], path, ln, "AltitudeMeters");
    if (c_acc >= 0) r.accuracy_m = parse_double(f[c_acc], path, ln, "AccuracyMeters");
    any_wifi = true;
    rows.push_back(std::move(r));
  }
  if (!any_wifi) throw InputError(path, "no WIFI row in the file");
  if (stats) *stats = st;
  return rows;
}

std::vector<WifiScan> read_wigle_csv(const std::string& path, WigleStats* stats) {
  std::map<double, WifiScan> by_second;
  for (auto& r : read_wigle_rows(path, stats)) {
    if (r.type != "WIFI") continue;
    WifiScan& s = by_second[r.first_seen_unix];
    s.stamp = r.first_seen_unix;
    auto it =
        std::find_if(s.readings.begin(), s.readings.end(), [&](const ApReading& a) { return a.mac == r.reading.mac; });
    if (it == s.readings.end())
      s.readings.push_back(r.reading);
    else if (r.reading.rssi_dbm > it->rssi_dbm)
      *it = r.reading;
  }
  std::vector<WifiScan> out;
  for (auto& [t, s] : by_second) out.push_back(std::move(s));
  return out;
}

void write_wigle_csv(const std::string& path, const std::vector<WigleRow>& rows) {
  FileWriter f(path);
  f.printf(
      "WigleWifi-1.4,appRelease=radiomap-%s,model=radiomap,release=%s,device=radiomap,display=none,"
      "board=none,brand=radiomap\n",
      kVersion, kVersion);
  f.printf(
      "MAC,SSID,AuthMode,FirstSeen,Channel,RSSI,CurrentLatitude,CurrentLongitude,AltitudeMeters,"
      "AccuracyMeters,Type\n");
  for (const auto& r : rows) {
    f.printf("%s,%s,%s,%s,%d,%d,%.9f,%.9f,%.3f,%.3f,%s\n", format_mac(r.reading.mac).c_str(),
             csv_field(r.reading.ssid).c_str(), csv_field(r.auth_mode).c_str(), format_utc(r.first_seen_unix).c_str(),
             r.reading.channel, r.reading.rssi_dbm, r.latitude_deg, r.longitude_deg, r.altitude_m, r.accuracy_m,
             csv_field(r.type).c_str());
  }
  f.close();
}

}  // namespace radiomap::io
