#pragma once
// Internal to radiomap_maps: the store's manifest.json, read and written in this one place (docs/store.md).
#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "radiomap/lidar_model.hpp"
#include "radiomap/maps/store.hpp"

namespace radiomap::maps::detail {

/// What the manifest counts over the whole store (checked against the layers by Store::open()).
struct ManifestCounts {
  std::size_t poses = 0, keyframes = 0, fingerprints = 0, aps = 0, aps_with_position = 0, map_points = 0,
              octomap_leaves = 0;
};

struct Manifest {
  int schema_version = kSchemaVersion;
  std::string tool_version;
  int store_version = 1;
  std::string parameters_json;  ///< the build's BuildConfig (BuildConfig::to_json())
  std::optional<LidarModel> lidar_model;
  std::optional<std::string> extractor_name;  ///< absent: the store has no descriptor layer
  std::string extractor_params_json;          ///< its parameters ("" = {})
  /// One JSON object per survey session (its inputs with checksums, runs and counts), oldest first: the store's
  /// history, carried over by every --append.
  std::vector<std::string> sessions_json;
  ManifestCounts counts;
  std::vector<LayerInfo> layers;  ///< every layer with its checksum
  /// ("session_N", JSON object of the build's stage seconds): timing, the one part that is not a function of
  /// the inputs.
  std::vector<std::pair<std::string, std::string>> timing_json;
};

/// manifest.json's text (two-space indent, fixed key order).
std::string write_manifest(const Manifest& m);
/// Reads and checks manifest.json's text (`path` names it in errors): the format, the schema version, every
/// field's type, and the whole schema (manifest_schema.hpp). Throws InputError naming the field.
Manifest read_manifest(const std::string& text, const std::string& path);

}  // namespace radiomap::maps::detail
