// verify_store(), describe_store(): the store's self-check and its summary.
#include "radiomap/maps/verify.hpp"

#include <octomap/OcTree.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "layers.hpp"
#include "manifest.hpp"
#include "manifest_schema.hpp"
#include "radiomap/error.hpp"
#include "radiomap/io/cloud.hpp"
#include "radiomap/io/silence.hpp"
#include "radiomap/io/text.hpp"
#include "radiomap/io/tum.hpp"
#include "radiomap/maps/octomap_file.hpp"
#include "sha256.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace radiomap::maps {
namespace {

/// Loads one layer with its own reader and adds what it holds to `c`.
void load_layer(const LayerInfo& l, const std::string& path, detail::LayerContents& c) {
  io::CloudReadOptions opt;
  opt.allow_empty = true;
  if (l.name.rfind("trajectory/", 0) == 0) {
    c.trajectory_poses[l.file] = io::read_tum(path).size();
  } else if (l.name.rfind("keyframe_cloud/", 0) == 0) {
    io::read_pcd(path, opt);
  } else if (l.name == "map_cloud") {
    c.map_points = io::read_pcd(path, opt).points.size();
    c.has_map_cloud = true;
  } else if (l.name == "keyframes") {
    for (const auto& k : detail::read_keyframes_csv(path)) {
      ++c.keyframes;
      ++c.keyframes_by_session[k.session];
    }
  } else if (l.name == "descriptors") {
    detail::read_descriptors_npy(path);
  } else if (l.name == "descriptor_codes") {
    detail::read_descriptor_codes_npy(path);  // its row count is checked against the descriptors when the store opens
  } else if (l.name == "fingerprints") {
    for (const auto& f : detail::read_fingerprints_csv(path)) {
      ++c.fingerprints;
      ++c.fingerprints_by_session[f.session];
    }
  } else if (l.name == "aps") {
    for (const auto& a : detail::read_aps_csv(path)) {
      ++c.aps;
      c.aps_with_position += a.position_valid ? 1 : 0;
    }
  } else if (l.name == "octomap") {
    check_octomap_file(path);  // before OctoMap's reader, which trusts the file
    octomap::OcTree tree(0.1);
    bool read_ok;
    {
      const io::SilenceStdStreams quiet;  // OctoMap's "Reading binary octree type" line
      read_ok = tree.readBinary(path);
    }
    if (!read_ok) throw InputError(path, "OctoMap cannot read it as a binary tree (.bt)");
    c.octomap_leaves = tree.getNumLeafNodes();
    c.has_octomap = true;
  } else {
    throw InputError(path, "unknown layer name '" + l.name + "'");
  }
}

}  // namespace

VerifyResult verify_store(const std::string& dir, const ProgressFn& progress) {
  VerifyResult r;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir, "not a directory");
  const std::string manifest = (fs::path(dir) / "manifest.json").string();
  json j;
  std::vector<LayerInfo> layers;
  try {
    j = json::parse(io::read_file(manifest));
    detail::check_manifest_schema(j, manifest);  // every key, type, range and sum (manifest_schema.hpp)
    for (const auto& l : j.at("layers"))
      layers.push_back({l.at("name").get<std::string>(), l.at("file").get<std::string>(),
                        l.at("sha256").get<std::string>(), l.at("bytes").get<std::uint64_t>()});
  } catch (const std::exception& e) {
    r.broken_layer = "manifest";
    r.broken_file = "manifest.json";
    r.problem = e.what();
    return r;
  }
  // 1. Every checksum and size.
  for (std::size_t i = 0; i < layers.size(); ++i) {
    const auto& l = layers[i];
    report_progress(progress, "checksums", i, layers.size());
    const std::string path = (fs::path(dir) / l.file).string();
    try {
      std::uint64_t bytes = 0;
      const std::string sha = detail::sha256_file(path, &bytes);
      if (bytes != l.bytes)
        throw InputError(path, "size " + std::to_string(bytes) + " bytes, manifest says " + std::to_string(l.bytes));
      if (sha != l.sha256) throw InputError(path, "SHA-256 " + sha + " differs from the manifest's " + l.sha256);
    } catch (const Error& e) {
      r.broken_layer = l.name;
      r.broken_file = l.file;
      r.problem = e.what();
      return r;
    }
  }
  report_progress(progress, "checksums", layers.size(), layers.size());
  // 2. Every layer loads with its reader, and holds what the manifest's counts say.
  detail::LayerContents contents;
  for (std::size_t i = 0; i < layers.size(); ++i) {
    const auto& l = layers[i];
    report_progress(progress, "load layers", i, layers.size());
    try {
      load_layer(l, (fs::path(dir) / l.file).string(), contents);
    } catch (const Error& e) {
      r.broken_layer = l.name;
      r.broken_file = l.file;
      r.problem = e.what();
      return r;
    }
    ++r.layers_checked;
  }
  report_progress(progress, "load layers", layers.size(), layers.size());
  try {
    detail::check_manifest_counts(j, contents, manifest);
  } catch (const Error& e) {
    r.broken_layer = "manifest";
    r.broken_file = "manifest.json";
    r.problem = e.what();
    return r;
  }
  // 3. The store as a whole: cross-layer consistency (counts, descriptor alignment).
  try {
    Store::open(dir);
  } catch (const Error& e) {
    r.broken_layer = "manifest";
    r.broken_file = "manifest.json";
    r.problem = e.what();
    return r;
  }
  r.ok = true;
  return r;
}

namespace {

detail::Manifest manifest_of(const Store& s) {
  return detail::read_manifest(s.manifest_json(), (fs::path(s.dir()) / "manifest.json").string());
}

json counts_json(const detail::ManifestCounts& c) {
  return {{"poses", c.poses},
          {"keyframes", c.keyframes},
          {"fingerprints", c.fingerprints},
          {"aps", c.aps},
          {"aps_with_position", c.aps_with_position},
          {"map_points", c.map_points},
          {"octomap_leaves", c.octomap_leaves}};
}

json timing_json(const detail::Manifest& m) {
  json t = json::object();
  for (const auto& [key, text] : m.timing_json) t[key] = json::parse(text);
  return t;
}

}  // namespace

std::string describe_store_json(const Store& s) {
  const detail::Manifest m = manifest_of(s);
  nlohmann::ordered_json j;
  j["store"] = s.dir();
  j["schema_version"] = s.schema_version();
  j["store_version"] = s.store_version();
  j["tool_version"] = m.tool_version;
  j["sessions"] = m.sessions_json.size();
  j["lidar_model"] = s.lidar_model().name;
  j["extractor"] = s.extractor_name();
  j["counts"] = counts_json(m.counts);
  j["parameters"] = json::parse(m.parameters_json);
  std::uint64_t bytes = 0;
  std::size_t clouds = 0;
  nlohmann::ordered_json layers = nlohmann::ordered_json::array();
  for (const auto& l : s.layers()) {
    bytes += l.bytes;
    if (l.name.rfind("keyframe_cloud/", 0) == 0) {
      ++clouds;
      continue;
    }
    layers.push_back({{"name", l.name}, {"file", l.file}, {"bytes", l.bytes}, {"sha256", l.sha256}});
  }
  j["layers"] = layers;
  j["keyframe_clouds"] = clouds;
  j["total_bytes"] = bytes;
  j["timing"] = timing_json(m);
  return j.dump(2);
}

std::string describe_store(const Store& s) {
  const detail::Manifest m = manifest_of(s);
  std::ostringstream o;
  o << "store          " << s.dir() << "\n";
  o << "version        " << s.store_version() << " (schema " << s.schema_version() << ", built by radiomap "
    << (m.tool_version.empty() ? "?" : m.tool_version) << ")\n";
  o << "sessions       " << m.sessions_json.size() << "\n";
  o << "lidar model    " << (s.lidar_model().name.empty() ? "- (Wi-Fi-only store)" : s.lidar_model().name) << "\n";
  o << "extractor      " << (s.extractor_name().empty() ? "-" : s.extractor_name() + " " + s.extractor_params_json())
    << "\n";
  const detail::ManifestCounts& c = m.counts;
  o << "trajectory     " << c.poses << " poses\n";
  o << "keyframes      " << c.keyframes << "\n";
  o << "map cloud      " << c.map_points << " points\n";
  o << "octomap        " << c.octomap_leaves << " leaves\n";
  o << "fingerprints   " << c.fingerprints << "\n";
  o << "access points  " << c.aps << " (" << c.aps_with_position << " with a position)\n";
  for (const auto& text : m.sessions_json) {
    const json sj = json::parse(text);
    const json& sc = sj.at("counts");
    o << "session " << sj.at("session") << "      frames " << sc.at("frames") << " (" << sc.at("frames_outside_span")
      << " outside the trajectory, " << sc.at("frames_empty_skipped") << " empty), Wi-Fi scans " << sc.at("wifi_scans")
      << " (" << sc.at("wifi_scans_outside_span") << " outside)\n";
  }
  std::uint64_t bytes = 0;
  std::size_t clouds = 0;
  o << "layers\n";
  for (const auto& l : s.layers()) {
    bytes += l.bytes;
    if (l.name.rfind("keyframe_cloud/", 0) == 0) {
      ++clouds;
      continue;
    }
    o << "  " << l.name << "  " << l.file << "  " << l.bytes << " bytes\n";
  }
  o << "  keyframe clouds: " << clouds << " files\n";
  o << "total          " << bytes << " bytes\n";
  {
    const json timing = timing_json(m);
    for (auto it = timing.begin(); it != timing.end(); ++it) {
      o << "timing " << it.key() << ":";
      for (auto jt = it.value().begin(); jt != it.value().end(); ++jt) {
        char buf[64];
        std::snprintf(buf, sizeof buf, " %s %.2fs", jt.key().c_str(), jt.value().get<double>());
        o << buf;
      }
      o << "\n";
    }
  }
  return o.str();
}

}  // namespace radiomap::maps
