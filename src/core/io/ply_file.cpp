// The PLY format without PCL: a strict reader of the vertex element (ply_file.hpp).
#include "radiomap/io/ply_file.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>

#include "radiomap/error.hpp"
#include "radiomap/io/text.hpp"

namespace radiomap::io {
namespace {

constexpr std::size_t kMaxHeaderBytes = 1u << 20;
constexpr std::size_t kMaxProperties = 4096;

struct Type {
  char kind = 0;  ///< 0 = unknown
  std::uint32_t size = 0;
};

Type type_of(const std::string& t) {
  if (t == "char" || t == "int8") return {'I', 1};
  if (t == "uchar" || t == "uint8") return {'U', 1};
  if (t == "short" || t == "int16") return {'I', 2};
  if (t == "ushort" || t == "uint16") return {'U', 2};
  if (t == "int" || t == "int32") return {'I', 4};
  if (t == "uint" || t == "uint32") return {'U', 4};
  if (t == "float" || t == "float32") return {'F', 4};
  if (t == "double" || t == "float64") return {'F', 8};
  return {};
}

struct Prop {
  std::string name;
  Type type;
  bool list = false;
  Type count_type;  ///< lists
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Prop> props;
};

bool parse_count(const std::string& s, std::uint64_t& out) {
  if (s.empty() || s.size() > 10 || s.find_first_not_of("0123456789") != std::string::npos) return false;
  out = std::strtoull(s.c_str(), nullptr, 10);
  return out <= 0xffffffffull;
}

/// A binary value of `t` at p (file byte order `big`) as the host's bytes into `out` (may be null), and as a double.
double load(const std::uint8_t* p, Type t, bool big, std::uint8_t* out) {
  std::uint8_t b[8];
  for (std::uint32_t i = 0; i < t.size; ++i) b[i] = big ? p[t.size - 1 - i] : p[i];
  if (out) std::memcpy(out, b, t.size);
  switch (t.kind) {
    case 'F':
      if (t.size == 4) {
        float v;
        std::memcpy(&v, b, 4);
        return v;
      } else {
        double v;
        std::memcpy(&v, b, 8);
        return v;
      }
    case 'I': {
      std::int64_t v = 0;
      if (t.size == 1) v = static_cast<std::int8_t>(b[0]);
      if (t.size == 2) {
        std::int16_t x;
        std::memcpy(&x, b, 2);
        v = x;
      }
      if (t.size == 4) {
        std::int32_t x;
        std::memcpy(&x, b, 4);
        v = x;
      }
      return static_cast<double>(v);
    }
    default: {
      std::uint64_t v = 0;
      std::memcpy(&v, b, t.size);  // little-endian host
      return static_cast<double>(v);
    }
  }
}

/// Parses an ASCII value of `t` into host bytes at `out` (may be null); false when it is not one.
bool parse_ascii(const std::string& s, Type t, std::uint8_t* out, double* value = nullptr) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  if (t.kind == 'F') {
    const double v = std::strtod(s.c_str(), &end);
    if (end != s.c_str() + s.size()) return false;
    if (errno == ERANGE && std::isinf(v)) return false;  // beyond double (1e400); "inf" itself is accepted
    if (t.size == 4 && std::isfinite(v) && std::fabs(v) > std::numeric_limits<float>::max()) return false;
    if (value) *value = v;
    if (out) {
      if (t.size == 4) {
        const float f = static_cast<float>(v);
        std::memcpy(out, &f, 4);
      } else {
        std::memcpy(out, &v, 8);
      }
    }
    return true;
  }
  if (s.find_first_not_of("+-0123456789") != std::string::npos) return false;
  if (t.kind == 'I') {
    const long long v = std::strtoll(s.c_str(), &end, 10);
    if (end != s.c_str() + s.size() || errno == ERANGE) return false;
    const long long lo = -(1ll << (8 * t.size - 1)), hi = (1ll << (8 * t.size - 1)) - 1;
    if (v < lo || v > hi) return false;
    if (value) *value = static_cast<double>(v);
    if (out) {
      const std::int64_t x = v;
      std::memcpy(out, &x, t.size);  // little-endian host: the low bytes
    }
    return true;
  }
  if (s[0] == '-') return false;
  const unsigned long long v = std::strtoull(s.c_str(), &end, 10);
  if (end != s.c_str() + s.size() || errno == ERANGE) return false;
  if (t.size < 8 && v > (1ull << (8 * t.size)) - 1) return false;
  if (value) *value = static_cast<double>(v);
  if (out) {
    const std::uint64_t x = v;
    std::memcpy(out, &x, t.size);
  }
  return true;
}

}  // namespace

PlyVertices parse_ply(std::string_view bytes, const std::string& source) {
  // ---- The header.
  std::size_t pos = 0, line_no = 0;
  auto next_line = [&](std::string& line) {
    const std::size_t nl = bytes.find('\n', pos);
    if (nl == std::string_view::npos || nl > kMaxHeaderBytes)
      throw InputError(source, "the header has no 'end_header' line within " + std::to_string(kMaxHeaderBytes) +
                                   " bytes: truncated or not a PLY file");
    line = std::string(bytes.substr(pos, nl - pos));
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos = nl + 1;
    ++line_no;
  };
  std::string line;
  if (bytes.substr(0, 4) != "ply\n" && bytes.substr(0, 5) != "ply\r\n")
    throw InputError(source, 1, "", "not a PLY file: the first line must be 'ply'");
  next_line(line);
  enum class Format { kNone, kAscii, kLittle, kBig } format = Format::kNone;
  std::vector<Element> elements;
  std::size_t total_props = 0;
  for (;;) {
    next_line(line);
    for (char c : line)
      if (static_cast<unsigned char>(c) < 0x20 && c != '\t')
        throw InputError(source, line_no, "", "a control character in the header");
    const std::vector<std::string> t = split_ws(line);
    if (t.empty()) throw InputError(source, line_no, "", "an empty header line");
    const std::string& key = t[0];
    if (key == "comment" || key == "obj_info") continue;
    if (key == "end_header") {
      if (t.size() != 1) throw InputError(source, line_no, "end_header", "unexpected words after it");
      break;
    }
    if (key == "format") {
      if (format != Format::kNone) throw InputError(source, line_no, "format", "given twice");
      if (!elements.empty()) throw InputError(source, line_no, "format", "must come before the elements");
      if (t.size() != 3 || t[2] != "1.0")
        throw InputError(source, line_no, "format",
                         "expected 'format ascii|binary_little_endian|binary_big_endian 1.0'");
      if (t[1] == "ascii")
        format = Format::kAscii;
      else if (t[1] == "binary_little_endian")
        format = Format::kLittle;
      else if (t[1] == "binary_big_endian")
        format = Format::kBig;
      else
        throw InputError(source, line_no, "format", "unknown format '" + t[1].substr(0, 40) + "'");
      continue;
    }
    if (format == Format::kNone)
      throw InputError(source, line_no, "format", "missing before '" + key.substr(0, 40) + "'");
    if (key == "element") {
      Element e;
      if (t.size() != 3) throw InputError(source, line_no, "element", "expected 'element NAME COUNT'");
      e.name = t[1];
      if (!parse_count(t[2], e.count))
        throw InputError(source, line_no, "element",
                         "count '" + t[2].substr(0, 40) + "' is not an integer in [0, 2^32)");
      for (const auto& o : elements)
        if (o.name == e.name) throw InputError(source, line_no, "element", "'" + e.name + "' declared twice");
      if (!elements.empty() && elements.back().props.empty() && elements.back().count > 0)
        throw InputError(source, line_no, "element", "element '" + elements.back().name + "' has rows but no property");
      elements.push_back(std::move(e));
      continue;
    }
    if (key == "property") {
      if (elements.empty()) throw InputError(source, line_no, "property", "before any element");
      Prop p;
      if (t.size() == 3) {
        p.type = type_of(t[1]);
        p.name = t[2];
      } else if (t.size() == 5 && t[1] == "list") {
        p.list = true;
        p.count_type = type_of(t[2]);
        p.type = type_of(t[3]);
        p.name = t[4];
        if (p.count_type.kind == 'F' || p.count_type.kind == 0)
          throw InputError(source, line_no, "property",
                           "a list's count type must be an integer type, not '" + t[2].substr(0, 40) + "'");
      } else {
        throw InputError(source, line_no, "property",
                         "expected 'property TYPE NAME' or 'property list COUNT_TYPE TYPE NAME'");
      }
      if (p.type.kind == 0)
        throw InputError(source, line_no, "property", "unknown type in '" + line.substr(0, 60) + "'");
      for (const auto& o : elements.back().props)
        if (o.name == p.name)
          throw InputError(source, line_no, "property",
                           "'" + p.name + "' declared twice in '" + elements.back().name + "'");
      if (++total_props > kMaxProperties) throw InputError(source, line_no, "property", "more than 4096 properties");
      elements.back().props.push_back(std::move(p));
      continue;
    }
    throw InputError(source, line_no, "", "unknown header line '" + line.substr(0, 40) + "'");
  }
  if (format == Format::kNone) throw InputError(source, "no 'format' line in the header");
  if (!elements.empty() && elements.back().props.empty() && elements.back().count > 0)
    throw InputError(source, "element '" + elements.back().name + "' has rows but no property");
  const Element* vertex = nullptr;
  for (const auto& e : elements)
    if (e.name == "vertex") vertex = &e;
  if (!vertex) throw InputError(source, "no 'element vertex' in the header");

  PlyVertices out;
  for (const auto& p : vertex->props)
    if (!p.list) {
      out.properties.push_back({p.name, p.type.kind, p.type.size, out.point_step});
      out.point_step += p.type.size;
    }
  out.count = vertex->count;
  const std::size_t body = bytes.size() - pos;

  // ---- The body.
  auto where = [&](const Element& e, std::uint64_t row) {
    return "element '" + e.name + "' row " + std::to_string(row + 1) + " of " + std::to_string(e.count);
  };
  if (format != Format::kAscii) {
    const bool big = format == Format::kBig;
    std::uint64_t min_bytes = 0;  // every row takes at least its scalars and list counts
    for (const auto& e : elements) {
      std::uint64_t row = 0;
      for (const auto& p : e.props) row += p.list ? p.count_type.size : p.type.size;
      min_bytes += e.count * row;  // < 2^32 x 4096 x 8: no overflow
    }
    if (min_bytes > body)
      throw InputError(source, "the body is " + std::to_string(body) + " bytes, the header announces at least " +
                                   std::to_string(min_bytes) + ": truncated file");
    out.data.resize(static_cast<std::size_t>(out.count * out.point_step));
    const auto* b = reinterpret_cast<const std::uint8_t*>(bytes.data());
    std::size_t at = pos;
    for (const auto& e : elements) {
      const bool is_vertex = &e == vertex;
      for (std::uint64_t r = 0; r < e.count; ++r) {
        std::uint8_t* dst = is_vertex ? out.data.data() + r * out.point_step : nullptr;
        for (const auto& p : e.props) {
          if (!p.list) {
            if (at + p.type.size > bytes.size()) throw InputError(source, where(e, r) + ": truncated file");
            load(b + at, p.type, big, dst);
            if (dst) dst += p.type.size;
            at += p.type.size;
            continue;
          }
          if (at + p.count_type.size > bytes.size()) throw InputError(source, where(e, r) + ": truncated file");
          const double n = load(b + at, p.count_type, big, nullptr);
          at += p.count_type.size;
          if (n < 0) throw InputError(source, where(e, r) + ": list '" + p.name + "' has a negative length");
          const double need = n * p.type.size;
          if (need > static_cast<double>(bytes.size() - at))
            throw InputError(source, where(e, r) + ": list '" + p.name + "' runs past the end of the file");
          at += static_cast<std::size_t>(need);
        }
      }
    }
    if (at != bytes.size())
      throw InputError(source, std::to_string(bytes.size() - at) + " bytes after the last element: trailing garbage");
    return out;
  }

  // ASCII: one row per line.
  std::uint64_t rows = 0;
  for (const auto& e : elements) rows += e.count;
  std::uint64_t lines = 0;
  for (std::size_t i = pos; i < bytes.size(); ++i) lines += bytes[i] == '\n' ? 1 : 0;
  if (body > 0 && bytes.back() != '\n') ++lines;
  if (rows > lines)
    throw InputError(source, "the body has " + std::to_string(lines) + " lines, the header announces " +
                                 std::to_string(rows) + " rows: truncated file");
  out.data.resize(static_cast<std::size_t>(out.count * out.point_step));
  auto body_line = [&](std::string& l) {
    while (pos < bytes.size()) {
      const std::size_t nl = bytes.find('\n', pos);
      const std::size_t end = nl == std::string_view::npos ? bytes.size() : nl;
      l = std::string(bytes.substr(pos, end - pos));
      pos = nl == std::string_view::npos ? bytes.size() : nl + 1;
      ++line_no;
      if (!l.empty() && l.back() == '\r') l.pop_back();
      if (l.find_first_not_of(" \t") != std::string::npos) return true;
    }
    return false;
  };
  for (const auto& e : elements) {
    const bool is_vertex = &e == vertex;
    for (std::uint64_t r = 0; r < e.count; ++r) {
      if (!body_line(line)) throw InputError(source, where(e, r) + ": missing (truncated file)");
      const std::vector<std::string> t = split_ws(line);
      std::size_t k = 0;
      std::uint8_t* dst = is_vertex ? out.data.data() + r * out.point_step : nullptr;
      for (const auto& p : e.props) {
        if (k >= t.size()) throw InputError(source, line_no, p.name, "missing (" + where(e, r) + ")");
        if (!p.list) {
          if (!parse_ascii(t[k], p.type, dst))
            throw InputError(source, line_no, p.name, "'" + t[k].substr(0, 40) + "' is not a value of its type");
          if (dst) dst += p.type.size;
          ++k;
          continue;
        }
        double n = 0;
        if (!parse_ascii(t[k], p.count_type, nullptr, &n) || n < 0)
          throw InputError(source, line_no, p.name, "'" + t[k].substr(0, 40) + "' is not a list length");
        ++k;
        if (n > static_cast<double>(t.size() - k))
          throw InputError(source, line_no, p.name, "the list announces more values than the line holds");
        for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j, ++k)
          if (!parse_ascii(t[k], p.type, nullptr))
            throw InputError(source, line_no, p.name, "'" + t[k].substr(0, 40) + "' is not a value of its type");
      }
      if (k != t.size())
        throw InputError(source, line_no, "",
                         std::to_string(t.size() - k) + " values more than " + where(e, r) + " has");
    }
  }
  if (body_line(line)) throw InputError(source, line_no, "", "data after the last element: trailing garbage");
  return out;
}

}  // namespace radiomap::io
