// Store::open and the read side of the store (docs/store.md).
#include "radiomap/maps/store.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>

#include "layers.hpp"
#include "radiomap/error.hpp"
#include "radiomap/io/cloud.hpp"
#include "radiomap/io/text.hpp"
#include "radiomap/io/tum.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace radiomap::maps {

struct Store::Impl {
  std::string dir;
  int schema_version = 0;
  int store_version = 0;
  std::string manifest_text;
  std::vector<LayerInfo> layers;
  Trajectory trajectory;
  std::vector<Keyframe> keyframes;
  std::vector<Descriptor> descriptors;
  std::string extractor_name;
  std::string extractor_params;
  LidarModel lidar_model;
  std::vector<Fingerprint> fingerprints;
  std::vector<ApInfo> aps;
  std::string octomap_file, map_cloud_file;
};

namespace {

const LayerInfo* find_layer(const std::vector<LayerInfo>& layers, const std::string& name) {
  for (const auto& l : layers)
    if (l.name == name) return &l;
  return nullptr;
}

/// A lazily loaded layer must still be the one the manifest describes (an --append republishes in place).
void check_unchanged(const std::string& path, const LayerInfo* layer) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (ec) throw InputError(path, "layer file missing (the store was republished or damaged: reopen it)");
  if (layer && size != layer->bytes)
    throw InputError(path, "layer '" + layer->name + "' is " + std::to_string(size) +
                               " bytes, the manifest read at "
                               "open() says " +
                               std::to_string(layer->bytes) +
                               ": the store changed since it was "
                               "opened (republished by --append?); reopen it");
}

}  // namespace

Store::Store() : impl_(std::make_unique<Impl>()) {}
Store::Store(Store&&) noexcept = default;
Store& Store::operator=(Store&&) noexcept = default;
Store::~Store() = default;

Store Store::open(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir, "not a store directory");
  const std::string manifest_path = (fs::path(dir) / "manifest.json").string();
  if (!fs::is_regular_file(manifest_path, ec)) throw InputError(manifest_path, "missing: not a published store");
  Store s;
  Impl& m = *s.impl_;
  m.dir = dir;
  m.manifest_text = io::read_file(manifest_path);
  json j;
  try {
    j = json::parse(m.manifest_text);
  } catch (const std::exception& e) {
    throw InputError(manifest_path, std::string("not valid JSON: ") + e.what());
  }
  auto field = [&](const json& o, const char* key) -> const json& {
    if (!o.is_object() || !o.contains(key)) throw InputError(manifest_path, 0, key, "missing");
    return o.at(key);
  };
  try {
    if (field(j, "format").get<std::string>() != "radiomap-store")
      throw InputError(manifest_path, 0, "format", "not 'radiomap-store'");
    m.schema_version = field(j, "schema_version").get<int>();
    if (m.schema_version != kSchemaVersion)
      throw InputError(manifest_path, 0, "schema_version",
                       "schema " + std::to_string(m.schema_version) + " is not supported (this radiomap reads " +
                           std::to_string(kSchemaVersion) + ")");
    m.store_version = field(j, "store_version").get<int>();
    for (const auto& l : field(j, "layers")) {
      LayerInfo li;
      li.name = field(l, "name").get<std::string>();
      li.file = field(l, "file").get<std::string>();
      li.sha256 = field(l, "sha256").get<std::string>();
      li.bytes = field(l, "bytes").get<std::uint64_t>();
      m.layers.push_back(std::move(li));
    }
    const json& lm = field(j, "lidar_model");
    if (!lm.is_null()) m.lidar_model = lidar_model_from_json(lm.dump(), manifest_path);
    const json& ex = field(j, "extractor");
    if (!ex.is_null()) {
      m.extractor_name = field(ex, "name").get<std::string>();
      m.extractor_params = field(ex, "params").dump();
    }
  } catch (const json::exception& e) {
    throw InputError(manifest_path, std::string("malformed manifest: ") + e.what());
  }
  for (const auto& l : m.layers) {
    const fs::path p = fs::path(dir) / l.file;
    if (!fs::is_regular_file(p, ec)) throw InputError(p.string(), "layer '" + l.name + "' is missing");
  }
  auto path_of = [&](const LayerInfo& l) { return (fs::path(dir) / l.file).string(); };
  // Trajectory: the runs in manifest order.
  for (const auto& l : m.layers)
    if (l.name.rfind("trajectory/", 0) == 0) {
      const Trajectory t = io::read_tum(path_of(l));
      m.trajectory.insert(m.trajectory.end(), t.begin(), t.end());
    }
  if (const auto* l = find_layer(m.layers, "keyframes")) m.keyframes = detail::read_keyframes_csv(path_of(*l));
  if (const auto* l = find_layer(m.layers, "descriptors")) {
    m.descriptors = detail::read_descriptors_npy(path_of(*l));
    if (m.descriptors.size() != m.keyframes.size())
      throw InputError(path_of(*l), std::to_string(m.descriptors.size()) + " descriptors for " +
                                        std::to_string(m.keyframes.size()) + " keyframes");
  }
  for (const auto& k : m.keyframes)
    if (!find_layer(m.layers, "keyframe_cloud/" + fs::path(k.cloud_file).stem().string()))
      throw InputError(manifest_path, "keyframe " + std::to_string(k.id) + ": its cloud '" + k.cloud_file +
                                          "' is not a layer of the manifest");
  if (const auto* l = find_layer(m.layers, "fingerprints")) m.fingerprints = detail::read_fingerprints_csv(path_of(*l));
  if (const auto* l = find_layer(m.layers, "aps")) m.aps = detail::read_aps_csv(path_of(*l));
  if (const auto* l = find_layer(m.layers, "octomap")) m.octomap_file = path_of(*l);
  if (const auto* l = find_layer(m.layers, "map_cloud")) m.map_cloud_file = path_of(*l);
  try {
    const json& counts = field(j, "counts");
    auto check = [&](const char* key, std::size_t have) {
      if (field(counts, key).get<std::size_t>() != have)
        throw InputError(manifest_path, 0, std::string("counts.") + key,
                         "manifest says " + field(counts, key).dump() + ", the layer holds " + std::to_string(have));
    };
    check("keyframes", m.keyframes.size());
    check("fingerprints", m.fingerprints.size());
    check("aps", m.aps.size());
    check("poses", m.trajectory.size());
  } catch (const json::exception& e) {
    throw InputError(manifest_path, std::string("malformed manifest counts: ") + e.what());
  }
  return s;
}

const std::string& Store::dir() const { return impl_->dir; }
int Store::schema_version() const { return impl_->schema_version; }
int Store::store_version() const { return impl_->store_version; }
const std::string& Store::manifest_json() const { return impl_->manifest_text; }
const std::vector<LayerInfo>& Store::layers() const { return impl_->layers; }
const Trajectory& Store::trajectory() const { return impl_->trajectory; }
const std::vector<Keyframe>& Store::keyframes() const { return impl_->keyframes; }
const std::vector<Descriptor>& Store::descriptors() const { return impl_->descriptors; }
const std::string& Store::extractor_name() const { return impl_->extractor_name; }
const std::string& Store::extractor_params_json() const { return impl_->extractor_params; }
const LidarModel& Store::lidar_model() const { return impl_->lidar_model; }
const std::vector<Fingerprint>& Store::fingerprints() const { return impl_->fingerprints; }
const std::vector<ApInfo>& Store::aps() const { return impl_->aps; }

LidarScan Store::load_keyframe_cloud(std::size_t keyframe_index) const {
  if (keyframe_index >= impl_->keyframes.size())
    throw UsageError("Store::load_keyframe_cloud: index " + std::to_string(keyframe_index) + " out of range [0, " +
                     std::to_string(impl_->keyframes.size()) + ")");
  const auto& k = impl_->keyframes[keyframe_index];
  io::CloudReadOptions opt;
  opt.allow_empty = true;
  const std::string path = (fs::path(impl_->dir) / k.cloud_file).string();
  check_unchanged(path, find_layer(impl_->layers, "keyframe_cloud/" + fs::path(k.cloud_file).stem().string()));
  LidarScan scan = io::read_pcd(path, opt);
  scan.stamp = k.stamp;
  return scan;
}

std::vector<Eigen::Vector3f> Store::load_map_cloud() const {
  if (impl_->map_cloud_file.empty())
    throw InputError(impl_->dir, "the store has no map_cloud layer (Wi-Fi-only store)");
  io::CloudReadOptions opt;
  opt.allow_empty = true;
  check_unchanged(impl_->map_cloud_file, find_layer(impl_->layers, "map_cloud"));
  return io::read_pcd(impl_->map_cloud_file, opt).points;
}

std::string Store::octomap_path() const {
  return impl_->octomap_file.empty() ? std::string() : fs::absolute(impl_->octomap_file).string();
}
std::string Store::map_cloud_path() const {
  return impl_->map_cloud_file.empty() ? std::string() : fs::absolute(impl_->map_cloud_file).string();
}

}  // namespace radiomap::maps
