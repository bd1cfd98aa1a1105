// The PCD format without PCL: the strict header / body check and PCL 1.13's binary layout (pcd_file.hpp).
#include "radiomap/io/pcd_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <limits>

#include "radiomap/error.hpp"
#include "radiomap/io/file_writer.hpp"
#include "radiomap/io/text.hpp"

namespace radiomap::io {
namespace {

constexpr std::uint64_t kMaxHeaderBytes = 1u << 20;
constexpr std::uint64_t kPages[] = {4096, 16384, 65536};
constexpr std::uint64_t kMaxLzfRatio = 100;

/// Random access to the file's bytes (a file through pread, or bytes in memory).
struct Source {
  std::uint64_t size = 0;
  std::function<std::string(std::uint64_t offset, std::uint64_t count)> read;
};

std::uint64_t round_up(std::uint64_t v, std::uint64_t page) { return (v + page - 1) / page * page; }

bool parse_u64(const std::string& s, std::uint64_t max, std::uint64_t& out) {
  if (s.empty() || s.size() > 20 || s.find_first_not_of("0123456789") != std::string::npos) return false;
  errno = 0;
  const unsigned long long v = std::strtoull(s.c_str(), nullptr, 10);
  if (errno == ERANGE || v > max) return false;
  out = v;
  return true;
}

bool parse_finite(const std::string& s, double& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  out = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && errno != ERANGE && std::isfinite(out);
}

/// One ASCII value of a field of type `type` and `size` bytes, as PCL's ASCII writer prints it.
bool valid_value(const std::string& s, char type, std::uint32_t size) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size()) return false;
  if (type == 'F') return true;  // "nan" (PCL's no-return points) and out-of-range values read as non-finite
  if (!std::isfinite(v) || v != std::floor(v)) return false;
  const double bits = 8.0 * size;
  const double lo = type == 'U' ? 0.0 : -std::ldexp(1.0, static_cast<int>(bits) - 1);
  const double hi =
      type == 'U' ? std::ldexp(1.0, static_cast<int>(bits)) - 1 : std::ldexp(1.0, static_cast<int>(bits) - 1) - 1;
  return v >= lo && v <= hi;
}

/// True for text made only of number characters, blanks and line breaks, with at least one line break: an ASCII
/// body. Binary floats of real points almost always hold a byte outside that set (0x00 in every small integer).
bool looks_like_ascii_numbers(const std::string& s) {
  bool newline = false;
  for (const char c : s) {
    if (c == '\n') {
      newline = true;
      continue;
    }
    if (!((c >= '0' && c <= '9') || c == '.' || c == '-' || c == '+' || c == 'e' || c == 'E' || c == ' ' || c == '\t' ||
          c == '\r' || c == 'n' || c == 'a' || c == 'i' || c == 'f'))
      return false;
  }
  return newline;
}

bool all_zero(const std::string& s) {
  for (const char c : s)
    if (c != 0) return false;
  return true;
}

/// The zero padding PCL leaves after `end` (exclusive) up to the file size, which must be one of `candidates`.
void check_tail(const Source& src, std::uint64_t end, const std::vector<std::uint64_t>& candidates,
                const std::string& name, const std::string& what) {
  if (src.size == end) return;
  if (src.size < end)
    throw InputError(name, "file is " + std::to_string(src.size) + " bytes, its header announces " +
                               std::to_string(end) + " (" + what + "): truncated PCD");
  for (const std::uint64_t c : candidates)
    if (c == src.size) {
      if (!all_zero(src.read(end, src.size - end)))
        throw InputError(name, std::to_string(src.size - end) + " bytes after the " + what +
                                   " are not the zero padding PCL writes: trailing garbage");
      return;
    }
  throw InputError(name, "file is " + std::to_string(src.size) + " bytes, but the header announces " +
                             std::to_string(end) + " (" + what +
                             ") and no padding PCL writes gives that size: truncated file, trailing garbage, or a "
                             "header that does not describe the body (POINTS, SIZE, COUNT or DATA)");
}

PcdLayout check(const Source& src, const std::string& name) {
  PcdLayout L;
  L.file_bytes = src.size;
  const std::string head = src.read(0, std::min<std::uint64_t>(src.size, kMaxHeaderBytes));
  std::size_t pos = 0, line_no = 0;
  bool seen_fields = false, seen_size = false, seen_type = false, seen_count = false, seen_width = false,
       seen_height = false, seen_points = false, seen_view = false, seen_version = false, seen_data = false;
  std::uint64_t points = 0;
  auto fail = [&](const std::string& field, const std::string& problem) -> void {
    throw InputError(name, line_no, field, problem);
  };
  auto once = [&](bool& seen, const std::string& key) {
    if (seen) fail(key, "appears twice in the header");
    seen = true;
  };
  while (!seen_data) {
    if (pos >= head.size()) {
      if (head.size() >= kMaxHeaderBytes)
        throw InputError(name,
                         "no DATA line in the first " + std::to_string(kMaxHeaderBytes) + " bytes: not a PCD file");
      throw InputError(name, line_no, "", "the header ends before its DATA line: not a PCD file, or truncated");
    }
    const std::size_t nl = head.find('\n', pos);
    const bool last = nl == std::string::npos;
    if (last && head.size() >= kMaxHeaderBytes) {
      pos = head.size();
      continue;
    }
    std::string_view line(head.data() + pos, (last ? head.size() : nl) - pos);
    pos = last ? head.size() : nl + 1;
    ++line_no;
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t')) line.remove_suffix(1);
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> t = split_ws(line);
    const std::string& key = t[0];
    const std::vector<std::string> v(t.begin() + 1, t.end());
    if (key == "VERSION") {
      once(seen_version, key);
      if (v.size() != 1 ||
          (v[0] != "0.7" && v[0] != ".7" && v[0] != "0.6" && v[0] != ".6" && v[0] != "0.5" && v[0] != ".5"))
        fail(key, "unsupported version (expected 0.5, 0.6 or 0.7)");
    } else if (key == "FIELDS" || key == "COLUMNS") {
      once(seen_fields, "FIELDS");
      if (v.empty()) fail(key, "no field");
      L.fields = v;
    } else if (key == "SIZE") {
      once(seen_size, key);
      for (const auto& s : v) {
        if (s != "1" && s != "2" && s != "4" && s != "8") fail(key, "'" + s + "' is not 1, 2, 4 or 8 bytes");
        L.sizes.push_back(static_cast<std::uint32_t>(s[0] - '0'));
      }
    } else if (key == "TYPE") {
      once(seen_type, key);
      for (const auto& s : v) {
        if (s != "F" && s != "I" && s != "U") fail(key, "'" + s + "' is not F, I or U");
        L.types.push_back(s[0]);
      }
    } else if (key == "COUNT") {
      once(seen_count, key);
      for (const auto& s : v) {
        std::uint64_t c = 0;
        if (!parse_u64(s, kMaxPointStep, c) || c == 0)
          fail(key, "'" + s + "' is not a count in [1, " + std::to_string(kMaxPointStep) + "]");
        L.counts.push_back(static_cast<std::uint32_t>(c));
      }
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      once(key == "WIDTH" ? seen_width : key == "HEIGHT" ? seen_height : seen_points, key);
      std::uint64_t n = 0;
      if (v.size() != 1 || !parse_u64(v[0], std::numeric_limits<std::uint32_t>::max(), n))
        fail(key, "expected one integer in [0, 4294967295]" + (v.empty() ? std::string() : " ('" + v[0] + "')"));
      (key == "WIDTH" ? L.width : key == "HEIGHT" ? L.height : points) = n;
    } else if (key == "VIEWPOINT") {
      once(seen_view, key);
      double d = 0;
      if (v.size() != 7) fail(key, "expected 7 numbers (tx ty tz qw qx qy qz)");
      for (const auto& s : v)
        if (!parse_finite(s, d)) fail(key, "'" + s + "' is not a finite number");
    } else if (key == "DATA") {
      once(seen_data, key);
      if (v.size() != 1) fail(key, "expected ascii, binary or binary_compressed");
      if (v[0] == "ascii")
        L.data = PcdLayout::Data::kAscii;
      else if (v[0] == "binary")
        L.data = PcdLayout::Data::kBinary;
      else if (v[0] == "binary_compressed")
        L.data = PcdLayout::Data::kBinaryCompressed;
      else
        fail(key, "'" + v[0] + "' is not ascii, binary or binary_compressed");
    } else {
      fail("", "unknown header line '" + key.substr(0, 40) +
                   "' (a PCD header has VERSION, FIELDS, SIZE, TYPE, COUNT, "
                   "WIDTH, HEIGHT, VIEWPOINT, POINTS and DATA)");
    }
  }
  L.data_offset = pos;
  if (!seen_fields) throw InputError(name, "no FIELDS line in the header");
  if (!seen_size) throw InputError(name, "no SIZE line in the header");
  if (!seen_type) throw InputError(name, "no TYPE line in the header");
  if (!seen_width) throw InputError(name, "no WIDTH line in the header");
  const std::size_t nf = L.fields.size();
  if (L.sizes.size() != nf || L.types.size() != nf)
    throw InputError(name, std::to_string(nf) + " FIELDS but " + std::to_string(L.sizes.size()) + " SIZE and " +
                               std::to_string(L.types.size()) + " TYPE entries");
  if (!seen_count) L.counts.assign(nf, 1);
  if (L.counts.size() != nf)
    throw InputError(name, std::to_string(nf) + " FIELDS but " + std::to_string(L.counts.size()) + " COUNT entries");
  std::uint64_t values = 0;
  for (std::size_t i = 0; i < nf; ++i) {
    if (L.types[i] == 'F' && L.sizes[i] != 4 && L.sizes[i] != 8)
      throw InputError(name, 0, L.fields[i], "TYPE F needs SIZE 4 or 8, not " + std::to_string(L.sizes[i]));
    L.point_step += static_cast<std::uint64_t>(L.sizes[i]) * L.counts[i];
    values += L.counts[i];
    if (L.point_step > kMaxPointStep)
      throw InputError(name, "a point takes more than " + std::to_string(kMaxPointStep) +
                                 " bytes (SIZE x COUNT summed over the fields)");
  }
  if (!seen_height) L.height = 1;
  if (L.height == 0 && L.width != 0) throw InputError(name, 0, "HEIGHT", "0 rows of a non-empty cloud");
  const std::uint64_t wh = L.width * L.height;  // < 2^64: both < 2^32
  if (seen_points && points != wh)
    throw InputError(name, 0, "POINTS", std::to_string(points) + " points, but WIDTH x HEIGHT = " + std::to_string(wh));
  L.points = wh;
  const std::uint64_t data_bytes = L.points * L.point_step;  // < 2^48
  const std::uint64_t body = src.size - L.data_offset;
  if (L.data == PcdLayout::Data::kBinary) {
    std::vector<std::uint64_t> padded;
    for (const std::uint64_t p : kPages) padded.push_back(round_up(L.data_offset, p) + data_bytes);
    check_tail(src, L.data_offset + data_bytes, padded, name,
               std::to_string(L.points) + " points of " + std::to_string(L.point_step) + " bytes");
    if (data_bytes >= 16 &&
        looks_like_ascii_numbers(src.read(L.data_offset, std::min<std::uint64_t>(data_bytes, 4096))))
      throw InputError(name,
                       "DATA binary, but the body is lines of ASCII numbers: the header's DATA line does not "
                       "describe the body (DATA ascii?)");
  } else if (L.data == PcdLayout::Data::kBinaryCompressed) {
    if (body < 8)
      throw InputError(name, "binary_compressed body of " + std::to_string(body) +
                                 " bytes: no room for its two sizes: truncated PCD");
    const std::string sizes = src.read(L.data_offset, 8);
    std::uint32_t compressed = 0, uncompressed = 0;
    std::memcpy(&compressed, sizes.data(), 4);
    std::memcpy(&uncompressed, sizes.data() + 4, 4);
    if (uncompressed != data_bytes)
      throw InputError(name, "binary_compressed body says " + std::to_string(uncompressed) +
                                 " bytes uncompressed, the header announces " + std::to_string(data_bytes) + " (" +
                                 std::to_string(L.points) + " points of " + std::to_string(L.point_step) + " bytes)");
    if (uncompressed > 0 && (compressed == 0 || uncompressed > kMaxLzfRatio * compressed))
      throw InputError(name, std::to_string(compressed) + " compressed bytes cannot hold " +
                                 std::to_string(uncompressed) + " (LZF reaches at most " +
                                 std::to_string(kMaxLzfRatio) + ":1)");
    const std::uint64_t end = L.data_offset + 8 + compressed;
    std::vector<std::uint64_t> padded;
    for (const std::uint64_t p : kPages) padded.push_back(round_up(end, p));
    check_tail(src, end, padded, name, std::to_string(compressed) + " compressed bytes");
  } else {
    // ASCII: each value takes at least two characters ("0 "), so a claim the body cannot hold fails before parsing.
    if (L.points > 0 && (body + 1) / 2 / L.points < values)
      throw InputError(name, "the ascii body has " + std::to_string(body) + " bytes, too few for " +
                                 std::to_string(L.points) + " points of " + std::to_string(values) + " values");
    std::vector<char> type_of;
    std::vector<std::uint32_t> size_of;
    for (std::size_t i = 0; i < nf; ++i)
      for (std::uint32_t k = 0; k < L.counts[i]; ++k) {
        type_of.push_back(L.types[i]);
        size_of.push_back(L.sizes[i]);
      }
    std::uint64_t offset = L.data_offset, rows = 0;
    std::size_t line = line_no;
    std::string carry;
    constexpr std::uint64_t kChunk = 1u << 20;
    auto take_line = [&](std::string_view text) {
      ++line;
      while (!text.empty() && (text.back() == '\r' || text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
      std::size_t first = 0;
      while (first < text.size() && (text[first] == ' ' || text[first] == '\t')) ++first;
      if (first == text.size() || text[first] == '#') return;
      const std::vector<std::string> t = split_ws(text);
      if (t.size() != type_of.size())
        throw InputError(name, line, "",
                         std::to_string(t.size()) + " values, the header announces " + std::to_string(type_of.size()) +
                             " per point");
      for (std::size_t k = 0; k < t.size(); ++k)
        if (!valid_value(t[k], type_of[k], size_of[k]))
          throw InputError(name, line, "",
                           "value " + std::to_string(k + 1) + " '" + t[k].substr(0, 40) + "' is not a " +
                               (type_of[k] == 'F' ? "number" : "integer of " + std::to_string(size_of[k]) + " bytes"));
      if (++rows > L.points)
        throw InputError(name, line, "", "more data lines than the header's " + std::to_string(L.points) + " POINTS");
    };
    while (offset < src.size) {
      const std::string chunk = src.read(offset, std::min(kChunk, src.size - offset));
      offset += chunk.size();
      std::size_t start = 0;
      for (;;) {
        const std::size_t nl = chunk.find('\n', start);
        if (nl == std::string::npos) break;
        if (carry.empty()) {
          take_line(std::string_view(chunk).substr(start, nl - start));
        } else {
          carry.append(chunk, start, nl - start);
          take_line(carry);
          carry.clear();
        }
        start = nl + 1;
      }
      carry.append(chunk, start, std::string::npos);
      if (carry.size() > kMaxPointStep * 64)
        throw InputError(name, line + 1, "",
                         "a data line longer than " + std::to_string(kMaxPointStep * 64) + " bytes");
    }
    if (!carry.empty()) take_line(carry);
    if (rows != L.points)
      throw InputError(name, std::to_string(rows) + " data lines, the header announces " + std::to_string(L.points) +
                                 " POINTS: truncated PCD");
  }
  return L;
}

}  // namespace

PcdLayout check_pcd_bytes(std::string_view bytes, const std::string& source) {
  Source src;
  src.size = bytes.size();
  src.read = [bytes](std::uint64_t offset, std::uint64_t count) {
    return std::string(bytes.substr(static_cast<std::size_t>(offset), static_cast<std::size_t>(count)));
  };
  return check(src, source);
}

PcdLayout check_pcd_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw InputError(path, "cannot open for reading: " + errno_text(errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  const off_t end = ::lseek(fd, 0, SEEK_END);
  if (end < 0) throw InputError(path, "cannot read: " + errno_text(errno));
  Source src;
  src.size = static_cast<std::uint64_t>(end);
  src.read = [fd, &path](std::uint64_t offset, std::uint64_t count) {
    std::string out(static_cast<std::size_t>(count), '\0');
    std::size_t done = 0;
    while (done < out.size()) {
      const ssize_t n = ::pread(fd, out.data() + done, out.size() - done, static_cast<off_t>(offset + done));
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) throw InputError(path, "cannot read: " + errno_text(errno));
      if (n == 0) throw InputError(path, "the file shrank while it was read");
      done += static_cast<std::size_t>(n);
    }
    return out;
  };
  return check(src, path);
}

}  // namespace radiomap::io
