// The store's manifest.json: the one reader and the one writer (manifest.hpp).
#include "manifest.hpp"

#include <nlohmann/json.hpp>

#include "manifest_schema.hpp"
#include "radiomap/error.hpp"
#include "radiomap/io/json_reader.hpp"

namespace radiomap::maps::detail {

using nlohmann::json;
using ojson = nlohmann::ordered_json;

std::string write_manifest(const Manifest& m) {
  ojson j;
  j["format"] = "radiomap-store";
  j["schema_version"] = m.schema_version;
  j["tool_version"] = m.tool_version;
  j["store_version"] = m.store_version;
  j["parameters"] = ojson::parse(m.parameters_json);
  j["lidar_model"] = m.lidar_model ? ojson::parse(lidar_model_to_json(*m.lidar_model)) : ojson();
  if (m.extractor_name) {
    j["extractor"]["name"] = *m.extractor_name;
    j["extractor"]["params"] =
        m.extractor_params_json.empty() ? ojson::object() : ojson::parse(m.extractor_params_json);
  } else {
    j["extractor"] = ojson();
  }
  j["sessions"] = ojson::array();
  for (const auto& s : m.sessions_json) j["sessions"].push_back(ojson::parse(s));
  ojson& c = j["counts"];
  c["poses"] = m.counts.poses;
  c["keyframes"] = m.counts.keyframes;
  c["fingerprints"] = m.counts.fingerprints;
  c["aps"] = m.counts.aps;
  c["aps_with_position"] = m.counts.aps_with_position;
  c["map_points"] = m.counts.map_points;
  c["octomap_leaves"] = m.counts.octomap_leaves;
  j["layers"] = ojson::array();
  for (const auto& l : m.layers) {
    ojson lj;
    lj["name"] = l.name;
    lj["file"] = l.file;
    lj["sha256"] = l.sha256;
    lj["bytes"] = l.bytes;
    j["layers"].push_back(lj);
  }
  ojson timing = ojson::object();
  for (const auto& [key, text] : m.timing_json) timing[key] = ojson::parse(text);
  j["timing"] = timing;
  return j.dump(2) + "\n";
}

Manifest read_manifest(const std::string& text, const std::string& path) {
  const json j = io::parse_json_object(text, path);
  // Every key, type, range and internal sum first (manifest_schema.hpp): nothing below meets a negative count.
  check_manifest_schema(j, path);
  const io::JsonReader r(path);
  Manifest m;
  if (r.string(r.required(j, "format", ""), "format") != "radiomap-store") r.fail("format", "not 'radiomap-store'");
  m.schema_version = static_cast<int>(r.integer(r.required(j, "schema_version", ""), "schema_version", 0, 1 << 30));
  if (m.schema_version != kSchemaVersion)
    r.fail("schema_version", "schema " + std::to_string(m.schema_version) + " is not supported (this radiomap reads " +
                                 std::to_string(kSchemaVersion) + ")");
  m.tool_version = r.string(j, "tool_version", "", "");
  m.store_version = static_cast<int>(r.integer(r.required(j, "store_version", ""), "store_version", 1, 1 << 30));
  if (const json* p = io::JsonReader::optional(j, "parameters")) m.parameters_json = r.object(*p, "parameters").dump();
  const json& layers = r.array(r.required(j, "layers", ""), "layers");
  for (std::size_t i = 0; i < layers.size(); ++i) {
    const std::string p = io::JsonReader::index("layers", i);
    const json& l = r.object(layers[i], p);
    LayerInfo li;
    li.name = r.string(r.required(l, "name", p), io::JsonReader::join(p, "name"));
    li.file = r.string(r.required(l, "file", p), io::JsonReader::join(p, "file"));
    li.sha256 = r.string(r.required(l, "sha256", p), io::JsonReader::join(p, "sha256"));
    li.bytes = r.unsigned_integer(r.required(l, "bytes", p), io::JsonReader::join(p, "bytes"));
    m.layers.push_back(std::move(li));
  }
  const json& lm = r.required(j, "lidar_model", "");
  if (!lm.is_null()) m.lidar_model = lidar_model_from_json(r.object(lm, "lidar_model").dump(), path);
  const json& ex = r.required(j, "extractor", "");
  if (!ex.is_null()) {
    r.object(ex, "extractor");
    m.extractor_name = r.string(r.required(ex, "name", "extractor"), "extractor.name");
    m.extractor_params_json = r.object(r.required(ex, "params", "extractor"), "extractor.params").dump();
  }
  if (const json* s = io::JsonReader::optional(j, "sessions"))
    for (std::size_t i = 0; i < r.array(*s, "sessions").size(); ++i)
      m.sessions_json.push_back(r.object((*s)[i], io::JsonReader::index("sessions", i)).dump());
  const json& counts = r.object(r.required(j, "counts", ""), "counts");
  auto count = [&](const char* key, std::size_t& out, bool required) {
    const json* v = required ? &r.required(counts, key, "counts") : io::JsonReader::optional(counts, key);
    if (v) out = r.unsigned_integer(*v, io::JsonReader::join("counts", key));
  };
  count("poses", m.counts.poses, true);
  count("keyframes", m.counts.keyframes, true);
  count("fingerprints", m.counts.fingerprints, true);
  count("aps", m.counts.aps, true);
  count("aps_with_position", m.counts.aps_with_position, false);
  count("map_points", m.counts.map_points, false);
  count("octomap_leaves", m.counts.octomap_leaves, false);
  if (const json* t = io::JsonReader::optional(j, "timing"))
    for (auto it = r.object(*t, "timing").begin(); it != t->end(); ++it)
      m.timing_json.emplace_back(it.key(), it.value().dump());
  return m;
}

}  // namespace radiomap::maps::detail
