// verify validates manifest.json against its schema (issue 15, defect 6): 35 tampered manifests of a real store,
// each refused by verify naming the field (broken layer "manifest"), and never an exception other than InputError
// from Store::open (which info and every other reader use).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>

#include "../maps/fixture.hpp"
#include "common/test_util.hpp"
#include "radiomap/error.hpp"
#include "radiomap/io/text.hpp"
#include "radiomap/maps/build.hpp"
#include "radiomap/maps/store.hpp"
#include "radiomap/maps/verify.hpp"

namespace fs = std::filesystem;
using namespace radiomap;
using nlohmann::ordered_json;

namespace {

const fs::path& root() { return test_util::suite_dir("manifest"); }

const std::string& store() {
  static const std::string dir = [] {
    const auto s = fixture::write_survey((root() / "survey").string(), 30, 100.0, 0.0);
    maps::BuildRequest r;
    r.input.trajectory = s.trajectory;
    r.input.scans_dir = s.scans;
    r.input.wifi = {s.wifi};
    r.out_dir = (root() / "store").string();
    maps::build_store(r);
    return r.out_dir;
  }();
  return dir;
}

struct Tamper {
  std::string what;   ///< the tampering
  std::string field;  ///< the field the problem must name
  std::function<void(ordered_json&)> edit;
};

std::uint64_t u(const ordered_json& j) { return j.get<std::uint64_t>(); }

}  // namespace

TEST(ManifestSchema, TheUntouchedStoreVerifies) {
  const auto r = maps::verify_store(store());
  EXPECT_TRUE(r.ok) << r.broken_layer << ": " << r.problem;
}

TEST(ManifestSchema, EveryTamperedManifestFailsVerifyNamingTheField) {
  const ordered_json original = ordered_json::parse(io::read_file(store() + "/manifest.json"));
  const std::vector<Tamper> cases = {
      {"wifi_scans = -1", "sessions[0].counts.wifi_scans",
       [](ordered_json& m) { m["sessions"][0]["counts"]["wifi_scans"] = -1; }},
      {"map_points = \"\"", "counts.map_points", [](ordered_json& m) { m["counts"]["map_points"] = ""; }},
      {"counts.poses deleted", "counts.poses", [](ordered_json& m) { m["counts"].erase("poses"); }},
      {"map_points + 1", "counts.map_points",
       [](ordered_json& m) { m["counts"]["map_points"] = u(m["counts"]["map_points"]) + 1; }},
      {"octomap_leaves + 1", "counts.octomap_leaves",
       [](ordered_json& m) { m["counts"]["octomap_leaves"] = u(m["counts"]["octomap_leaves"]) + 1; }},
      {"octomap_leaves 0", "counts.octomap_leaves", [](ordered_json& m) { m["counts"]["octomap_leaves"] = 0; }},
      {"aps_with_position > aps", "counts.aps_with_position",
       [](ordered_json& m) { m["counts"]["aps_with_position"] = u(m["counts"]["aps"]) + 1; }},
      {"aps_with_position - 1", "counts.aps_with_position",
       [](ordered_json& m) { m["counts"]["aps_with_position"] = u(m["counts"]["aps_with_position"]) - 1; }},
      {"keyframes + 1", "counts.keyframes",
       [](ordered_json& m) { m["counts"]["keyframes"] = u(m["counts"]["keyframes"]) + 1; }},
      {"fingerprints + 1", "counts.fingerprints",
       [](ordered_json& m) { m["counts"]["fingerprints"] = u(m["counts"]["fingerprints"]) + 1; }},
      {"aps 1.5", "counts.aps", [](ordered_json& m) { m["counts"]["aps"] = 1.5; }},
      {"store_version 2", "store_version", [](ordered_json& m) { m["store_version"] = 2; }},
      {"schema_version 2", "schema_version", [](ordered_json& m) { m["schema_version"] = 2; }},
      {"format", "format", [](ordered_json& m) { m["format"] = "something-else"; }},
      {"tool_version 5", "tool_version", [](ordered_json& m) { m["tool_version"] = 5; }},
      {"voxel_m a string", "map.voxel_m", [](ordered_json& m) { m["parameters"]["map"]["voxel_m"] = "a"; }},
      {"parameters.octomap deleted", "parameters.octomap", [](ordered_json& m) { m["parameters"].erase("octomap"); }},
      {"lidar_model.rings 0", "lidar_model.rings", [](ordered_json& m) { m["lidar_model"]["rings"] = 0; }},
      {"extractor.name empty", "extractor.name", [](ordered_json& m) { m["extractor"]["name"] = ""; }},
      {"extractor 3", "extractor", [](ordered_json& m) { m["extractor"] = 3; }},
      {"sessions empty", "sessions", [](ordered_json& m) { m["sessions"] = ordered_json::array(); }},
      {"session number 1", "sessions[0].session", [](ordered_json& m) { m["sessions"][0]["session"] = 1; }},
      {"input sha256", "sessions[0].inputs[0].sha256",
       [](ordered_json& m) { m["sessions"][0]["inputs"][0]["sha256"] = "xyz"; }},
      {"input role", "sessions[0].inputs[0].role",
       [](ordered_json& m) { m["sessions"][0]["inputs"][0]["role"] = "bogus"; }},
      {"run poses 0", "sessions[0].runs[0].poses", [](ordered_json& m) { m["sessions"][0]["runs"][0]["poses"] = 0; }},
      {"run poses + 1 (and the total)", "sessions[0].runs[0].poses",
       [](ordered_json& m) {
         m["sessions"][0]["runs"][0]["poses"] = u(m["sessions"][0]["runs"][0]["poses"]) + 1;
         m["counts"]["poses"] = u(m["counts"]["poses"]) + 1;
       }},
      {"run trajectory not a layer", "sessions[0].runs[0].trajectory",
       [](ordered_json& m) { m["sessions"][0]["runs"][0]["trajectory"] = "nope.tum"; }},
      {"frames + 1", "sessions[0].counts.frames",
       [](ordered_json& m) { m["sessions"][0]["counts"]["frames"] = u(m["sessions"][0]["counts"]["frames"]) + 1; }},
      {"session keyframes + 1", "counts.keyframes",
       [](ordered_json& m) {
         m["sessions"][0]["counts"]["keyframes"] = u(m["sessions"][0]["counts"]["keyframes"]) + 1;
       }},
      {"layer file outside the store", "layers[0].file", [](ordered_json& m) { m["layers"][0]["file"] = "../x.tum"; }},
      {"layer bytes -5", "layers[0].bytes", [](ordered_json& m) { m["layers"][0]["bytes"] = -5; }},
      {"layer listed twice", "layers[2].name",
       [](ordered_json& m) { m["layers"][2]["name"] = m["layers"][1]["name"]; }},
      {"unknown layer name", "layers[1].name", [](ordered_json& m) { m["layers"][1]["name"] = "bogus"; }},
      {"timing not seconds", "timing.session_0.read_inputs",
       [](ordered_json& m) { m["timing"]["session_0"]["read_inputs"] = "x"; }},
      {"unknown root key", "extra", [](ordered_json& m) { m["extra"] = 1; }},
  };
  ASSERT_EQ(cases.size(), 35u);
  const fs::path copy = root() / "tampered";
  for (const auto& c : cases) {
    fs::remove_all(copy);
    fs::copy(store(), copy, fs::copy_options::recursive);
    ordered_json m = original;
    c.edit(m);
    std::ofstream(copy / "manifest.json") << m.dump(2) << "\n";
    const maps::VerifyResult r = maps::verify_store(copy.string());
    EXPECT_FALSE(r.ok) << c.what << ": verify passed";
    EXPECT_EQ(r.broken_layer, "manifest") << c.what << ": " << r.problem;
    EXPECT_NE(r.problem.find("'" + c.field + "'"), std::string::npos)
        << c.what << ": expected field '" << c.field << "' in: " << r.problem;
    // Store::open (info, query, render...) either opens it or refuses it as bad input, nothing else.
    try {
      maps::Store::open(copy.string());
    } catch (const InputError&) {
    }
  }
}
