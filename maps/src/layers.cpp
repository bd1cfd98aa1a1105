#include "layers.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>

#include "radiomap/error.hpp"
#include "radiomap/io/esp32_log.hpp"
#include "radiomap/io/file_writer.hpp"
#include "radiomap/io/text.hpp"

namespace radiomap::maps::detail {
namespace {

/// Splits the first `n` comma-separated fields; the rest of the line (which may hold commas) is the last one.
std::vector<std::string> split_n(const std::string& line, std::size_t n, const std::string& path, std::size_t ln) {
  std::vector<std::string> f;
  std::size_t start = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t c = line.find(',', start);
    if (c == std::string::npos)
      throw InputError(path, ln, "", "expected " + std::to_string(n + 1) + " comma-separated fields");
    f.push_back(line.substr(start, c - start));
    start = c + 1;
  }
  f.push_back(line.substr(start));
  return f;
}

Mac mac_field(const std::string& s, const std::string& path, std::size_t ln) {
  Mac m = 0;
  if (!parse_mac(s, m)) throw InputError(path, ln, "mac", "not a MAC address ('" + s + "')");
  return m;
}

int int_field(const std::string& s, const std::string& path, std::size_t ln, const char* name) {
  return static_cast<int>(io::parse_int(s, path, ln, name));
}

const char* kKeyframesHeader = "id,session,stamp_s,x_m,y_m,z_m,qx,qy,qz,qw,cloud_file";
const char* kFingerprintsHeader = "fingerprint,session,stamp_s,x_m,y_m,z_m,mac,rssi_dbm,channel,ssid";
const char* kApsHeader = "mac,channel,times_heard,strongest_rssi_dbm,position_valid,x_m,y_m,z_m,sigma_m,ssid";

/// Lines of a layer file with its header line checked; returns (line number, text) of the data lines.
std::vector<std::pair<std::size_t, std::string>> data_lines(const std::string& path, const char* header) {
  const auto lines = io::read_lines(path);
  std::vector<std::pair<std::size_t, std::string>> out;
  bool seen_header = false;
  for (std::size_t n = 0; n < lines.size(); ++n) {
    if (lines[n].empty() || lines[n][0] == '#') continue;
    if (!seen_header) {
      if (lines[n] != header) throw InputError(path, n + 1, "", std::string("expected the header '") + header + "'");
      seen_header = true;
      continue;
    }
    out.emplace_back(n + 1, lines[n]);
  }
  if (!seen_header) throw InputError(path, std::string("no header line '") + header + "'");
  return out;
}

}  // namespace

std::string fmt(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

void write_text_file(const std::string& path, const std::string& text) { io::write_file(path, text); }

void write_keyframes_csv(const std::string& path, const std::vector<Keyframe>& keyframes) {
  std::string s = "# radiomap keyframes v1: T_map_robot per keyframe (metres, unit quaternion)\n";
  s += std::string(kKeyframesHeader) + "\n";
  for (const auto& k : keyframes) {
    const Eigen::Quaterniond q(k.T_map_robot.rotation());
    const Eigen::Vector3d t = k.T_map_robot.translation();
    s += std::to_string(k.id) + "," + std::to_string(k.session) + "," + fmt(k.stamp) + "," + fmt(t.x()) + "," +
         fmt(t.y()) + "," + fmt(t.z()) + "," + fmt(q.x()) + "," + fmt(q.y()) + "," + fmt(q.z()) + "," + fmt(q.w()) +
         "," + k.cloud_file + "\n";
  }
  write_text_file(path, s);
}

std::vector<Keyframe> read_keyframes_csv(const std::string& path) {
  std::vector<Keyframe> out;
  for (const auto& [ln, line] : data_lines(path, kKeyframesHeader)) {
    const auto f = split_n(line, 10, path, ln);
    Keyframe k;
    k.id = static_cast<std::uint32_t>(io::parse_int(f[0], path, ln, "id"));
    if (k.id != out.size()) throw InputError(path, ln, "id", "ids must be 0, 1, 2, ... in order");
    k.session = static_cast<std::uint32_t>(io::parse_int(f[1], path, ln, "session"));
    k.stamp = io::parse_double(f[2], path, ln, "stamp_s");
    const Eigen::Vector3d t(io::parse_double(f[3], path, ln, "x_m"), io::parse_double(f[4], path, ln, "y_m"),
                            io::parse_double(f[5], path, ln, "z_m"));
    Eigen::Quaterniond q(io::parse_double(f[9], path, ln, "qw"), io::parse_double(f[6], path, ln, "qx"),
                         io::parse_double(f[7], path, ln, "qy"), io::parse_double(f[8], path, ln, "qz"));
    if (std::abs(q.norm() - 1.0) > 1e-6) throw InputError(path, ln, "qx qy qz qw", "quaternion is not unit");
    // Normalised before it becomes a matrix: a quaternion one ulp off unit gives a slightly non-orthonormal matrix,
    // whose quaternion is further off, and every `build --append` reads and rewrites this layer (the kill trials
    // found a store that no longer verified after 42 appends: norm 1 - 1.8e-6).
    q.normalize();
    k.T_map_robot.linear() = q.toRotationMatrix();
    k.T_map_robot.translation() = t;
    k.cloud_file = f[10];
    if (k.cloud_file.empty()) throw InputError(path, ln, "cloud_file", "empty");
    out.push_back(std::move(k));
  }
  return out;
}

void write_fingerprints_csv(const std::string& path, const std::vector<Fingerprint>& fingerprints) {
  std::string s =
      "# radiomap fingerprints v1: one row per (fingerprint, AP reading); ssid quoted as in the ESP32 log\n";
  s += std::string(kFingerprintsHeader) + "\n";
  for (std::size_t i = 0; i < fingerprints.size(); ++i) {
    const auto& fp = fingerprints[i];
    const std::string head = std::to_string(i) + "," + std::to_string(fp.session) + "," + fmt(fp.stamp) + "," +
                             fmt(fp.position_map.x()) + "," + fmt(fp.position_map.y()) + "," +
                             fmt(fp.position_map.z()) + ",";
    for (const auto& r : fp.readings)
      s += head + format_mac(r.mac) + "," + std::to_string(r.rssi_dbm) + "," + std::to_string(r.channel) + "," +
           io::quote_ssid(r.ssid) + "\n";
  }
  write_text_file(path, s);
}

std::vector<Fingerprint> read_fingerprints_csv(const std::string& path) {
  std::vector<Fingerprint> out;
  for (const auto& [ln, line] : data_lines(path, kFingerprintsHeader)) {
    const auto f = split_n(line, 9, path, ln);
    const long long idx = io::parse_int(f[0], path, ln, "fingerprint");
    if (idx == static_cast<long long>(out.size())) {
      Fingerprint fp;
      fp.session = static_cast<std::uint32_t>(io::parse_int(f[1], path, ln, "session"));
      fp.stamp = io::parse_double(f[2], path, ln, "stamp_s");
      fp.position_map =
          Eigen::Vector3d(io::parse_double(f[3], path, ln, "x_m"), io::parse_double(f[4], path, ln, "y_m"),
                          io::parse_double(f[5], path, ln, "z_m"));
      out.push_back(std::move(fp));
    } else if (idx != static_cast<long long>(out.size()) - 1) {
      throw InputError(path, ln, "fingerprint", "fingerprint indices must be contiguous and increasing");
    }
    ApReading r;
    r.mac = mac_field(f[6], path, ln);
    r.rssi_dbm = int_field(f[7], path, ln, "rssi_dbm");
    r.channel = int_field(f[8], path, ln, "channel");
    if (!io::unquote_ssid(f[9], r.ssid)) throw InputError(path, ln, "ssid", "not a quoted SSID");
    out.back().readings.push_back(std::move(r));
  }
  return out;
}

void write_aps_csv(const std::string& path, const std::vector<ApInfo>& aps) {
  std::string s = "# radiomap access points v1: position = RSSI-power-weighted centroid, sigma_m = weighted spread\n";
  s += std::string(kApsHeader) + "\n";
  for (const auto& a : aps)
    s += format_mac(a.mac) + "," + std::to_string(a.channel) + "," + std::to_string(a.times_heard) + "," +
         std::to_string(a.strongest_rssi_dbm) + "," + (a.position_valid ? "1" : "0") + "," + fmt(a.position_map.x()) +
         "," + fmt(a.position_map.y()) + "," + fmt(a.position_map.z()) + "," + fmt(a.position_sigma_m) + "," +
         io::quote_ssid(a.ssid) + "\n";
  write_text_file(path, s);
}

std::vector<ApInfo> read_aps_csv(const std::string& path) {
  std::vector<ApInfo> out;
  for (const auto& [ln, line] : data_lines(path, kApsHeader)) {
    const auto f = split_n(line, 9, path, ln);
    ApInfo a;
    a.mac = mac_field(f[0], path, ln);
    if (!out.empty() && !(a.mac > out.back().mac)) throw InputError(path, ln, "mac", "MACs must be increasing");
    a.channel = int_field(f[1], path, ln, "channel");
    a.times_heard = static_cast<std::uint32_t>(io::parse_int(f[2], path, ln, "times_heard"));
    a.strongest_rssi_dbm = int_field(f[3], path, ln, "strongest_rssi_dbm");
    if (f[4] != "0" && f[4] != "1") throw InputError(path, ln, "position_valid", "expected 0 or 1");
    a.position_valid = f[4] == "1";
    a.position_map = Eigen::Vector3d(io::parse_double(f[5], path, ln, "x_m"), io::parse_double(f[6], path, ln, "y_m"),
                                     io::parse_double(f[7], path, ln, "z_m"));
    a.position_sigma_m = io::parse_double(f[8], path, ln, "sigma_m");
    if (!io::unquote_ssid(f[9], a.ssid)) throw InputError(path, ln, "ssid", "not a quoted SSID");
    out.push_back(std::move(a));
  }
  return out;
}

namespace {

/// A NumPy .npy v1.0 '<f4' C-order (rows, cols) array: the header padded with spaces and '\n' to a multiple of 64.
std::string npy_header(std::size_t rows, std::size_t cols) {
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + std::to_string(rows) + ", " +
                       std::to_string(cols) + "), }";
  // Magic (6) + version (2) + header length (2) + header, padded with spaces and '\n' to a multiple of 64.
  const std::size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header += '\n';
  std::string s("\x93NUMPY\x01\x00", 8);
  const auto hl = static_cast<std::uint16_t>(header.size());
  s += static_cast<char>(hl & 0xff);
  s += static_cast<char>(hl >> 8);
  return s + header;
}

/// Reads a '<f4' C-order 2-D .npy into `out` (rows x cols, row-major); `expect_cols` 0 = any. Throws InputError.
std::size_t read_npy_f4(const std::string& path, std::size_t expect_cols, std::size_t& cols, std::vector<float>& out) {
  const std::string s = io::read_file(path);
  if (s.size() < 10 || s.compare(0, 8, std::string("\x93NUMPY\x01\x00", 8)) != 0)
    throw InputError(path, "not a NumPy .npy v1.0 file");
  const std::size_t hl =
      static_cast<unsigned char>(s[8]) | (static_cast<std::size_t>(static_cast<unsigned char>(s[9])) << 8);
  if (s.size() < 10 + hl) throw InputError(path, "truncated .npy header");
  const std::string header = s.substr(10, hl);
  if (header.find("'descr': '<f4'") == std::string::npos || header.find("'fortran_order': False") == std::string::npos)
    throw InputError(path, "expected a little-endian float32 C-order array");
  const std::size_t sp = header.find("'shape': (");
  if (sp == std::string::npos) throw InputError(path, "no shape in the .npy header");
  std::size_t rows = 0;
  cols = 0;
  if (std::sscanf(header.c_str() + sp, "'shape': (%zu, %zu)", &rows, &cols) != 2 ||
      (expect_cols != 0 && cols != expect_cols) || cols == 0)
    throw InputError(path, expect_cols != 0 ? "shape must be (n, " + std::to_string(expect_cols) + ")"
                                            : std::string("shape must be (n, m) with m > 0"));
  const std::size_t need = 10 + hl + rows * cols * sizeof(float);
  if (s.size() != need)
    throw InputError(path, "size " + std::to_string(s.size()) + " bytes, expected " + std::to_string(need));
  out.resize(rows * cols);
  std::memcpy(out.data(), s.data() + 10 + hl, rows * cols * sizeof(float));
  return rows;
}

}  // namespace

void write_descriptors_npy(const std::string& path, const std::vector<Descriptor>& descriptors) {
  std::string s = npy_header(descriptors.size(), 2 * kDescriptorDim);
  for (const auto& d : descriptors) {
    s.append(reinterpret_cast<const char*>(d.q.data()), sizeof(float) * kDescriptorDim);
    s.append(reinterpret_cast<const char*>(d.w.data()), sizeof(float) * kDescriptorDim);
  }
  write_text_file(path, s);
}

std::vector<Descriptor> read_descriptors_npy(const std::string& path) {
  std::size_t cols = 0;
  std::vector<float> v;
  const std::size_t rows = read_npy_f4(path, 2 * kDescriptorDim, cols, v);
  std::vector<Descriptor> out(rows);
  for (std::size_t i = 0; i < rows; ++i) {
    std::memcpy(out[i].q.data(), &v[i * cols], sizeof(float) * kDescriptorDim);
    std::memcpy(out[i].w.data(), &v[i * cols + kDescriptorDim], sizeof(float) * kDescriptorDim);
    if (!out[i].q.allFinite() || !out[i].w.allFinite())
      throw InputError(path, "descriptor " + std::to_string(i) + " has a non-finite value");
  }
  return out;
}

bool all_codes(const std::vector<Descriptor>& descriptors) {
  if (descriptors.empty() || descriptors.front().code.empty()) return false;
  for (const auto& d : descriptors)
    if (d.code.size() != descriptors.front().code.size()) return false;
  return true;
}

void write_descriptor_codes_npy(const std::string& path, const std::vector<Descriptor>& descriptors) {
  if (!all_codes(descriptors)) throw UsageError("internal: descriptor codes missing or of different lengths");
  const std::size_t cols = descriptors.front().code.size();
  std::string s = npy_header(descriptors.size(), cols);
  for (const auto& d : descriptors) s.append(reinterpret_cast<const char*>(d.code.data()), sizeof(float) * cols);
  write_text_file(path, s);
}

std::vector<std::vector<float>> read_descriptor_codes_npy(const std::string& path) {
  std::size_t cols = 0;
  std::vector<float> v;
  const std::size_t rows = read_npy_f4(path, 0, cols, v);
  std::vector<std::vector<float>> out(rows);
  for (std::size_t i = 0; i < rows; ++i) {
    const float* p = &v[i * cols];
    for (std::size_t k = 0; k < cols; ++k)
      if (!std::isfinite(p[k])) throw InputError(path, "code " + std::to_string(i) + " has a non-finite value");
    out[i].assign(p, p + cols);
  }
  return out;
}

}  // namespace radiomap::maps::detail
