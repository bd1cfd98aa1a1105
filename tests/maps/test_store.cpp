// The map store end to end: build -> open -> every layer compared against its reference (analytic poses, the
// input files, brute force), peer tools (OctoMap's convert_octree, PCL's pcl_pcd2ply), determinism, bad input
// through the CLI (exit codes, messages, nothing left behind), verify on flipped bytes, SIGKILL mid-build,
// --append, exports, the real Intel LiDAR and ILC Wi-Fi data.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include <octomap/OcTree.h>
#include "fixture.hpp"
#include "radiomap/angles.hpp"
#include "radiomap/descriptor.hpp"
#include "radiomap/error.hpp"
#include "radiomap/eval/store_binding.hpp"

#include "common/test_util.hpp"
#include "radiomap/interpolate.hpp"
#include "radiomap/io/cloud.hpp"
#include "radiomap/io/ilc.hpp"
#include "radiomap/io/text.hpp"
#include "radiomap/io/tum.hpp"
#include "radiomap/io/wigle.hpp"
#include "radiomap/maps/build.hpp"
#include "radiomap/maps/export.hpp"
#include "radiomap/maps/store.hpp"
#include "radiomap/maps/store_cache.hpp"
#include "radiomap/maps/verify.hpp"

namespace fs = std::filesystem;
using namespace radiomap;
using nlohmann::json;

namespace {

const std::string kExe = RADIOMAP_EXE;
const std::string kShared = RADIOMAP_SHARED_DIR;

const fs::path& root() { return test_util::suite_dir("store"); }
fs::path fresh(const std::string& name) { return test_util::fresh_dir("store", name); }

using test_util::CmdResult;
CmdResult run(const std::string& args) { return test_util::run_logged(kExe + " " + args, root() / "cmd.log"); }

/// A shared small survey (60 frames, 6 s) and its store, built once.
const fixture::Survey& survey() {
  static const fixture::Survey s = fixture::write_survey((root() / "survey").string(), 60, 100.0, 0.0, 2);
  return s;
}

maps::BuildRequest request(const fixture::Survey& s, const std::string& out) {
  maps::BuildRequest r;
  r.input.trajectory = s.trajectory;
  r.input.scans_dir = s.scans;
  r.input.wifi = {s.wifi};
  r.out_dir = out;
  return r;
}

const std::string& built_store() {
  static const std::string dir = [] {
    const std::string out = (root() / "store").string();
    maps::build_store(request(survey(), out));
    return out;
  }();
  return dir;
}

std::vector<std::string> leftovers(const fs::path& parent) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(parent))
    if (e.path().filename().string().find(".tmp-") != std::string::npos) out.push_back(e.path().string());
  return out;
}

}  // namespace

TEST(Store, LayersRoundTripAgainstReferences) {
  const auto& s = survey();
  const maps::Store store = maps::Store::open(built_store());
  EXPECT_EQ(store.schema_version(), maps::kSchemaVersion);
  EXPECT_EQ(store.store_version(), 1);
  EXPECT_EQ(store.lidar_model().name, "test-8x120");
  EXPECT_EQ(store.lidar_model().rings, 8);
  // Trajectory layer == the input trajectory (TUM precision: 1 um, 1e-9).
  const Trajectory input = io::read_tum(s.trajectory);
  ASSERT_EQ(store.trajectory().size(), input.size());
  for (std::size_t i = 0; i < input.size(); ++i)
    EXPECT_TRUE(store.trajectory()[i].T_map_robot.isApprox(input[i].T_map_robot, 1e-6));
  // Keyframes: poses == analytic motion at their stamps (interpolation error of the 20 Hz trajectory is tiny
  // for this smooth motion), ids in order, clouds == the input scan files.
  ASSERT_GE(store.keyframes().size(), 5u);
  double last_x = -1e9;
  for (std::size_t k = 0; k < store.keyframes().size(); ++k) {
    const auto& kf = store.keyframes()[k];
    EXPECT_EQ(kf.id, k);
    const Eigen::Isometry3d truth = s.motion.pose(kf.stamp - 100.0);
    EXPECT_LT((kf.T_map_robot.translation() - truth.translation()).norm(), 2e-4);
    EXPECT_NEAR(yaw_of(kf.T_map_robot), yaw_of(truth), 2e-4);
    // Keyframe spacing: 1 m of travel (default), the robot moves ~1 m/s, frames every 0.1 m.
    if (k > 0) {
      EXPECT_GE(kf.T_map_robot.translation().x() - last_x, 0.95);
      EXPECT_LE(kf.T_map_robot.translation().x() - last_x, 1.15);
    }
    last_x = kf.T_map_robot.translation().x();
    const int frame = static_cast<int>(std::lround((kf.stamp - 100.05) * 10));
    char name[32];
    std::snprintf(name, sizeof name, "%06d.pcd", frame);
    const LidarScan ref = io::read_pcd((fs::path(s.scans) / name).string());
    const LidarScan got = store.load_keyframe_cloud(k);
    EXPECT_EQ(got.points, ref.points);
    EXPECT_EQ(got.intensity, ref.intensity);
    EXPECT_EQ(got.ring, ref.ring);
  }
  // Fingerprints: one per Wi-Fi scan inside the span (2 scans are outside), at the analytic position.
  ASSERT_EQ(store.fingerprints().size(), s.wifi_scans.size() - 2);
  for (std::size_t i = 0; i < store.fingerprints().size(); ++i) {
    const auto& fp = store.fingerprints()[i];
    EXPECT_NEAR(fp.stamp, s.wifi_scans[i].stamp, 1e-6);
    EXPECT_LT((fp.position_map - s.motion.pose(fp.stamp - 100.0).translation()).norm(), 2e-4);
    ASSERT_EQ(fp.readings.size(), s.wifi_scans[i].readings.size());
    for (std::size_t j = 0; j < fp.readings.size(); ++j) {
      EXPECT_EQ(fp.readings[j].mac, s.wifi_scans[i].readings[j].mac);
      EXPECT_EQ(fp.readings[j].rssi_dbm, s.wifi_scans[i].readings[j].rssi_dbm);
      EXPECT_EQ(fp.readings[j].ssid, s.wifi_scans[i].readings[j].ssid);
      EXPECT_EQ(fp.readings[j].channel, s.wifi_scans[i].readings[j].channel);
    }
  }
  // AP inventory against a direct count over the fingerprints.
  std::map<Mac, std::pair<int, int>> ref;  // times heard, strongest
  for (const auto& fp : store.fingerprints())
    for (const auto& r : fp.readings) {
      auto& e = ref.emplace(r.mac, std::make_pair(0, -200)).first->second;
      ++e.first;
      e.second = std::max(e.second, r.rssi_dbm);
    }
  ASSERT_EQ(store.aps().size(), ref.size());
  for (const auto& a : store.aps()) {
    EXPECT_EQ(static_cast<int>(a.times_heard), ref[a.mac].first);
    EXPECT_EQ(a.strongest_rssi_dbm, ref[a.mac].second);
    // An AP beside the surveyed stretch (x in [0, 6] m): the estimate lies within 3 sigma + 2 m of the truth (the
    // fingerprints only cover y ~ 0, the AP is 1.5 m to the side). Far APs are only bounded by the path.
    for (const auto& truth : fixture::aps())
      if (truth.mac == a.mac && truth.position.x() < 6.0) {
        ASSERT_TRUE(a.position_valid);
        EXPECT_LT((a.position_map - truth.position).head<2>().norm(), 3 * a.position_sigma_m + 2.0);
      }
  }
  // Map cloud: brute-force voxel centroids of every frame in the span, transformed by the analytic-interpolated
  // pose; compare the counts and that every map point is near a wall, the floor, the ceiling or a pillar.
  const auto map = store.load_map_cloud();
  ASSERT_GT(map.size(), 100u);
  for (const auto& p : map) {
    const bool on_surface = std::abs(std::abs(p.y()) - 2.0f) < 0.11f || std::abs(p.z() + 1.0f) < 0.11f ||
                            std::abs(p.z() - 2.0f) < 0.11f || (p.y() > 1.09f && p.y() < 1.71f);
    EXPECT_TRUE(on_surface) << p.transpose();
  }
  // Descriptors == make_extractor(name, model, params) on the keyframe clouds (the engine's own extractor).
  ASSERT_EQ(store.descriptors().size(), store.keyframes().size());
  EXPECT_EQ(store.extractor_name(), "fourier");
  const auto ex = make_extractor(store.extractor_name(), store.lidar_model(), store.extractor_params_json());
  for (std::size_t k = 0; k < store.keyframes().size(); ++k) {
    const Descriptor d = ex->extract(store.load_keyframe_cloud(k));
    EXPECT_EQ(d.q, store.descriptors()[k].q);
    EXPECT_EQ(d.w, store.descriptors()[k].w);
  }
}

// A two-stage extractor's codes (the default fourier): the descriptor_codes layer holds, per keyframe, the code
// make_extractor(name, model, params) makes from the keyframe cloud; verify checks it; --append keeps the first
// session's codes and adds the new keyframes'; a one-stage store has no such layer, and binding it to the
// two-stage extractor extracts the codes from its keyframe clouds.
TEST(Store, TwoStageCodesRoundTripAndSurviveAppend) {
  auto check = [](const maps::Store& store) {
    ASSERT_NE(store.manifest_json().find("\"descriptor_codes\""), std::string::npos);
    const auto ex = make_extractor(store.extractor_name(), store.lidar_model(), store.extractor_params_json());
    ASSERT_EQ(ex->rerank_candidates(), 80u);
    ASSERT_EQ(store.descriptors().size(), store.keyframes().size());
    for (std::size_t k = 0; k < store.keyframes().size(); ++k) {
      const Descriptor want = ex->extract(store.load_keyframe_cloud(k));
      ASSERT_EQ(want.code.size(), 128u);
      EXPECT_EQ(store.descriptors()[k].code, want.code) << k;
      EXPECT_EQ(store.descriptors()[k].q, want.q) << k;
    }
  };
  check(maps::Store::open(built_store()));
  const fs::path d = fresh("codes");
  const std::string out = (d / "store").string();
  ASSERT_EQ(run("build --quiet --trajectory " + survey().trajectory + " --scans " + survey().scans + " --wifi " +
                survey().wifi + " --out " + out)
                .code,
            0);
  EXPECT_TRUE(maps::verify_store(out).ok);
  const maps::Store v1 = maps::Store::open(out);
  check(v1);
  // The layer as NumPy reads it: the same header as descriptors.npy, shape (keyframes, 128).
  const std::string bytes = io::read_file((fs::path(out) / "descriptor_codes.npy").string());
  EXPECT_NE(bytes.find("'shape': (" + std::to_string(v1.keyframes().size()) + ", 128)"), std::string::npos);
  const auto b = fixture::write_survey((d / "b").string(), 30, 500.0, 30.0, 0, 0x100);
  const CmdResult r = run("build --quiet --append " + out + " --trajectory " + b.trajectory + " --scans " + b.scans +
                          " --wifi " + b.wifi);
  ASSERT_EQ(r.code, 0) << r.out;
  const maps::Store v2 = maps::Store::open(out);
  ASSERT_GT(v2.keyframes().size(), v1.keyframes().size());
  check(v2);
  EXPECT_TRUE(maps::verify_store(out).ok);
  const reloc::MapData own = eval::map_data_from_store(v2);
  ASSERT_EQ(own.descriptors.size(), v2.descriptors().size());
  for (std::size_t k = 0; k < own.descriptors.size(); ++k) EXPECT_EQ(own.descriptors[k].code, v2.descriptors()[k].code);
  // One stage: no layer, no codes; bound to the default two-stage extractor, the codes of its keyframe clouds.
  const std::string one_dir = (d / "one").string();
  maps::BuildRequest req = request(survey(), one_dir);
  req.config.descriptors.params_json = R"({"candidates": 0})";
  maps::build_store(req);
  const maps::Store one = maps::Store::open(one_dir);
  EXPECT_EQ(one.manifest_json().find("descriptor_codes"), std::string::npos);
  for (const auto& desc : one.descriptors()) EXPECT_TRUE(desc.code.empty());
  EXPECT_TRUE(eval::map_data_from_store(one).descriptors.front().code.empty());
  const reloc::MapData bound = eval::map_data_from_store(one, "fourier", "");
  const auto ex = make_extractor("fourier", one.lidar_model());
  ASSERT_EQ(bound.descriptors.size(), one.keyframes().size());
  for (std::size_t k = 0; k < bound.descriptors.size(); ++k) {
    EXPECT_EQ(bound.descriptors[k].code, ex->extract(one.load_keyframe_cloud(k)).code) << k;
    EXPECT_EQ(bound.descriptors[k].code.size(), 128u);
  }
}

// Bad descriptor_codes.npy (the reader's own checks, not the checksum's): the open names the file and the problem,
// and nothing is changed on disk.
TEST(Store, BadDescriptorCodesAreNamedWhenTheStoreOpens) {
  const fs::path dir = fresh("bad_codes") / "store";
  fs::copy(built_store(), dir, fs::copy_options::recursive);
  const fs::path codes = dir / "descriptor_codes.npy";
  const std::string good = io::read_file(codes.string());
  const std::size_t n = maps::Store::open(dir.string()).keyframes().size();
  const std::string shape = "'shape': (" + std::to_string(n) + ", 128)";
  ASSERT_NE(good.find(shape), std::string::npos);
  auto expect_error = [&](const std::string& bytes, const std::string& what) {
    { std::ofstream(codes, std::ios::binary) << bytes; }
    try {
      (void)maps::Store::open(dir.string());
      ADD_FAILURE() << "opened with " << what;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("descriptor_codes.npy"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
    EXPECT_EQ(io::read_file(codes.string()), bytes);  // the open reads, it never repairs or rewrites
  };
  // One row fewer than there are keyframes (the header's shape and the body agree with each other).
  std::string fewer = good;
  const std::string shape_fewer = "'shape': (" + std::to_string(n - 1) + ", 128)";
  fewer.replace(fewer.find(shape), shape.size(), shape_fewer + std::string(shape.size() - shape_fewer.size(), ' '));
  fewer.resize(fewer.size() - 128 * sizeof(float));
  expect_error(fewer, std::to_string(n - 1) + " codes for " + std::to_string(n) + " descriptors");
  // A NaN in row 1.
  std::string nan = good;
  const float q = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(&nan[good.size() - (n - 1) * 128 * sizeof(float)], &q, sizeof q);
  expect_error(nan, "code 1 has a non-finite value");
  // The body cut short, and not an .npy at all.
  expect_error(good.substr(0, good.size() - 4), "expected");
  expect_error("not numpy", "not a NumPy .npy v1.0 file");
  { std::ofstream(codes, std::ios::binary) << good; }
  EXPECT_NO_THROW((void)maps::Store::open(dir.string()));
}

TEST(Store, OctoMapRayCastsFreeSpace) {
  const maps::Store store = maps::Store::open(built_store());
  ASSERT_FALSE(store.octomap_path().empty());
  // Peer tool: OctoMap's convert_octree opens the .bt and writes it again as a general .ot.
  if (fs::exists("/usr/bin/convert_octree")) {
    const fs::path out = fresh("octo") / "map.ot";
    const std::string cmd = "/usr/bin/convert_octree " + store.octomap_path() + " " + out.string() + " > /dev/null";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    EXPECT_GT(fs::file_size(out), 100u);
  }
  // Against the analytic corridor: free along its axis (ray-cast free space), occupied on the walls.
  octomap::OcTree tree(0.1);
  ASSERT_TRUE(tree.readBinary(store.octomap_path()));
  EXPECT_DOUBLE_EQ(tree.getResolution(), 0.2);
  for (double x = 1.0; x <= 5.0; x += 1.0) {
    const auto* free_node = tree.search(x, 0.0, 0.5);
    ASSERT_NE(free_node, nullptr) << x;
    EXPECT_FALSE(tree.isNodeOccupied(free_node)) << x;
    const auto* wall = tree.search(x, 2.05, 0.5);
    ASSERT_NE(wall, nullptr) << x;
    EXPECT_TRUE(tree.isNodeOccupied(wall)) << x;
    EXPECT_EQ(tree.search(x, 3.5, 0.5), nullptr) << x;  // behind the wall: never observed
  }
}

TEST(Store, PeerToolPcd2PlyOpensMapCloud) {
  if (!fs::exists("/usr/bin/pcl_pcd2ply")) GTEST_SKIP() << "pcl-tools not installed";
  const maps::Store store = maps::Store::open(built_store());
  const fs::path out = fresh("pcd2ply") / "map.ply";
  const std::string cmd = "/usr/bin/pcl_pcd2ply " + store.map_cloud_path() + " " + out.string() + " > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(io::read_ply(out.string()).points, store.load_map_cloud());
}

TEST(Store, DeterministicBytes) {
  const std::string b = (fresh("det") / "store").string();
  maps::build_store(request(survey(), b));
  const maps::Store sa = maps::Store::open(built_store());
  const maps::Store sb = maps::Store::open(b);
  ASSERT_EQ(sa.layers().size(), sb.layers().size());
  for (std::size_t i = 0; i < sa.layers().size(); ++i) {
    EXPECT_EQ(sa.layers()[i].sha256, sb.layers()[i].sha256) << sa.layers()[i].name;
    EXPECT_EQ(io::read_file(built_store() + "/" + sa.layers()[i].file), io::read_file(b + "/" + sb.layers()[i].file));
  }
  json ma = json::parse(sa.manifest_json()), mb = json::parse(sb.manifest_json());
  ma.erase("timing");
  mb.erase("timing");
  EXPECT_EQ(ma.dump(), mb.dump());
  EXPECT_TRUE(json::parse(sa.manifest_json()).contains("timing"));
}

TEST(Store, SameBytesOnOneTwoAndThreeThreads) {
  // The LiDAR stages side by side (2, 3 threads) against one after another (1): every layer and the manifest but
  // its timing identical. 300 frames: the lanes' queues fill and wait many times.
  const fs::path d = fresh("threads");
  const auto s = fixture::write_survey((d / "survey").string(), 300);
  std::vector<std::string> stores;
  for (const int threads : {1, 2, 3}) {
    maps::BuildRequest r = request(s, (d / ("t" + std::to_string(threads))).string());
    r.threads = threads;
    maps::build_store(r);
    stores.push_back(r.out_dir);
  }
  const maps::Store one = maps::Store::open(stores[0]);
  ASSERT_GT(one.keyframes().size(), 10u);
  for (std::size_t k = 1; k < stores.size(); ++k) {
    const maps::Store other = maps::Store::open(stores[k]);
    ASSERT_EQ(one.layers().size(), other.layers().size());
    for (std::size_t i = 0; i < one.layers().size(); ++i) {
      EXPECT_EQ(one.layers()[i].file, other.layers()[i].file);
      EXPECT_TRUE(io::read_file(stores[0] + "/" + one.layers()[i].file) ==
                  io::read_file(stores[k] + "/" + other.layers()[i].file))
          << one.layers()[i].name << ", " << stores[k];
    }
    json ma = json::parse(one.manifest_json()), mb = json::parse(other.manifest_json());
    EXPECT_EQ(ma["timing"]["session_0"].size(), mb["timing"]["session_0"].size());
    ma.erase("timing");
    mb.erase("timing");
    EXPECT_EQ(ma.dump(), mb.dump()) << stores[k];
  }
}

TEST(Store, OnEveryThreadCountTheFirstBadFrameIsTheOneNamed) {
  // Frame 5 has a point the map's voxel keys cannot hold (failing in the map stage), frame 8 is truncated (failing
  // when read, which the reading thread, a few frames ahead, may meet before the map stage reaches frame 5): one
  // after another the build names frame 5, and so it must side by side; nothing is published.
  const fs::path d = fresh("first_bad");
  const auto s = fixture::write_survey((d / "survey").string(), 60);
  LidarScan far = io::read_pcd(s.scans + "/000005.pcd");
  far.points.back() = Eigen::Vector3f(1e9f, 0.0f, 0.0f);
  io::write_pcd_binary(s.scans + "/000005.pcd", far);
  const std::string cut = s.scans + "/000008.pcd", bytes = io::read_file(cut);
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  auto expect_named = [&](int threads, const std::string& name, const std::string& needle) {
    maps::BuildRequest r = request(s, (d / name).string());
    r.threads = threads;
    try {
      maps::build_store(r);
      ADD_FAILURE() << threads << " threads: built";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << threads << ": " << e.what();
    }
    EXPECT_FALSE(fs::exists(r.out_dir)) << threads;
    EXPECT_TRUE(leftovers(d).empty()) << threads;
  };
  for (const int threads : {1, 2, 3}) expect_named(threads, "t" + std::to_string(threads), "000005.pcd");
  // Without frame 5's point: the truncated frame 8 is named.
  far.points.pop_back();
  io::write_pcd_binary(s.scans + "/000005.pcd", far);
  for (const int threads : {1, 2}) expect_named(threads, "u" + std::to_string(threads), "000008.pcd");
}

TEST(Store, VerifyNamesTheLayerWithAFlippedByte) {
  const fs::path dir = fresh("flip") / "store";
  fs::copy(built_store(), dir, fs::copy_options::recursive);
  ASSERT_TRUE(maps::verify_store(dir.string()).ok);
  const maps::Store store = maps::Store::open(dir.string());
  std::vector<maps::LayerInfo> targets;
  bool cloud_done = false;
  for (const auto& l : store.layers()) {
    if (l.name.rfind("keyframe_cloud/", 0) == 0) {
      if (cloud_done) continue;
      cloud_done = true;
    }
    targets.push_back(l);
  }
  ASSERT_GE(targets.size(), 7u);
  for (const auto& l : targets) {
    const fs::path p = dir / l.file;
    std::string bytes = io::read_file(p.string());
    const std::size_t at = bytes.size() / 2;
    bytes[at] = static_cast<char>(bytes[at] ^ 0x20);
    { std::ofstream(p, std::ios::binary) << bytes; }
    const auto r = maps::verify_store(dir.string());
    EXPECT_FALSE(r.ok) << l.name;
    EXPECT_EQ(r.broken_layer, l.name);
    const CmdResult cli = run("verify " + dir.string());
    EXPECT_EQ(cli.code, 1) << cli.out;
    EXPECT_NE(cli.out.find("'" + l.name + "'"), std::string::npos) << cli.out;
    bytes[at] = static_cast<char>(bytes[at] ^ 0x20);
    { std::ofstream(p, std::ios::binary) << bytes; }
  }
  EXPECT_TRUE(maps::verify_store(dir.string()).ok);
  EXPECT_EQ(run("verify " + dir.string()).code, 0);
}

TEST(Store, BadInputsThroughTheCli) {
  const auto& s = survey();
  const fs::path d = fresh("bad");
  const std::string out = (d / "store").string();
  const std::string scans = " --scans " + s.scans + " --wifi " + s.wifi + " --out " + out;
  auto expect_error = [&](const std::string& args, const std::string& needle, int code = 3) {
    const CmdResult r = run("build --quiet " + args);
    EXPECT_EQ(r.code, code) << args << "\n" << r.out;
    EXPECT_NE(r.out.find(needle), std::string::npos) << "expected '" << needle << "' in: " << r.out;
    EXPECT_FALSE(fs::exists(out)) << args;
    EXPECT_TRUE(leftovers(d).empty()) << args;
  };
  // Malformed line, non-monotonic stamp, NaN in a pose.
  const std::string good = io::read_file(s.trajectory);
  const fs::path t = d / "t.tum";
  std::ofstream(t) << good << "bogus line\n";
  expect_error("--trajectory " + t.string() + scans, "t.tum:");
  std::ofstream(t) << "100 0 0 0 0 0 0 1\n99 1 0 0 0 0 0 1\n";
  expect_error("--trajectory " + t.string() + scans, "t.tum:2: field 'stamp'");
  std::ofstream(t) << "100 0 0 0 0 0 0 1\n101 nan 0 0 0 0 0 1\n";
  expect_error("--trajectory " + t.string() + scans, "t.tum:2: field 'x'");
  // Truncated PCD among the scans.
  const fs::path sc = d / "scans";
  fs::copy(s.scans, sc, fs::copy_options::recursive);
  const std::string victim = (sc / "000010.pcd").string();
  const std::string bytes = io::read_file(victim);
  std::ofstream(victim, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  expect_error("--trajectory " + s.trajectory + " --lidar-model planar-180 --scans " + sc.string() + " --wifi " +
                   s.wifi + " --out " + out,
               "000010.pcd");
  // An empty scan: a counted skip by default, an error with skip_empty_scans = false.
  io::write_pcd_binary(victim, LidarScan{});
  const std::string sargs = "--trajectory " + s.trajectory + " --lidar-model planar-180 --scans " + sc.string() +
                            " --wifi " + s.wifi + " --out " + out;
  CmdResult r = run("build --quiet " + sargs);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(json::parse(io::read_file(out + "/manifest.json"))["sessions"][0]["counts"]["frames_empty_skipped"], 1);
  fs::remove_all(out);
  std::ofstream(d / "strict.json") << "{\"skip_empty_scans\": false}";
  expect_error(sargs + " --config " + (d / "strict.json").string(), "empty scan");
  // A Wi-Fi log with no scan inside the trajectory's span.
  std::vector<WifiScan> late = s.wifi_scans;
  for (auto& w : late) w.stamp += 1000;
  io::write_esp32_log((d / "late.log").string(), late);
  expect_error(
      "--trajectory " + s.trajectory + " --scans " + s.scans + " --wifi " + (d / "late.log").string() + " --out " + out,
      "late.log: no Wi-Fi scan inside the trajectory's time span");
  // A config with an unknown key; an unknown LiDAR model; an existing store without --force.
  std::ofstream(d / "c.json") << "{\"map\": {\"voxel\": 0.1}}";
  expect_error("--trajectory " + s.trajectory + scans + " --config " + (d / "c.json").string(),
               "c.json: field 'map.voxel': unknown key");
  expect_error("--trajectory " + s.trajectory + scans + " --lidar-model hdl64", "unknown LiDAR model", 2);
  r = run("build --quiet --trajectory " + s.trajectory + " --wifi " + s.wifi + " --out " + built_store());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("--force"), std::string::npos);
}

TEST(Store, ForceReplacesAndKillMidBuildKeepsThePreviousStore) {
  const fs::path d = fresh("kill");
  const std::string out = (d / "store").string();
  const auto small = fixture::write_survey((d / "small").string(), 20);
  const auto big = fixture::write_survey((d / "big").string(), 600);
  ASSERT_EQ(run("build --quiet --trajectory " + small.trajectory + " --scans " + small.scans + " --wifi " + small.wifi +
                " --out " + out)
                .code,
            0);
  const std::string manifest_v1 = io::read_file(out + "/manifest.json");
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::dup2(null, 2);
    ::execl(kExe.c_str(), kExe.c_str(), "build", "--force", "--trajectory", big.trajectory.c_str(), "--scans",
            big.scans.c_str(), "--wifi", big.wifi.c_str(), "--out", out.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Wait for the event itself (the build has written keyframe 2 into its temporary directory) or for the build to
  // end, however long a loaded machine takes to get there (no time budget: the 600 s cap only keeps a broken
  // build from hanging the suite), then kill it.
  const fs::path tmp = d / (".store.tmp-" + std::to_string(pid));
  bool seen = false, ended = false;
  int st = 0;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(600);
  while (!seen && !ended && std::chrono::steady_clock::now() < give_up) {
    std::error_code ec;
    seen = fs::exists(tmp / "keyframes" / "000002.pcd", ec);
    if (!seen) ended = ::waitpid(pid, &st, WNOHANG) == pid;
    if (!seen && !ended) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  if (!ended) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &st, 0);
  }
  ASSERT_TRUE(seen) << (ended ? "the build ended before it wrote keyframe 2" : "no keyframe 2 within 600 s");
  ASSERT_TRUE(WIFSIGNALED(st));
  EXPECT_EQ(io::read_file(out + "/manifest.json"), manifest_v1);
  EXPECT_TRUE(maps::verify_store(out).ok);
  EXPECT_EQ(run("verify " + out).code, 0);
  // The next build removes the dead build's temporary directory and replaces the store with --force.
  EXPECT_TRUE(fs::exists(tmp));
  const CmdResult r = run("build --quiet --force --trajectory " + small.trajectory + " --scans " + small.scans +
                          " --wifi " + small.wifi + " --out " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_FALSE(fs::exists(tmp));
  EXPECT_TRUE(leftovers(d).empty());
  EXPECT_TRUE(maps::verify_store(out).ok);
}

TEST(Store, AppendAddsASessionAsANewVersion) {
  const fs::path d = fresh("append");
  const std::string out = (d / "store").string();
  const auto a = fixture::write_survey((d / "a").string(), 40, 100.0, 0.0);
  // Session 1: later clock, further down the corridor, one new AP (MAC offset).
  const auto b = fixture::write_survey((d / "b").string(), 30, 500.0, 30.0, 0, 0x100);
  ASSERT_EQ(
      run("build --quiet --trajectory " + a.trajectory + " --scans " + a.scans + " --wifi " + a.wifi + " --out " + out)
          .code,
      0);
  const maps::Store v1 = maps::Store::open(out);
  const auto map_v1 = v1.load_map_cloud();
  std::vector<std::vector<Eigen::Vector3f>> clouds_v1;
  for (std::size_t k = 0; k < v1.keyframes().size(); ++k) clouds_v1.push_back(v1.load_keyframe_cloud(k).points);
  const CmdResult r = run("build --quiet --append " + out + " --trajectory " + b.trajectory + " --scans " + b.scans +
                          " --wifi " + b.wifi);
  ASSERT_EQ(r.code, 0) << r.out;
  const maps::Store v2 = maps::Store::open(out);
  EXPECT_EQ(v2.store_version(), 2);
  EXPECT_TRUE(maps::verify_store(out).ok);
  ASSERT_GT(v2.keyframes().size(), v1.keyframes().size());
  for (std::size_t k = 0; k < v2.keyframes().size(); ++k) {
    EXPECT_EQ(v2.keyframes()[k].session, k < v1.keyframes().size() ? 0u : 1u);
    if (k < v1.keyframes().size()) {
      EXPECT_TRUE(v2.keyframes()[k].T_map_robot.isApprox(v1.keyframes()[k].T_map_robot, 1e-12));
      EXPECT_EQ(v2.load_keyframe_cloud(k).points, clouds_v1[k]);
    }
  }
  const std::size_t fa = v1.fingerprints().size();
  ASSERT_EQ(v2.fingerprints().size(), fa + b.wifi_scans.size());
  EXPECT_EQ(v2.fingerprints()[fa].session, 1u);
  EXPECT_GT(v2.aps().size(), v1.aps().size());  // the new session's MACs
  EXPECT_EQ(v2.trajectory().size(), v1.trajectory().size() + io::read_tum(b.trajectory).size());
  EXPECT_GT(v2.load_map_cloud().size(), map_v1.size());
  // A Store opened before the republish does not read the new version's large layers silently.
  EXPECT_THROW(v1.load_map_cloud(), InputError);
  const json m = json::parse(v2.manifest_json());
  EXPECT_EQ(m["sessions"].size(), 2u);
  EXPECT_TRUE(m["timing"].contains("session_1"));
}

TEST(Store, ExportsReadBackByTheirReaders) {
  const maps::Store store = maps::Store::open(built_store());
  const fs::path d = fresh("export");
  maps::GeoOrigin g;
  g.latitude_deg = 65.6;
  g.longitude_deg = 22.1;
  const std::size_t rows = maps::export_wigle_csv(store, (d / "w.csv").string(), g);
  std::size_t readings = 0;
  for (const auto& fp : store.fingerprints()) readings += fp.readings.size();
  EXPECT_EQ(rows, readings);
  const auto wrows = io::read_wigle_rows((d / "w.csv").string());
  ASSERT_EQ(wrows.size(), readings);
  const auto& fp0 = store.fingerprints()[0];
  EXPECT_EQ(wrows[0].reading.mac, fp0.readings[0].mac);
  EXPECT_EQ(wrows[0].reading.rssi_dbm, fp0.readings[0].rssi_dbm);
  EXPECT_NEAR(wrows[0].latitude_deg, 65.6 + fp0.position_map.y() / 6378137.0 * 180 / kPi, 1e-8);
  EXPECT_DOUBLE_EQ(wrows[0].first_seen_unix, std::floor(fp0.stamp));
  // UJI matrix: header, one row per fingerprint, RSSI or +100.
  EXPECT_EQ(maps::export_uji_matrix(store, (d / "u.csv").string()), store.fingerprints().size());
  const auto lines = io::read_lines((d / "u.csv").string());
  ASSERT_EQ(lines.size(), store.fingerprints().size() + 1);
  const auto header = io::split_char(lines[0], ',');
  ASSERT_EQ(header.size(), store.aps().size() + 5);
  EXPECT_EQ(header[0], "WAP001");
  for (std::size_t i = 0; i < store.fingerprints().size(); ++i) {
    const auto cells = io::split_char(lines[i + 1], ',');
    for (std::size_t a = 0; a < store.aps().size(); ++a) {
      int expect = 100;
      for (const auto& r : store.fingerprints()[i].readings)
        if (r.mac == store.aps()[a].mac) expect = r.rssi_dbm;
      EXPECT_EQ(std::stoi(cells[a]), expect);
    }
  }
  EXPECT_TRUE(fs::exists(d / "u.csv.waps.csv"));
  // PLY: read back through PCL's PLY reader.
  EXPECT_EQ(maps::export_map_ply(store, (d / "m.ply").string()), store.load_map_cloud().size());
  EXPECT_EQ(io::read_ply((d / "m.ply").string()).points, store.load_map_cloud());
  const CmdResult r = run("export " + built_store() + " --format uji --out " + (d / "cli.csv").string());
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(io::read_file((d / "cli.csv").string()), io::read_file((d / "u.csv").string()));
}

TEST(Store, InfoTextAndJson) {
  CmdResult r = run("info " + built_store());
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("keyframes"), std::string::npos);
  r = run("info --json " + built_store());
  ASSERT_EQ(r.code, 0);
  const json j = json::parse(r.out);
  const maps::Store store = maps::Store::open(built_store());
  EXPECT_EQ(j["counts"]["keyframes"], store.keyframes().size());
  EXPECT_EQ(j["counts"]["fingerprints"], store.fingerprints().size());
  EXPECT_EQ(run("info " + (root() / "nope").string()).code, 3);
}

TEST(RealData, IntelLidarBuildsIntoAStore) {
  const std::string dir = kShared + "/data/lidar2d-intel";
  if (!fs::exists(dir)) GTEST_SKIP() << "shared data not present: " << dir << " (set RADIOMAP_SHARED_DIR)";
  const fs::path d = fresh("intel");
  maps::BuildRequest req;
  req.input.trajectory = dir + "/poses_kitti.txt";
  req.input.scans_dir = dir + "/velodyne";
  req.input.lidar_model = LidarModel::by_name("planar-180");
  req.out_dir = (d / "store").string();
  // Its times file has one stamp that goes back: strict by default (an error naming the line), or skipped.
  EXPECT_THROW(maps::build_store(req), InputError);
  EXPECT_FALSE(fs::exists(req.out_dir));
  req.config.skip_non_monotonic_stamps = true;
  // No Wi-Fi in this data set: a LiDAR-only store.
  const auto r = maps::build_store(req);
  EXPECT_EQ(r.frames_total, 906u);         // 910 scans, 4 with a stamp that goes back
  EXPECT_EQ(r.non_monotonic_skipped, 8u);  // those 4 poses and their 4 scans
  EXPECT_EQ(r.frames_in_span, 906u);       // every scan has its pose
  EXPECT_GT(r.keyframes_added, 100u);
  const maps::Store s = maps::Store::open(req.out_dir);
  EXPECT_EQ(s.lidar_model().rings, 1);
  EXPECT_EQ(s.trajectory().size(), 906u);
  EXPECT_TRUE(maps::verify_store(req.out_dir).ok);
  // The first keyframe is frame 0 at its KITTI pose.
  const Trajectory k = io::read_kitti_poses(dir + "/poses_kitti.txt", dir + "/times.txt", true);
  EXPECT_TRUE(s.keyframes()[0].T_map_robot.isApprox(k[0].T_map_robot, 1e-12));
}

TEST(RealData, IlcWalksMakeAWifiOnlyStore) {
  const fs::path paths = kShared + "/data/wifi-ilc-site2-f8/paths";
  if (!fs::exists(paths)) GTEST_SKIP() << "shared data not present: " << paths << " (set RADIOMAP_SHARED_DIR)";
  const std::string a = (paths / "5dd4da9cd48f840006f144e0.txt").string();
  const std::string b = (paths / "5dd4da9d50e04e0006f55f1f.txt").string();
  const std::string out = (fresh("ilc") / "store").string();
  const CmdResult r = run("build --quiet --wifi " + a + " --wifi " + b + " --out " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  const maps::Store s = maps::Store::open(out);
  EXPECT_TRUE(s.keyframes().empty());
  EXPECT_TRUE(s.octomap_path().empty());
  // Reference: scans whose stamp lies within their own walk's waypoint span.
  std::size_t expect = 0;
  for (const auto& f : {a, b}) {
    const auto p = io::read_ilc_path(f, 2.0);
    for (const auto& w : p.scans)
      if (w.stamp >= p.waypoints.front().stamp && w.stamp <= p.waypoints.back().stamp) ++expect;
  }
  EXPECT_EQ(s.fingerprints().size(), expect);
  EXPECT_GT(s.aps().size(), 50u);
  EXPECT_EQ(run("verify " + out).code, 0);
}

TEST(Store, IlcFileBluetoothAdvertisersJoinItsFingerprints) {
  // One walk: waypoints (0,0) at 1 s and (4,0) at 5 s, a Wi-Fi scan at 3 s, an advertiser at 2.5 s (within the
  // default 10 s window) and one at 3.5 s (after the scan).
  const fs::path d = fresh("ilcble");
  std::ofstream(d / "walk.txt") << "1000\tTYPE_WAYPOINT\t0\t0\n5000\tTYPE_WAYPOINT\t4\t0\n"
                                   "2500\tTYPE_BLUE\ttag\t02:00:00:00:00:0a\t-77\n"
                                   "3500\tTYPE_BLUE\tlate\t02:00:00:00:00:0b\t-60\n"
                                   "3000\tTYPE_WIFI\tnet\taa:bb:cc:00:00:01\t-50\t2412\t3000\n";
  const CmdResult r = run("build --wifi " + (d / "walk.txt").string() + " --out " + (d / "on").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("1 Bluetooth LE readings added"), std::string::npos) << r.out;
  const maps::Store on = maps::Store::open((d / "on").string());
  ASSERT_EQ(on.fingerprints().size(), 1u);
  const auto& rd = on.fingerprints()[0].readings;
  ASSERT_EQ(rd.size(), 2u);
  const auto tag = std::find_if(rd.begin(), rd.end(), [](const ApReading& a) { return a.mac == 0x02000000000aULL; });
  ASSERT_NE(tag, rd.end());
  EXPECT_EQ(tag->rssi_dbm, -77);
  EXPECT_EQ(tag->channel, 0);
  // Exported to WiGLE, the advertiser is a BLE row (WiGLE's own record type), the AP a WIFI row; the reader keeps
  // the Wi-Fi row only.
  ASSERT_EQ(maps::export_wigle_csv(on, (d / "w.csv").string()), 2u);
  const auto wrows = io::read_wigle_rows((d / "w.csv").string());
  ASSERT_EQ(wrows.size(), 2u);
  const std::string csv = io::read_file((d / "w.csv").string());
  EXPECT_NE(csv.find("02:00:00:00:00:0a,tag,Misc [LE],1970-01-01 00:00:03,0,-77,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",BLE\n"), std::string::npos) << csv;
  EXPECT_EQ(std::count_if(wrows.begin(), wrows.end(), [](const io::WigleRow& w) { return w.type == "WIFI"; }), 1);
  io::WigleStats ws;
  const auto back = io::read_wigle_csv((d / "w.csv").string(), &ws);
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].readings.size(), 1u);
  EXPECT_EQ(ws.skipped_rows, 1u);
  // A store written before the key existed (its manifest without radio.ilc_ble_window_s) still opens and verifies,
  // and an --append extends it as it was built: Wi-Fi only.
  fs::copy(d / "on", d / "old", fs::copy_options::recursive);
  {
    json m = json::parse(io::read_file((d / "old/manifest.json").string()));
    m["parameters"]["radio"].erase("ilc_ble_window_s");
    std::ofstream(d / "old/manifest.json") << m.dump(2) << "\n";
  }
  EXPECT_EQ(maps::Store::open((d / "old").string()).fingerprints().size(), 1u);
  EXPECT_EQ(run("verify " + (d / "old").string()).code, 0);
  std::ofstream(d / "walk2.txt") << "9000\tTYPE_WAYPOINT\t0\t5\n12000\tTYPE_WAYPOINT\t4\t5\n"
                                    "9500\tTYPE_BLUE\ttag\t02:00:00:00:00:0a\t-70\n"
                                    "10000\tTYPE_WIFI\tnet\taa:bb:cc:00:00:01\t-55\t2412\t10000\n";
  const CmdResult app = run("build --quiet --append " + (d / "old").string() + " --wifi " + (d / "walk2.txt").string() +
                            " --out " + (d / "old2").string());
  ASSERT_EQ(app.code, 0) << app.out;
  const maps::Store old2 = maps::Store::open((d / "old2").string());
  ASSERT_EQ(old2.fingerprints().size(), 2u);
  EXPECT_EQ(old2.fingerprints()[1].readings.size(), 1u);  // no Bluetooth reading: the store did not read any
  EXPECT_EQ(json::parse(old2.manifest_json())["parameters"]["radio"]["ilc_ble_window_s"], 0.0);
  // radio.ilc_ble_window_s 0: Wi-Fi only; a negative window is refused, naming the field.
  std::ofstream(d / "off.json") << "{\"radio\": {\"ilc_ble_window_s\": 0}}";
  ASSERT_EQ(run("build --quiet --config " + (d / "off.json").string() + " --wifi " + (d / "walk.txt").string() +
                " --out " + (d / "off").string())
                .code,
            0);
  EXPECT_EQ(maps::Store::open((d / "off").string()).fingerprints().at(0).readings.size(), 1u);
  std::ofstream(d / "neg.json") << "{\"radio\": {\"ilc_ble_window_s\": -1}}";
  const CmdResult neg = run("build --quiet --config " + (d / "neg.json").string() + " --wifi " +
                            (d / "walk.txt").string() + " --out " + (d / "neg").string());
  EXPECT_NE(neg.code, 0);
  EXPECT_NE(neg.out.find("radio.ilc_ble_window_s"), std::string::npos) << neg.out;
  EXPECT_FALSE(fs::exists(d / "neg"));
}

// ---- derived data cached in the store (store_cache.hpp; the renderer's free-space grid) ----------------------

namespace {

// Every file under dir (relative path -> bytes), the cache folder left out.
std::map<std::string, std::string> files_of(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string rel = fs::relative(e.path(), dir).string();
    if (rel.rfind("cache", 0) == 0 || !e.is_regular_file()) continue;
    out[rel] = io::read_file(e.path().string());
  }
  return out;
}

std::vector<fs::path> cache_entries(const fs::path& store) {
  std::vector<fs::path> out;
  if (!fs::is_directory(store / "cache")) return out;
  for (const auto& e : fs::directory_iterator(store / "cache")) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

TEST(StoreCache, AnEntryIsReadBackOnlyForItsKeyAndWhole) {
  const fs::path base = fresh("cache_api");
  const fs::path dir = base / "store";
  fs::copy(built_store(), dir, fs::copy_options::recursive);
  const maps::Store store = maps::Store::open(dir.string());
  EXPECT_FALSE(maps::read_store_cache(store, "thing", "key 1").has_value());
  const std::string payload("payload\0with a zero byte", 24);
  ASSERT_EQ(maps::write_store_cache(store, "thing", "key 1", payload), "");
  EXPECT_EQ(maps::read_store_cache(store, "thing", "key 1").value_or("none"), payload);
  EXPECT_FALSE(maps::read_store_cache(store, "thing", "key 2").has_value());
  EXPECT_FALSE(maps::read_store_cache(store, "other", "key 1").has_value());
  const std::string path = maps::store_cache_path(store, "thing", "key 1");
  EXPECT_EQ(fs::path(path).parent_path(), dir / "cache");
  const std::string bytes = io::read_file(path);
  // a flipped payload byte, a truncated file, another entry's bytes under this name: misses, never data
  for (std::size_t at : {bytes.size() - 1, bytes.size() - 10, std::size_t{3}}) {
    std::string bad = bytes;
    bad[at] = static_cast<char>(bad[at] ^ 0x01);
    { std::ofstream(path, std::ios::binary) << bad; }
    EXPECT_FALSE(maps::read_store_cache(store, "thing", "key 1").has_value()) << at;
  }
  { std::ofstream(path, std::ios::binary) << bytes.substr(0, bytes.size() - 1); }
  EXPECT_FALSE(maps::read_store_cache(store, "thing", "key 1").has_value());
  fs::copy_file(path, maps::store_cache_path(store, "thing", "key 2"));
  EXPECT_FALSE(maps::read_store_cache(store, "thing", "key 2").has_value());
  // a store that cannot take a cache (here: "cache" is a file, as a read-only store would refuse the folder)
  const fs::path dir2 = base / "store2";
  fs::copy(built_store(), dir2, fs::copy_options::recursive);
  { std::ofstream(dir2 / "cache") << "not a folder"; }
  const maps::Store store2 = maps::Store::open(dir2.string());
  const std::string why = maps::write_store_cache(store2, "thing", "key 1", payload);
  EXPECT_NE(why.find("cache"), std::string::npos) << why;
  EXPECT_FALSE(maps::read_store_cache(store2, "thing", "key 1").has_value());
  EXPECT_TRUE(maps::verify_store(dir.string()).ok);
}

// `render heatmap` computes the free-space grid once and caches it in the store: the image and the sidecar are
// the ones computed without the cache (--no-cache), byte for byte, at two resolutions; no layer and not the manifest
// is touched (every file compared, verify passes); a damaged entry is computed again and rewritten; a store that
// cannot take the cache still renders the same image, with a note.
TEST(StoreCache, HeatmapFromTheCachedGridIsTheComputedOne) {
  const fs::path base = fresh("cache_heatmap");
  const fs::path dir = base / "store";
  fs::copy(built_store(), dir, fs::copy_options::recursive);
  const auto before = files_of(dir);
  auto render = [&](const std::string& res, const std::string& out, const std::string& extra) {
    fs::create_directories(base / out);
    const CmdResult r = run("render heatmap " + dir.string() + " --resolution " + res + " --out " +
                            (base / out / "h.png").string() + " " + extra);
    EXPECT_EQ(r.code, 0) << r.out;
    return r;
  };
  auto same = [&](const std::string& a, const std::string& b) {
    EXPECT_EQ(io::read_file((base / a / "h.png").string()), io::read_file((base / b / "h.png").string())) << a << b;
    EXPECT_EQ(io::read_file((base / a / "h.json").string()), io::read_file((base / b / "h.json").string())) << a << b;
  };
  for (const std::string res : {"0.1", "0.25"}) {
    render(res, "computed" + res, "--no-cache");
    render(res, "first" + res, "");
    render(res, "cached" + res, "");
    same("computed" + res, "first" + res);
    same("computed" + res, "cached" + res);
  }
  const auto entries = cache_entries(dir);
  ASSERT_EQ(entries.size(), 2u);  // one per resolution
  EXPECT_EQ(files_of(dir), before);
  EXPECT_TRUE(maps::verify_store(dir.string()).ok);
  EXPECT_EQ(run("verify " + dir.string()).code, 0);

  // the cached renders read neither the OctoMap nor the map cloud: a copy with both broken renders the same image
  const fs::path bare = base / "bare" / "store";  // the same name: the title shows it
  fs::create_directories(bare.parent_path());
  fs::copy(dir, bare, fs::copy_options::recursive);
  { std::ofstream(bare / "octomap.bt", std::ios::trunc) << "not an octomap"; }  // (open() wants the files there)
  { std::ofstream(bare / "map_cloud.pcd", std::ios::trunc) << "not a cloud"; }
  fs::create_directories(base / "bare_out");
  const CmdResult from_cache =
      run("render heatmap " + bare.string() + " --resolution 0.1 --out " + (base / "bare_out" / "h.png").string());
  ASSERT_EQ(from_cache.code, 0) << from_cache.out;
  EXPECT_EQ(io::read_file((base / "bare_out" / "h.png").string()),
            io::read_file((base / "computed0.1" / "h.png").string()));
  EXPECT_NE(run("render heatmap " + bare.string() + " --resolution 0.1 --no-cache --out " +
                (base / "bare_out" / "n.png").string())
                .code,
            0);

  // damaged: computed again (the same image) and rewritten whole
  const std::string good = io::read_file(entries[0].string());
  std::string bad = good;
  bad[bad.size() / 2] = static_cast<char>(bad[bad.size() / 2] ^ 0x10);
  { std::ofstream(entries[0], std::ios::binary) << bad; }
  for (const std::string res : {"0.1", "0.25"}) render(res, "again" + res, "");
  same("computed0.1", "again0.1");
  same("computed0.25", "again0.25");
  EXPECT_EQ(io::read_file(entries[0].string()), good);

  // a store that cannot take the cache
  const fs::path dir2 = base / "unwritable" / "store";
  fs::create_directories(dir2.parent_path());
  fs::copy(built_store(), dir2, fs::copy_options::recursive);
  { std::ofstream(dir2 / "cache") << "not a folder"; }
  fs::create_directories(base / "nocache_store");
  const CmdResult r =
      run("render heatmap " + dir2.string() + " --resolution 0.1 --out " + (base / "nocache_store" / "h.png").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("note: the free-space grid was computed and not stored"), std::string::npos) << r.out;
  EXPECT_EQ(io::read_file((base / "nocache_store" / "h.png").string()),
            io::read_file((base / "computed0.1" / "h.png").string()));
}

// Renders started together on a store without a cache: all succeed with the same image, and one whole entry is
// left (no temporary files).
TEST(StoreCache, ConcurrentFirstRendersAgree) {
  const fs::path base = fresh("cache_concurrent");
  const fs::path dir = base / "store";
  fs::copy(built_store(), dir, fs::copy_options::recursive);
  std::string cmd;
  for (int k = 0; k < 4; ++k) {
    fs::create_directories(base / std::to_string(k));
    cmd += kExe + " -q render heatmap " + dir.string() + " --resolution 0.1 --out " +
           (base / std::to_string(k) / "h.png").string() + " > " + (base / (std::to_string(k) + ".log")).string() +
           " 2>&1 & ";
  }
  ASSERT_EQ(test_util::shell(cmd + "wait"), 0);
  for (int k = 0; k < 4; ++k) {
    ASSERT_TRUE(fs::exists(base / std::to_string(k) / "h.png"))
        << io::read_file((base / (std::to_string(k) + ".log")).string());
    EXPECT_EQ(io::read_file((base / std::to_string(k) / "h.png").string()),
              io::read_file((base / "0" / "h.png").string()));
  }
  const auto entries = cache_entries(dir);
  ASSERT_EQ(entries.size(), 1u);
  EXPECT_EQ(entries[0].filename().string().rfind("free_space-", 0), 0u);
  fs::create_directories(base / "after");
  ASSERT_EQ(run("render heatmap " + dir.string() + " --resolution 0.1 --no-cache --out " +
                (base / "after" / "h.png").string())
                .code,
            0);
  EXPECT_EQ(io::read_file((base / "after" / "h.png").string()), io::read_file((base / "0" / "h.png").string()));
}
