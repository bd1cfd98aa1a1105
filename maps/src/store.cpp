// Store::open and the read side of the store (docs/store.md).
#include "radiomap/maps/store.hpp"

#include <filesystem>

#include "layers.hpp"
#include "manifest.hpp"
#include "radiomap/error.hpp"
#include "radiomap/io/cloud.hpp"
#include "radiomap/io/text.hpp"
#include "radiomap/io/tum.hpp"

namespace fs = std::filesystem;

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
  const detail::Manifest manifest = detail::read_manifest(m.manifest_text, manifest_path);
  m.schema_version = manifest.schema_version;
  m.store_version = manifest.store_version;
  m.layers = manifest.layers;
  if (manifest.lidar_model) m.lidar_model = *manifest.lidar_model;
  if (manifest.extractor_name) {
    m.extractor_name = *manifest.extractor_name;
    m.extractor_params = manifest.extractor_params_json;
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
    if (const auto* c = find_layer(m.layers, "descriptor_codes")) {
      auto codes = detail::read_descriptor_codes_npy(path_of(*c));
      if (codes.size() != m.descriptors.size())
        throw InputError(path_of(*c), std::to_string(codes.size()) + " codes for " +
                                          std::to_string(m.descriptors.size()) + " descriptors");
      for (std::size_t i = 0; i < codes.size(); ++i) m.descriptors[i].code = std::move(codes[i]);
    }
  }
  for (const auto& k : m.keyframes)
    if (!find_layer(m.layers, "keyframe_cloud/" + fs::path(k.cloud_file).stem().string()))
      throw InputError(manifest_path, "keyframe " + std::to_string(k.id) + ": its cloud '" + k.cloud_file +
                                          "' is not a layer of the manifest");
  if (const auto* l = find_layer(m.layers, "fingerprints")) m.fingerprints = detail::read_fingerprints_csv(path_of(*l));
  if (const auto* l = find_layer(m.layers, "aps")) m.aps = detail::read_aps_csv(path_of(*l));
  if (const auto* l = find_layer(m.layers, "octomap")) m.octomap_file = path_of(*l);
  if (const auto* l = find_layer(m.layers, "map_cloud")) m.map_cloud_file = path_of(*l);
  auto check = [&](const char* key, std::size_t said, std::size_t have) {
    if (said != have)
      throw InputError(manifest_path, 0, std::string("counts.") + key,
                       "manifest says " + std::to_string(said) + ", the layer holds " + std::to_string(have));
  };
  check("keyframes", manifest.counts.keyframes, m.keyframes.size());
  check("fingerprints", manifest.counts.fingerprints, m.fingerprints.size());
  check("aps", manifest.counts.aps, m.aps.size());
  check("poses", manifest.counts.poses, m.trajectory.size());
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
