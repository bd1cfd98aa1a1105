#pragma once
// The schema of manifest.json (docs/store.md "manifest.json"), checked by Store::open and verify (issue 15, defect 6).
// Internal to radiomap_maps.
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace radiomap::maps::detail {

/// Every key present with its type and range, no unknown key, and the manifest consistent with itself: sessions
/// numbered 0.., store_version = number of sessions, per-session counts that add up (frames = in span + outside),
/// totals equal to the sums over sessions and runs, one layer per run trajectory and per keyframe, layer files
/// relative and inside the store, SHA-256 as 64 lower-case hex digits. Throws InputError(source, 0, field path,
/// problem), e.g. "manifest.json: field 'counts.map_points': expected an unsigned integer, found a string".
void check_manifest_schema(const nlohmann::json& manifest, const std::string& source);

/// A manifest's parameters with the build-config keys added since stores of this schema were first written filled
/// in, each with the value that reproduces how a store written without it was built: radio.ilc_ble_window_s = 0
/// (before 2026-12-25 an ILC file's Bluetooth LE records were not read). Keys present are kept as written; anything
/// that is not an object with a "radio" object is returned as it is (the schema check then names the problem).
nlohmann::json with_later_parameters(nlohmann::json parameters);

/// What the layers hold, as their readers counted it (verify_store fills it while loading them).
struct LayerContents {
  std::map<std::string, std::uint64_t> trajectory_poses;  ///< layer file -> poses
  std::uint64_t keyframes = 0, fingerprints = 0, aps = 0, aps_with_position = 0;
  std::uint64_t map_points = 0, octomap_leaves = 0;
  bool has_map_cloud = false, has_octomap = false;
  std::map<std::uint64_t, std::uint64_t> keyframes_by_session, fingerprints_by_session;
};

/// The manifest's counts against the layers' contents. Throws InputError(source, 0, field path, "manifest says X,
/// the layer holds Y").
void check_manifest_counts(const nlohmann::json& manifest, const LayerContents& contents, const std::string& source);

}  // namespace radiomap::maps::detail
