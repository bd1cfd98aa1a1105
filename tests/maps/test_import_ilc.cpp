// `radiomap import ilc` as a user runs it: a floor folder -> runs that `radiomap build` takes; bad input exits 3
// naming file and line and writes nothing; the real ILC floors import into a store whose fingerprints are the
// map run's scans (reference: an independent count over the raw walk files).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "common/test_util.hpp"
#include "radiomap/io/esp32_log.hpp"
#include "radiomap/io/text.hpp"
#include "radiomap/maps/store.hpp"

namespace fs = std::filesystem;
using namespace radiomap;

namespace {
const std::string kExe = RADIOMAP_EXE;
const std::string kShared = RADIOMAP_SHARED_DIR;

fs::path fresh(const std::string& name) { return test_util::fresh_dir("import_ilc", name); }
void write_text(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }
test_util::CmdResult run(const std::string& args, const fs::path& dir) {
  return test_util::run_logged(kExe + " " + args, dir / "cmd.log");
}

/// Three walks: a (index 0) is the query walk, b and c the map walks; one scan each, inside the waypoints.
void write_floor(const fs::path& floor) {
  fs::create_directories(floor / "paths");
  write_text(floor / "paths/a.txt",
             "1000\tTYPE_WAYPOINT\t0\t0\n3000\tTYPE_WAYPOINT\t2\t0\n"
             "2000\tTYPE_WIFI\tnet\taa:bb:cc:00:00:01\t-50\t2412\t2000\n");
  write_text(floor / "paths/b.txt",
             "10000\tTYPE_WAYPOINT\t0\t0\n12000\tTYPE_WAYPOINT\t0\t4\n"
             "11000\tTYPE_WIFI\tnet\taa:bb:cc:00:00:01\t-55\t2412\t11000\n"
             "11000\tTYPE_WIFI\tfive\taa:bb:cc:00:00:02\t-65\t5180\t11000\n");
  write_text(floor / "paths/c.txt",
             "20000\tTYPE_WAYPOINT\t5\t0\n22000\tTYPE_WAYPOINT\t5\t2\n"
             "21000\tTYPE_WIFI\tnet\taa:bb:cc:00:00:01\t-60\t2412\t21000\n");
}
}  // namespace

TEST(ImportIlc, FloorToRunsThatBuildTakes) {
  const fs::path d = fresh("ok");
  write_floor(d / "floor");
  const auto r = run("import ilc " + (d / "floor").string() + " --out " + (d / "runs").string(), d);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("query    1 walks,      1 Wi-Fi scans"), std::string::npos) << r.out;
  const auto b = run("build --quiet --trajectory " + (d / "runs/map/trajectory_gt.tum").string() + " --wifi " +
                         (d / "runs/map/wifi.log").string() + " --out " + (d / "store").string(),
                     d);
  ASSERT_EQ(b.code, 0) << b.out;
  const maps::Store s = maps::Store::open((d / "store").string());
  ASSERT_EQ(s.fingerprints().size(), 2u);  // b's scan at (0, 2), c's at (5, 1)
  EXPECT_NEAR((s.fingerprints()[0].position_map - Eigen::Vector3d(0, 2, 0)).norm(), 0.0, 1e-6);
  EXPECT_NEAR((s.fingerprints()[1].position_map - Eigen::Vector3d(5, 1, 0)).norm(), 0.0, 1e-6);
  EXPECT_EQ(s.fingerprints()[0].readings.size(), 2u);  // the 5 GHz reading travels through the log
  // A Wi-Fi-only query of the store (no --scan): a scan hearing only the 5 GHz AP, which only b's fingerprint at
  // (0, 2) heard, is placed there; no pose, so --tum appends nothing.
  write_text(d / "q.log", "# radiomap-esp32-log v1\n5.0,0,aa:bb:cc:00:00:02,-62,36,\"five\"\n");
  const auto q = run(
      "query " + (d / "store").string() + " --wifi " + (d / "q.log").string() + " --tum " + (d / "q.tum").string(), d);
  ASSERT_EQ(q.code, 0) << q.out;
  EXPECT_NE(q.out.find("place (Wi-Fi only, no heading): x 0.000 y 2.000 z 0.000"), std::string::npos) << q.out;
  EXPECT_NE(q.out.find("wifi  #1 fingerprint 0 at (0.00, 2.00, 0.00)"), std::string::npos) << q.out;
  EXPECT_FALSE(fs::exists(d / "q.tum"));
  const auto qj = run("query " + (d / "store").string() + " --wifi " + (d / "q.log").string() + " --json", d);
  ASSERT_EQ(qj.code, 0) << qj.out;
  EXPECT_NE(qj.out.find("\"wifi_only\""), std::string::npos) << qj.out;
  // A Wi-Fi-only store renders its radio: the surveyed area is the union of the 3 m discs around its fingerprints
  // (0.25 m cells: 3.3 % either way), two discs 5.10 m apart less their lens, with the heatmap, the gaps and the
  // 3-D view.
  const double rad = 3.0, dist = std::hypot(5.0, 1.0);
  const double lens = 2 * rad * rad * std::acos(dist / (2 * rad)) - 0.5 * dist * std::sqrt(4 * rad * rad - dist * dist);
  const double union_area = 2 * M_PI * rad * rad - lens;
  for (const char* kind : {"heatmap", "gaps", "view3d"}) {
    const fs::path png = d / (std::string(kind) + ".png");
    const auto rr = run(std::string("render ") + kind + " " + (d / "store").string() + " --out " + png.string(), d);
    ASSERT_EQ(rr.code, 0) << kind << ": " << rr.out;
    const auto side = nlohmann::json::parse(io::read_file((d / (std::string(kind) + ".json")).string()));
    if (std::string(kind) == "view3d") {
      EXPECT_EQ(side.at("colour_bar").at("range"), nlohmann::json::array({0.0, 1.0}));  // z = 0: a finite bar
      continue;
    }
    EXPECT_EQ(side.at("free_space").at("source"), "survey") << kind;
    const double area = side.at("free_space").at("free_cells").get<double>() * 0.0625;
    EXPECT_NEAR(area, union_area, 0.033 * union_area) << kind;
  }
  // The survey report and the CI gate with its overlays run on it too (they needed a map cloud before).
  const auto rep = run("report --quiet " + (d / "store").string() + " --out " + (d / "report").string(), d);
  ASSERT_EQ(rep.code, 0) << rep.out;
  EXPECT_TRUE(fs::exists(d / "report/index.html"));
  write_text(d / "t.json", "{\"max_mean_error_m\": {\"fused\": 100.0}}");
  const auto chk = run("check --quiet " + (d / "store").string() + " --queries " + (d / "runs/query").string() +
                           " --thresholds " + (d / "t.json").string() + " --out " + (d / "check").string(),
                       d);
  ASSERT_EQ(chk.code, 0) << chk.out;
  EXPECT_TRUE(fs::exists(d / "check/artifacts/query_0000_worst.png")) << chk.out;  // right: 2.14 m off
  // A scan that shares no AP with the map: no place.
  write_text(d / "none.log", "# radiomap-esp32-log v1\n5.0,0,aa:bb:cc:00:00:09,-62,6,\"x\"\n");
  const auto n = run("query " + (d / "store").string() + " --wifi " + (d / "none.log").string(), d);
  ASSERT_EQ(n.code, 0) << n.out;
  EXPECT_NE(n.out.find("no place"), std::string::npos) << n.out;
  // An existing output is refused without --force (exit 3), replaced with it.
  EXPECT_EQ(run("import ilc " + (d / "floor").string() + " --out " + (d / "runs").string(), d).code, 3);
  EXPECT_EQ(run("import ilc " + (d / "floor").string() + " --out " + (d / "runs").string() + " --force", d).code, 0);
}

TEST(ImportIlc, BadInputExitsThreeAndWritesNothing) {
  const fs::path d = fresh("bad");
  write_floor(d / "floor");
  write_text(d / "floor/paths/c.txt", "20000\tTYPE_WAYPOINT\t5\t0\n21000\tTYPE_WIFI\tnet\tnot-a-mac\t-60\t2412\t0\n");
  auto r = run("import ilc " + (d / "floor").string() + " --out " + (d / "runs").string(), d);
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("c.txt:2: field 'bssid'"), std::string::npos) << r.out;
  std::set<std::string> left;
  for (const auto& e : fs::directory_iterator(d)) left.insert(e.path().filename().string());
  EXPECT_EQ(left, (std::set<std::string>{"cmd.log", "floor"}));  // no runs/, no staging sibling
  r = run("import ilc " + (d / "nowhere").string() + " --out " + (d / "runs").string(), d);
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("paths: no such folder"), std::string::npos) << r.out;
  EXPECT_EQ(
      run("import ilc " + (d / "floor").string() + " --out " + (d / "runs").string() + " --query-every 1", d).code,
      2);  // a usage error
  // A malformed Bluetooth line: exit 3 naming it; with --ble-window 0 the line is not read and the import succeeds.
  write_floor(d / "floor");
  std::ofstream(d / "floor/paths/b.txt", std::ios::app) << "11500\tTYPE_BLUE\tx\t02:00:00:00:00:0a\tloud\n";
  r = run("import ilc " + (d / "floor").string() + " --out " + (d / "runs").string(), d);
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("b.txt:5: field 'rssi'"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d / "runs"));
  EXPECT_EQ(run("import ilc " + (d / "floor").string() + " --out " + (d / "runs").string() + " --ble-window 0", d).code,
            0);
  EXPECT_EQ(run("import ilc " + (d / "floor").string() + " --out " + (d / "r2").string() + " --ble-window -1", d).code,
            2);
}

TEST(RealData, IlcFloorImportsIntoAStore) {
  const fs::path floor = kShared + "/data/wifi-ilc-site2-f8";
  if (!fs::exists(floor / "paths"))
    GTEST_SKIP() << "shared data not present: " << floor << " (set RADIOMAP_SHARED_DIR)";
  const fs::path d = fresh("real");
  ASSERT_EQ(run("import ilc " + floor.string() + " --out " + (d / "runs").string(), d).code, 0);
  ASSERT_EQ(run("build --quiet --trajectory " + (d / "runs/map/trajectory_gt.tum").string() + " --wifi " +
                    (d / "runs/map/wifi.log").string() + " --out " + (d / "store").string(),
                d)
                .code,
            0);
  // Reference: walks in file-name order, i % 3 != 0 are map walks; their distinct TYPE_WIFI stamps with a record
  // seen within 2 s of the scan, inside the walk's waypoint span, on 2.4 or 5 GHz.
  std::vector<fs::path> walks;
  for (const auto& e : fs::directory_iterator(floor / "paths")) walks.push_back(e.path());
  std::sort(walks.begin(), walks.end());
  std::size_t expect = 0;
  for (std::size_t i = 0; i < walks.size(); ++i) {
    if (i % 3 == 0) continue;
    double t0 = 1e300, t1 = -1e300;
    std::set<long long> scans;
    const auto lines = io::read_lines(walks[i].string());
    for (const auto& line : lines) {
      const auto f = io::split_char(line, '\t');
      if (f.size() > 3 && f[1] == "TYPE_WAYPOINT") {
        t0 = std::min(t0, std::stod(f[0]));
        t1 = std::max(t1, std::stod(f[0]));
      }
    }
    for (const auto& line : lines) {
      const auto f = io::split_char(line, '\t');
      if (f.size() < 7 || f[1] != "TYPE_WIFI") continue;
      const long long t = std::stoll(f[0]), seen = std::stoll(f[6]);
      const int mhz = std::stoi(f[5]);
      const bool band = (mhz >= 2412 && mhz <= 2484) || (mhz >= 5160 && mhz <= 5885);
      if (t - seen <= 2000 && band && t >= t0 && t <= t1) scans.insert(t);
    }
    expect += scans.size();
  }
  EXPECT_EQ(maps::Store::open((d / "store").string()).fingerprints().size(), expect);
}
