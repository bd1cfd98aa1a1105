// The store writer (store_writer.hpp): temporary directory, layers, checksums, manifest, atomic publish.
#include "store_writer.hpp"

#include <fcntl.h>  // AT_FDCWD
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>

#include "layers.hpp"
#include "radiomap/error.hpp"
#include "radiomap/io/file_writer.hpp"
#include "sha256.hpp"

namespace fs = std::filesystem;

namespace radiomap::maps::detail {
namespace {

bool pid_alive(long pid) { return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM; }

/// Removes ".NAME.tmp-PID" / ".NAME.old-PID" siblings left by killed builds (their PID no longer runs).
void remove_stale_temporaries(const fs::path& parent, const std::string& name) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    const std::string n = e.path().filename().string();
    for (const std::string& prefix : {"." + name + ".tmp-", "." + name + ".old-"}) {
      if (n.rfind(prefix, 0) != 0) continue;
      const std::string pid = n.substr(prefix.size());
      if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
      if (!pid_alive(std::stol(pid))) fs::remove_all(e.path(), ec);
    }
  }
}

void publish_atomically(const fs::path& tmp, const fs::path& out) {
  std::error_code ec;
  if (!fs::exists(out, ec)) {
    if (std::rename(tmp.c_str(), out.c_str()) != 0)
      throw IoError(out.string() + ": cannot publish (rename from " + tmp.string() + "): " + std::strerror(errno));
    return;
  }
  // Atomic swap of the two directories: readers see the old store or the new one, never neither.
  if (::renameat2(AT_FDCWD, tmp.c_str(), AT_FDCWD, out.c_str(), RENAME_EXCHANGE) == 0) {
    fs::remove_all(tmp, ec);  // now holds the previous version
    return;
  }
  if (errno != EINVAL && errno != ENOSYS)
    throw IoError(out.string() + ": cannot publish (exchange with " + tmp.string() + "): " + std::strerror(errno));
  // File system without RENAME_EXCHANGE: move the old store aside first (a short window without a store).
  fs::path old = out.parent_path() / ("." + out.filename().string() + ".old-" + std::to_string(::getpid()));
  if (std::rename(out.c_str(), old.c_str()) != 0 || std::rename(tmp.c_str(), out.c_str()) != 0)
    throw IoError(out.string() + ": cannot publish: " + std::strerror(errno));
  fs::remove_all(old, ec);
}

void link_or_copy(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::create_directories(to.parent_path());
  fs::create_hard_link(from, to, ec);
  if (ec) fs::copy_file(from, to, fs::copy_options::overwrite_existing);
}

}  // namespace

StoreWriter::StoreWriter(const fs::path& out) : out_(out) {
  std::error_code ec;
  const fs::path parent = out.parent_path().empty() ? fs::path(".") : out.parent_path();
  fs::create_directories(parent, ec);
  remove_stale_temporaries(parent, out.filename().string());
  tmp_ = parent / ("." + out.filename().string() + ".tmp-" + std::to_string(::getpid()));
  fs::remove_all(tmp_, ec);
  if (!fs::create_directory(tmp_, ec)) throw IoError(tmp_.string() + ": cannot create: " + ec.message());
}

StoreWriter::~StoreWriter() {
  if (!published_) {
    std::error_code ec;
    fs::remove_all(tmp_, ec);
  }
}

std::string StoreWriter::path(const std::string& file) const { return (tmp_ / file).string(); }

void StoreWriter::carry_layers(const Store& previous) {
  for (const auto& l : previous.layers())
    if (l.name.rfind("trajectory/", 0) == 0 || l.name.rfind("keyframe_cloud/", 0) == 0) {
      link_or_copy(fs::path(previous.dir()) / l.file, tmp_ / l.file);
      layers_.push_back(l);
    }
}

void StoreWriter::add_layer(const std::string& name, const std::string& file) { new_layers_.emplace_back(name, file); }

void StoreWriter::checksum_layers(const ProgressFn& progress) {
  // Carried layers keep their checksums: the files are the same bytes.
  for (std::size_t i = 0; i < new_layers_.size(); ++i) {
    report_progress(progress, "checksums", i, new_layers_.size());
    LayerInfo l;
    l.name = new_layers_[i].first;
    l.file = new_layers_[i].second;
    l.sha256 = sha256_file(path(l.file), &l.bytes);
    layers_.push_back(std::move(l));
  }
  new_layers_.clear();
  auto rank = [](const LayerInfo& l) {
    if (l.name.rfind("trajectory/", 0) == 0) return 0;
    if (l.name.rfind("keyframe_cloud/", 0) == 0) return 1;
    return 2;
  };
  std::stable_sort(layers_.begin(), layers_.end(), [&](const LayerInfo& a, const LayerInfo& b) {
    if (rank(a) != rank(b)) return rank(a) < rank(b);
    if (rank(a) < 2) return a.file < b.file;
    return false;
  });
}

void StoreWriter::write_manifest(Manifest manifest) {
  manifest.layers = layers_;
  write_text_file(path("manifest.json"), detail::write_manifest(manifest));
}

void StoreWriter::sync() { io::sync_tree(tmp_.string()); }

std::string StoreWriter::publish() {
  publish_atomically(tmp_, out_);
  published_ = true;
  try {
    io::sync_directory(out_.parent_path().empty() ? std::string(".") : out_.parent_path().string());
  } catch (const IoError& e) {
    return std::string("published, but the rename may not be on the device yet: ") + e.what();
  }
  return "";
}

}  // namespace radiomap::maps::detail
