#include "radiomap/io/esp32_log.hpp"

#include <cstdio>
#include <unordered_set>

#include "radiomap/error.hpp"
#include "radiomap/io/file_writer.hpp"
#include "radiomap/io/text.hpp"

namespace radiomap::io {

std::string quote_ssid(const std::string& ssid) {
  std::string out = "\"";
  for (const char ch : ssid) {
    const auto c = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (c < 0x20 || c == 0x7f) {
      char buf[5];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

bool unquote_ssid(const std::string& quoted, std::string& out) {
  if (quoted.size() < 2 || quoted.front() != '"' || quoted.back() != '"') return false;
  out.clear();
  for (std::size_t i = 1; i + 1 < quoted.size(); ++i) {
    const char ch = quoted[i];
    if (ch == '"') return false;
    if (ch != '\\') {
      out += ch;
      continue;
    }
    if (i + 2 >= quoted.size()) return false;
    const char e = quoted[++i];
    if (e == '"' || e == '\\') {
      out += e;
    } else if (e == 'x' && i + 3 < quoted.size()) {
      const std::string hex = quoted.substr(i + 1, 2);
      char* end = nullptr;
      const long v = std::strtol(hex.c_str(), &end, 16);
      if (end != hex.c_str() + 2) return false;
      out += static_cast<char>(v);
      i += 2;
    } else {
      return false;
    }
  }
  return true;
}

namespace {
std::string fmt_time(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6f", t);
  return buf;
}
}  // namespace

std::vector<WifiScan> read_esp32_log(const std::string& path) {
  const auto lines = read_lines(path);
  std::vector<WifiScan> scans;
  std::vector<double> time_sum;
  long long current_scan = -1;
  double last_t = 0.0;
  std::unordered_set<Mac> macs_in_scan;
  for (std::size_t n = 0; n < lines.size(); ++n) {
    const std::size_t ln = n + 1;
    const std::string& line = lines[n];
    if (line.empty() || line[0] == '#') continue;
    // The SSID is the last field and may contain commas: split the first five commas only.
    std::vector<std::string> f;
    std::size_t start = 0;
    for (int k = 0; k < 5; ++k) {
      const std::size_t c = line.find(',', start);
      if (c == std::string::npos)
        throw InputError(path, ln, "", "expected 6 comma-separated fields 't_s,scan,mac,rssi_dbm,channel,ssid'");
      f.push_back(line.substr(start, c - start));
      start = c + 1;
    }
    f.push_back(line.substr(start));
    const double t = parse_double(f[0], path, ln, "t_s");
    const long long scan = parse_int(f[1], path, ln, "scan");
    ApReading r;
    if (!parse_mac(f[2], r.mac)) throw InputError(path, ln, "mac", "not a MAC address ('" + f[2] + "')");
    const long long rssi = parse_int(f[3], path, ln, "rssi_dbm");
    if (rssi < -127 || rssi > 0) throw InputError(path, ln, "rssi_dbm", "out of range [-127, 0] (" + f[3] + ")");
    r.rssi_dbm = static_cast<int>(rssi);
    const long long ch = parse_int(f[4], path, ln, "channel");
    if (!(ch == 0 || (ch >= 1 && ch <= 14) || (ch >= 32 && ch <= 177)))
      throw InputError(
          path, ln, "channel",
          "not a 2.4 GHz channel 1-14, a 5 GHz channel 32-177 or 0 (a Bluetooth LE advertiser) (" + f[4] + ")");
    r.channel = static_cast<int>(ch);
    if (!unquote_ssid(f[5], r.ssid)) throw InputError(path, ln, "ssid", "not a quoted SSID (" + f[5] + ")");
    if (scan < current_scan) throw InputError(path, ln, "scan", "scan counter decreases (" + f[1] + ")");
    // Wi-Fi logs are strict (docs/store.md): the survey clock never goes backwards.
    if (!scans.empty() && t < last_t)
      throw InputError(path, ln, "t_s", "time goes backwards (" + f[0] + " after " + fmt_time(last_t) + ")");
    last_t = t;
    if (scan != current_scan) {
      if (!scans.empty()) {
        scans.back().stamp = time_sum.back() / static_cast<double>(scans.back().readings.size());
        if (scans.size() >= 2 && !(scans.back().stamp > scans[scans.size() - 2].stamp))
          throw InputError(path, ln - 1, "t_s",
                           "scan " + std::to_string(current_scan) +
                               " is not later than the scan before it (mean time " + fmt_time(scans.back().stamp) +
                               ")");
      }
      scans.emplace_back();
      time_sum.push_back(0.0);
      macs_in_scan.clear();
      current_scan = scan;
    }
    if (!macs_in_scan.insert(r.mac).second)
      throw InputError(path, ln, "mac", "MAC " + f[2] + " repeated within scan " + f[1]);
    scans.back().readings.push_back(std::move(r));
    time_sum.back() += t;
  }
  if (scans.empty()) throw InputError(path, "no Wi-Fi record in the file");
  scans.back().stamp = time_sum.back() / static_cast<double>(scans.back().readings.size());
  if (scans.size() >= 2 && !(scans.back().stamp > scans[scans.size() - 2].stamp))
    throw InputError(
        path, "the last scan is not later than the scan before it (mean time " + fmt_time(scans.back().stamp) + ")");
  return scans;
}

void write_esp32_log(const std::string& path, const std::vector<WifiScan>& scans,
                     const std::vector<std::vector<double>>& record_stamps) {
  FileWriter f(path);
  f.printf("# radiomap-esp32-log v1\n# t_s,scan,mac,rssi_dbm,channel,ssid\n");
  for (std::size_t i = 0; i < scans.size(); ++i) {
    for (std::size_t j = 0; j < scans[i].readings.size(); ++j) {
      const auto& r = scans[i].readings[j];
      const double t = (i < record_stamps.size() && j < record_stamps[i].size()) ? record_stamps[i][j] : scans[i].stamp;
      f.printf("%.6f,%zu,%s,%d,%d,%s\n", t, i, format_mac(r.mac).c_str(), r.rssi_dbm, r.channel,
               quote_ssid(r.ssid).c_str());
    }
  }
  f.close();
}

}  // namespace radiomap::io
