// Publishing a file through a temporary sibling and a rename (atomic_file.hpp).
#include "radiomap/io/atomic_file.hpp"

#include <unistd.h>

#include <filesystem>
#include <system_error>

#include "radiomap/error.hpp"
#include "radiomap/io/file_writer.hpp"

namespace radiomap::io {
namespace fs = std::filesystem;

std::string temporary_sibling(const std::string& path) {
  const fs::path p(path);
  return (p.parent_path() / ("." + p.stem().string() + ".tmp-" + std::to_string(::getpid()) + p.extension().string()))
      .string();
}

void publish_file(const std::string& path, const std::function<void(const std::string& tmp_path)>& write) {
  const std::string tmp = temporary_sibling(path);
  std::error_code ec;
  try {
    write(tmp);
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    const std::string why = ec.message();
    fs::remove(tmp, ec);
    throw IoError(path + ": cannot rename the finished file into place: " + why);
  }
}

void write_file_atomic(const std::string& path, std::string_view bytes) {
  publish_file(path, [&](const std::string& tmp) { write_file(tmp, bytes); });
}

}  // namespace radiomap::io
