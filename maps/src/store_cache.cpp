// Derived data cached inside a store on first use (store_cache.hpp).
#include "radiomap/maps/store_cache.hpp"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "radiomap/error.hpp"
#include "radiomap/io/file_writer.hpp"
#include "sha256.hpp"

namespace radiomap::maps {
namespace fs = std::filesystem;
namespace {

constexpr const char* kHeader = "radiomap-cache 1\n";

fs::path cache_dir(const Store& store) { return fs::path(store.dir()) / "cache"; }

// "radiomap-cache 1\n" "kind K\n" "key N\n" KEY "\n" "payload N SHA256\n" PAYLOAD
std::string entry_bytes(const std::string& kind, const std::string& key, std::string_view payload) {
  std::string out = kHeader;
  out += "kind " + kind + "\n";
  out += "key " + std::to_string(key.size()) + "\n" + key + "\n";
  out += "payload " + std::to_string(payload.size()) + " " + detail::sha256_bytes(std::string(payload)) + "\n";
  out.append(payload.data(), payload.size());
  return out;
}

}  // namespace

std::string store_cache_path(const Store& store, const std::string& kind, const std::string& key) {
  return (cache_dir(store) / (kind + "-" + detail::sha256_bytes(key).substr(0, 16) + ".bin")).string();
}

std::optional<std::string> read_store_cache(const Store& store, const std::string& kind, const std::string& key) {
  std::ifstream in(store_cache_path(store, kind, key), std::ios::binary);
  if (!in) return std::nullopt;
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return std::nullopt;
  const std::string head = std::string(kHeader) + "kind " + kind + "\n" + "key " + std::to_string(key.size()) + "\n" +
                           key + "\n" + "payload ";
  if (bytes.compare(0, head.size(), head) != 0) return std::nullopt;
  const std::size_t eol = bytes.find('\n', head.size());
  if (eol == std::string::npos) return std::nullopt;
  std::istringstream line(bytes.substr(head.size(), eol - head.size()));
  std::size_t size = 0;
  std::string sha;
  if (!(line >> size >> sha) || bytes.size() - eol - 1 != size) return std::nullopt;
  std::string payload = bytes.substr(eol + 1);
  if (detail::sha256_bytes(payload) != sha) return std::nullopt;
  return payload;
}

std::string write_store_cache(const Store& store, const std::string& kind, const std::string& key,
                              std::string_view payload) {
  static std::atomic<unsigned> counter{0};
  const fs::path dir = cache_dir(store);
  const std::string final_path = store_cache_path(store, kind, key);
  std::error_code ec;
  fs::create_directory(dir, ec);
  if (ec && !fs::is_directory(dir)) return dir.string() + ": cannot create: " + ec.message();
  const fs::path name = fs::path(final_path).filename();
  const std::string tmp =
      (dir / ("." + name.string() + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter.fetch_add(1))))
          .string();
  try {
    io::write_file(tmp, entry_bytes(kind, key, payload));
  } catch (const std::exception& e) {
    fs::remove(tmp, ec);
    return e.what();
  }
  if (std::rename(tmp.c_str(), final_path.c_str()) != 0) {
    const int err = errno;
    fs::remove(tmp, ec);
    return final_path + ": cannot rename into place: " + io::errno_text(err);
  }
  return "";
}

std::string layer_sha256(const Store& store, const std::string& name) {
  for (const auto& l : store.layers())
    if (l.name == name) return l.sha256;
  return "";
}

}  // namespace radiomap::maps
