#include "radiomap/io/text.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "radiomap/error.hpp"

namespace radiomap::io {

std::vector<std::string> split_ws(std::string_view line) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
    if (j > i) out.emplace_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

std::vector<std::string> split_char(std::string_view line, char sep) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= line.size(); ++i) {
    if (i == line.size() || line[i] == sep) {
      out.emplace_back(line.substr(start, i - start));
      start = i + 1;
    }
  }
  return out;
}

double parse_double(const std::string& text, const std::string& file, std::size_t line, const std::string& field) {
  if (text.empty()) throw InputError(file, line, field, "empty, expected a number");
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size()) throw InputError(file, line, field, "not a number ('" + text + "')");
  if (!std::isfinite(v) || errno == ERANGE) throw InputError(file, line, field, "not a finite number ('" + text + "')");
  return v;
}

long long parse_int(const std::string& text, const std::string& file, std::size_t line, const std::string& field) {
  if (text.empty()) throw InputError(file, line, field, "empty, expected an integer");
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (end != text.c_str() + text.size() || errno == ERANGE)
    throw InputError(file, line, field, "not an integer ('" + text + "')");
  return v;
}

namespace {
/// A directory opens as a stream on Linux and reads as nothing: say what it is instead of "not valid ...".
void check_not_directory(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path, "is a directory, not a file");
}
}  // namespace

std::string read_file(const std::string& path) {
  check_not_directory(path);
  // One read() of the size fstat() gives where the kernel allows (no stream buffer, no copy).
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw InputError(path, "cannot open for reading");
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) throw InputError(path, std::string("cannot read: ") + std::strerror(errno));
  std::string out(static_cast<std::size_t>(std::max<off_t>(st.st_size, 0)), '\0');
  std::size_t done = 0;
  for (;;) {
    if (done == out.size()) out.resize(done + 65536);  // grew since fstat (or a file that reports size 0)
    const ssize_t n = ::read(fd, out.data() + done, out.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw InputError(path, std::string("cannot read: ") + std::strerror(errno));
    if (n == 0) break;
    done += static_cast<std::size_t>(n);
  }
  out.resize(done);
  return out;
}

std::vector<std::string> read_lines(const std::string& path) {
  check_not_directory(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open for reading");
  std::vector<std::string> lines;
  std::string l;
  while (std::getline(in, l)) {
    if (!l.empty() && l.back() == '\r') l.pop_back();
    lines.push_back(std::move(l));
  }
  return lines;
}

void for_each_numeric_record(
    const std::string& path, const std::vector<const char*>& fields, const std::string& layout,
    const std::function<void(std::size_t, const std::vector<double>&, const std::vector<std::string>&)>& on_record) {
  const auto lines = read_lines(path);
  std::vector<double> values(fields.size());
  for (std::size_t n = 0; n < lines.size(); ++n) {
    const std::size_t line_no = n + 1;
    const auto tok = split_ws(lines[n]);
    if (tok.empty() || tok[0][0] == '#') continue;
    if (tok.size() != fields.size())
      throw InputError(path, line_no, "", "expected " + layout + ", found " + std::to_string(tok.size()) + " fields");
    for (std::size_t i = 0; i < fields.size(); ++i) values[i] = parse_double(tok[i], path, line_no, fields[i]);
    on_record(line_no, values, tok);
  }
}

std::string escape_markup(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (unsigned char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\n':
        out += "&#10;";
        break;
      case '\t':
        out += "&#9;";
        break;
      default:
        if (c < 0x20)
          out += ' ';  // other control characters are not allowed in XML 1.0
        else
          out += static_cast<char>(c);
    }
  }
  return out;
}

}  // namespace radiomap::io
