#pragma once
/// @file store.hpp
/// The map store: one directory, a manifest.json and layers in formats peer tools open (docs/store.md).
/// This header is the read side every consumer (engine, renderer, report) uses; maps/build.hpp writes stores.
///
/// Contract: Store::open() reads the manifest and the small layers (trajectory, keyframes, descriptors,
/// fingerprints, APs) eagerly and checks they are consistent; large layers (keyframe clouds, map cloud, OctoMap)
/// are loaded on demand. open() throws InputError naming the store and the layer that is missing or malformed.
/// A Store is immutable after open() and safe to read from several threads.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "radiomap/descriptor.hpp"
#include "radiomap/lidar_model.hpp"
#include "radiomap/types.hpp"

namespace radiomap::maps {

/// The manifest schema this radiomap reads and writes.
inline constexpr int kSchemaVersion = 1;

/// A LiDAR keyframe: the scan kept for place recognition and registration.
struct Keyframe {
  std::uint32_t id = 0;  ///< index in keyframes()
  double stamp = 0.0;    ///< [s]
  Eigen::Isometry3d T_map_robot = Eigen::Isometry3d::Identity();
  std::uint32_t session = 0;  ///< survey session that added it (0 = first build, 1 = first --append, ...)
  std::string cloud_file;     ///< path of its cloud, relative to the store directory (binary PCD)
};

/// One access point of the inventory.
struct ApInfo {
  Mac mac = 0;
  std::string ssid;  ///< empty when hidden
  int channel = 0;
  std::uint32_t times_heard = 0;                           ///< number of fingerprints that contain it
  int strongest_rssi_dbm = -127;                           ///< [dBm]
  bool position_valid = false;                             ///< false when too few fingerprints to estimate
  Eigen::Vector3d position_map = Eigen::Vector3d::Zero();  ///< [m] estimated AP position
  double position_sigma_m = 0.0;                           ///< [m] 1-sigma horizontal uncertainty of position_map
};

/// One layer as recorded in the manifest.
struct LayerInfo {
  std::string name;    ///< "octomap", "map_cloud", "trajectory", "keyframes", "descriptors", ...
  std::string file;    ///< relative path in the store
  std::string sha256;  ///< hex
  std::uint64_t bytes = 0;
};

class Store {
 public:
  /// Opens a published store directory. Throws InputError (store path, layer, problem).
  static Store open(const std::string& dir);

  const std::string& dir() const;
  int schema_version() const;
  int store_version() const;                 ///< 1 for a fresh build, +1 per --append
  const std::string& manifest_json() const;  ///< the manifest, verbatim
  const std::vector<LayerInfo>& layers() const;

  const Trajectory& trajectory() const;  ///< the survey trajectory the map was built from (all sessions)
  const std::vector<Keyframe>& keyframes() const;
  const std::vector<Descriptor>& descriptors() const;  ///< aligned with keyframes()
  const std::string& extractor_name() const;           ///< make_extractor() name that built descriptors()
  const std::string& extractor_params_json() const;    ///< its parameters
  const LidarModel& lidar_model() const;               ///< sensor model of the survey's scans
  const std::vector<Fingerprint>& fingerprints() const;
  const std::vector<ApInfo>& aps() const;

  /// The keyframe's cloud in its sensor frame. Throws InputError if the layer is missing or malformed.
  LidarScan load_keyframe_cloud(std::size_t keyframe_index) const;
  /// The voxel-downsampled global map in the map frame.
  std::vector<Eigen::Vector3f> load_map_cloud() const;
  /// Absolute paths of the OctoMap (.bt) and the map cloud (.pcd) layers.
  std::string octomap_path() const;
  std::string map_cloud_path() const;

  Store(Store&&) noexcept;
  Store& operator=(Store&&) noexcept;
  ~Store();

 private:
  Store();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace radiomap::maps
