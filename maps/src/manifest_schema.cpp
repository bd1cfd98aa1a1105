// manifest.json's schema (manifest_schema.hpp, docs/store.md).
#include "manifest_schema.hpp"

#include <cmath>
#include <set>

#include "radiomap/error.hpp"
#include "radiomap/io/json_reader.hpp"
#include "radiomap/maps/build.hpp"
#include "radiomap/maps/store.hpp"

using nlohmann::json;

namespace radiomap::maps::detail {
namespace {

std::string type_name(const json& j) {  // the reader's words, with the number itself
  if (j.is_number_float()) return "a number (" + j.dump() + ")";
  if (j.is_number()) return "an integer (" + j.dump() + ")";
  return io::JsonReader::type_name(j);
}

struct Schema {
  const std::string& source;
  [[noreturn]] void fail(const std::string& field, const std::string& problem) const {
    throw InputError(source, 0, field, problem);
  }
  static std::string at(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }
  static std::string at(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

  /// An object with exactly `required` keys (plus any of `optional`).
  const json& object(const json& j, const std::string& path, const std::set<std::string>& required,
                     const std::set<std::string>& optional = {}) const {
    if (!j.is_object()) fail(path.empty() ? "(root)" : path, "expected an object, found " + type_name(j));
    for (const auto& k : required)
      if (!j.contains(k)) fail(at(path, k), "missing");
    for (auto it = j.begin(); it != j.end(); ++it)
      if (!required.count(it.key()) && !optional.count(it.key())) fail(at(path, it.key()), "unknown key");
    return j;
  }
  const json& array(const json& j, const std::string& path) const {
    if (!j.is_array()) fail(path, "expected an array, found " + type_name(j));
    return j;
  }
  std::uint64_t count(const json& j, const std::string& path) const {
    if (!j.is_number_integer() || (j.is_number_integer() && !j.is_number_unsigned() && j.get<std::int64_t>() < 0))
      fail(path, "expected an unsigned integer, found " + type_name(j));
    return j.get<std::uint64_t>();
  }
  const std::string& string(const json& j, const std::string& path, bool non_empty = true) const {
    if (!j.is_string()) fail(path, "expected a string, found " + type_name(j));
    if (non_empty && j.get_ref<const std::string&>().empty()) fail(path, "empty");
    return j.get_ref<const std::string&>();
  }
  void sha256(const json& j, const std::string& path) const {
    const std::string& s = string(j, path);
    if (s.size() != 64 || s.find_first_not_of("0123456789abcdef") != std::string::npos)
      fail(path, "not a SHA-256 (64 lower-case hex digits)");
  }
  /// A file of the store: relative, inside it.
  void store_file(const std::string& f, const std::string& path) const {
    if (f.empty() || f[0] == '/' || f.find('\\') != std::string::npos || f.find('\0') != std::string::npos)
      fail(path, "'" + f + "' is not a relative path inside the store");
    std::size_t start = 0;
    while (start <= f.size()) {
      const std::size_t slash = f.find('/', start);
      const std::string part = f.substr(start, slash == std::string::npos ? std::string::npos : slash - start);
      if (part.empty() || part == "." || part == "..")
        fail(path, "'" + f + "' is not a relative path inside the store");
      if (slash == std::string::npos) break;
      start = slash + 1;
    }
  }
};

bool is_numbered(const std::string& s, const std::string& prefix, std::size_t digits) {
  if (s.rfind(prefix, 0) != 0 || s.size() != prefix.size() + digits) return false;
  return s.find_first_not_of("0123456789", prefix.size()) == std::string::npos;
}

bool valid_layer_name(const std::string& n) {
  static const std::set<std::string> fixed = {"keyframes",    "descriptors", "descriptor_codes", "map_cloud", "octomap",
                                              "fingerprints", "aps"};
  if (fixed.count(n)) return true;
  if (is_numbered(n, "keyframe_cloud/", 6)) return true;
  return n.size() == std::string("trajectory/s00_r00").size() && n.rfind("trajectory/s", 0) == 0 && n[14] == '_' &&
         n[15] == 'r' && is_numbered(n.substr(0, 14), "trajectory/s", 2) && is_numbered(n.substr(15), "r", 2);
}

}  // namespace

json with_later_parameters(json parameters) {
  if (parameters.is_object() && parameters.contains("radio") && parameters["radio"].is_object() &&
      !parameters["radio"].contains("ilc_ble_window_s"))
    parameters["radio"]["ilc_ble_window_s"] = 0.0;
  return parameters;
}

void check_manifest_schema(const json& m, const std::string& source) {
  const Schema s{source};
  s.object(m, "",
           {"format", "schema_version", "tool_version", "store_version", "parameters", "lidar_model", "extractor",
            "sessions", "counts", "layers", "timing"});
  if (s.string(m["format"], "format") != "radiomap-store") s.fail("format", "not 'radiomap-store'");
  if (s.count(m["schema_version"], "schema_version") != static_cast<std::uint64_t>(kSchemaVersion))
    s.fail("schema_version", "schema " + m["schema_version"].dump() + " is not supported (this radiomap reads " +
                                 std::to_string(kSchemaVersion) + ")");
  s.string(m["tool_version"], "tool_version");
  const std::uint64_t version = s.count(m["store_version"], "store_version");
  // The parameters: the full build config, as written (its own strict reader, then every key present).
  s.object(m["parameters"], "parameters", {},
           {"keyframes", "map", "octomap", "radio", "descriptors", "skip_empty_scans", "skip_non_monotonic_stamps"});
  const json params = with_later_parameters(m["parameters"]);
  const json full = json::parse(BuildConfig::from_json(params.dump(), source).to_json());
  for (auto it = full.begin(); it != full.end(); ++it) {
    const std::string p = Schema::at("parameters", it.key());
    if (!params.contains(it.key())) s.fail(p, "missing (the manifest keeps the full build config)");
    if (it.value().is_object())
      for (auto jt = it.value().begin(); jt != it.value().end(); ++jt)
        if (!params[it.key()].contains(jt.key()))
          s.fail(Schema::at(p, jt.key()), "missing (the manifest keeps the full build config)");
  }
  if (!m["lidar_model"].is_null()) {
    if (!m["lidar_model"].is_object())
      s.fail("lidar_model", "expected an object or null, found " + type_name(m["lidar_model"]));
    lidar_model_from_json(m["lidar_model"].dump(), source);
  }
  if (!m["extractor"].is_null()) {
    s.object(m["extractor"], "extractor", {"name", "params"});
    s.string(m["extractor"]["name"], "extractor.name");
    if (!m["extractor"]["params"].is_object())
      s.fail("extractor.params", "expected an object, found " + type_name(m["extractor"]["params"]));
  }

  // Layers: known names, unique names and files inside the store, checksums.
  const json& layers = s.array(m["layers"], "layers");
  std::set<std::string> names, files;
  std::uint64_t keyframe_clouds = 0;
  for (std::size_t i = 0; i < layers.size(); ++i) {
    const std::string p = Schema::at("layers", i);
    const json& l = s.object(layers[i], p, {"name", "file", "sha256", "bytes"});
    const std::string& name = s.string(l["name"], p + ".name");
    const std::string& file = s.string(l["file"], p + ".file");
    if (!valid_layer_name(name)) s.fail(p + ".name", "'" + name + "' is not a layer radiomap writes");
    s.store_file(file, p + ".file");
    if (!names.insert(name).second) s.fail(p + ".name", "layer '" + name + "' listed twice");
    if (!files.insert(file).second) s.fail(p + ".file", "file '" + file + "' listed twice");
    s.sha256(l["sha256"], p + ".sha256");
    s.count(l["bytes"], p + ".bytes");
    if (name.rfind("keyframe_cloud/", 0) == 0) ++keyframe_clouds;
  }

  // Sessions: numbered, their inputs, runs and counts.
  const json& sessions = s.array(m["sessions"], "sessions");
  if (sessions.empty()) s.fail("sessions", "empty: a store has at least one session");
  if (version != sessions.size())
    s.fail("store_version", m["store_version"].dump() + ", but the store has " + std::to_string(sessions.size()) +
                                " sessions (each build or --append adds one)");
  std::uint64_t poses = 0, keyframes = 0, fingerprints = 0;
  static const std::set<std::string> roles = {"trajectory", "trajectory_times", "scans", "scans_times",
                                              "wifi",       "wifi+trajectory"};
  static const std::set<std::string> session_counts = {
      "frames",    "frames_in_span", "frames_outside_span", "frames_empty_skipped",    "non_monotonic_skipped",
      "keyframes", "wifi_scans",     "wifi_scans_in_span",  "wifi_scans_outside_span", "wifi_stale_readings_dropped"};
  for (std::size_t i = 0; i < sessions.size(); ++i) {
    const std::string p = Schema::at("sessions", i);
    const json& sj = s.object(sessions[i], p, {"session", "inputs", "runs", "counts"}, {"scan_times_from"});
    if (s.count(sj["session"], p + ".session") != i) s.fail(p + ".session", "sessions must be numbered 0, 1, 2, ...");
    if (sj.contains("scan_times_from")) s.string(sj["scan_times_from"], p + ".scan_times_from");
    const json& inputs = s.array(sj["inputs"], p + ".inputs");
    for (std::size_t k = 0; k < inputs.size(); ++k) {
      const std::string q = Schema::at(p + ".inputs", k);
      const bool scans = inputs[k].is_object() && inputs[k].contains("role") && inputs[k]["role"] == "scans";
      const json& in = scans ? s.object(inputs[k], q, {"role", "path", "sha256", "bytes", "files"})
                             : s.object(inputs[k], q, {"role", "path", "sha256", "bytes"});
      if (!roles.count(s.string(in["role"], q + ".role")))
        s.fail(q + ".role", "'" + in["role"].get<std::string>() + "' is not an input role");
      s.string(in["path"], q + ".path");
      s.sha256(in["sha256"], q + ".sha256");
      s.count(in["bytes"], q + ".bytes");
      if (scans) s.count(in["files"], q + ".files");
    }
    const json& runs = s.array(sj["runs"], p + ".runs");
    if (runs.empty()) s.fail(p + ".runs", "empty: a session has at least one run");
    for (std::size_t r = 0; r < runs.size(); ++r) {
      const std::string q = Schema::at(p + ".runs", r);
      const json& rj = s.object(runs[r], q, {"run", "trajectory", "trajectory_source", "poses"});
      if (s.count(rj["run"], q + ".run") != r) s.fail(q + ".run", "runs must be numbered 0, 1, 2, ...");
      const std::string& t = s.string(rj["trajectory"], q + ".trajectory");
      if (!files.count(t)) s.fail(q + ".trajectory", "'" + t + "' is not a layer file of the manifest");
      s.string(rj["trajectory_source"], q + ".trajectory_source");
      const std::uint64_t n = s.count(rj["poses"], q + ".poses");
      if (n == 0) s.fail(q + ".poses", "a run has at least one pose");
      poses += n;
    }
    const std::string q = p + ".counts";
    const json& c = s.object(sj["counts"], q, session_counts);
    std::map<std::string, std::uint64_t> v;
    for (const auto& k : session_counts) v[k] = s.count(c[k], Schema::at(q, k));
    if (v["frames"] != v["frames_in_span"] + v["frames_outside_span"])
      s.fail(q + ".frames", std::to_string(v["frames"]) + " != frames_in_span + frames_outside_span");
    if (v["wifi_scans"] != v["wifi_scans_in_span"] + v["wifi_scans_outside_span"])
      s.fail(q + ".wifi_scans", std::to_string(v["wifi_scans"]) + " != wifi_scans_in_span + wifi_scans_outside_span");
    if (v["keyframes"] + v["frames_empty_skipped"] > v["frames_in_span"])
      s.fail(q + ".keyframes", "more keyframes and empty frames than frames inside the span");
    keyframes += v["keyframes"];
    fingerprints += v["wifi_scans_in_span"];
  }

  // Totals: what the sessions add up to.
  const std::string q = "counts";
  const json& c =
      s.object(m["counts"], q,
               {"poses", "keyframes", "fingerprints", "aps", "aps_with_position", "map_points", "octomap_leaves"});
  std::map<std::string, std::uint64_t> v;
  for (const char* k :
       {"poses", "keyframes", "fingerprints", "aps", "aps_with_position", "map_points", "octomap_leaves"})
    v[k] = s.count(c[k], Schema::at(q, k));
  auto same = [&](const char* key, std::uint64_t want, const std::string& what) {
    if (v[key] != want)
      s.fail(Schema::at(q, key), std::to_string(v[key]) + ", but " + what + " gives " + std::to_string(want));
  };
  same("poses", poses, "the sessions' runs");
  same("keyframes", keyframes, "the sessions' keyframes");
  same("keyframes", keyframe_clouds, "the keyframe_cloud layers");
  same("fingerprints", fingerprints, "the sessions' Wi-Fi scans inside the span");
  if (v["aps_with_position"] > v["aps"]) s.fail("counts.aps_with_position", "more than counts.aps");

  // Timing: per session, stage -> seconds.
  const json& timing = m["timing"];
  if (!timing.is_object()) s.fail("timing", "expected an object, found " + type_name(timing));
  for (auto it = timing.begin(); it != timing.end(); ++it) {
    const std::string p = Schema::at("timing", it.key());
    if (!it.value().is_object()) s.fail(p, "expected an object, found " + type_name(it.value()));
    for (auto jt = it.value().begin(); jt != it.value().end(); ++jt)
      if (!jt.value().is_number() || !std::isfinite(jt.value().get<double>()) || jt.value().get<double>() < 0)
        s.fail(Schema::at(p, jt.key()), "expected seconds (a number >= 0), found " + type_name(jt.value()));
  }
}

void check_manifest_counts(const json& m, const LayerContents& c, const std::string& source) {
  const Schema s{source};
  auto same = [&](const std::string& field, std::uint64_t says, std::uint64_t holds, const std::string& what) {
    if (says != holds)
      s.fail(field, "manifest says " + std::to_string(says) + ", " + what + " holds " + std::to_string(holds));
  };
  const json& sessions = m.at("sessions");
  for (std::size_t i = 0; i < sessions.size(); ++i) {
    const std::string p = "sessions[" + std::to_string(i) + "]";
    const auto kf = c.keyframes_by_session.find(i);
    same(p + ".counts.keyframes", sessions[i].at("counts").at("keyframes").get<std::uint64_t>(),
         kf == c.keyframes_by_session.end() ? 0 : kf->second, "keyframes.csv (this session's rows)");
    const auto fp = c.fingerprints_by_session.find(i);
    same(p + ".counts.wifi_scans_in_span", sessions[i].at("counts").at("wifi_scans_in_span").get<std::uint64_t>(),
         fp == c.fingerprints_by_session.end() ? 0 : fp->second, "fingerprints.csv (this session's fingerprints)");
    const json& runs = sessions[i].at("runs");
    for (std::size_t r = 0; r < runs.size(); ++r) {
      const auto it = c.trajectory_poses.find(runs[r].at("trajectory").get<std::string>());
      same(p + ".runs[" + std::to_string(r) + "].poses", runs[r].at("poses").get<std::uint64_t>(),
           it == c.trajectory_poses.end() ? 0 : it->second, "its trajectory layer");
    }
  }
  std::uint64_t poses = 0;
  for (const auto& [file, n] : c.trajectory_poses) poses += n;
  const json& t = m.at("counts");
  same("counts.poses", t.at("poses").get<std::uint64_t>(), poses, "the trajectory layers");
  same("counts.keyframes", t.at("keyframes").get<std::uint64_t>(), c.keyframes, "keyframes.csv");
  same("counts.fingerprints", t.at("fingerprints").get<std::uint64_t>(), c.fingerprints, "fingerprints.csv");
  same("counts.aps", t.at("aps").get<std::uint64_t>(), c.aps, "aps.csv");
  same("counts.aps_with_position", t.at("aps_with_position").get<std::uint64_t>(), c.aps_with_position, "aps.csv");
  same("counts.map_points", t.at("map_points").get<std::uint64_t>(), c.has_map_cloud ? c.map_points : 0,
       "map_cloud.pcd");
  // counts.octomap_leaves counts the tree as built; writing it (OcTree::writeBinary) first prunes it at maximum
  // likelihood, and each pruned node turns 8 leaves into 1. So the file holds that count less a multiple of 7.
  const std::uint64_t built = t.at("octomap_leaves").get<std::uint64_t>();
  const std::uint64_t in_file = c.has_octomap ? c.octomap_leaves : 0;
  if (built < in_file || (built - in_file) % 7 != 0)
    s.fail("counts.octomap_leaves",
           "manifest says " + std::to_string(built) + ", octomap.bt holds " + std::to_string(in_file) +
               " leaves: the tree as built minus 7 per node pruned on writing cannot give that");
}

}  // namespace radiomap::maps::detail
