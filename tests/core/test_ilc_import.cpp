// `radiomap import ilc` in the library (io::import_ilc_floor), io::StagedDirectory, and the ESP32 log's 5 GHz
// channels. References: a hand-written floor whose every expected value is worked out by hand in the comments.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>

#include "common/test_util.hpp"
#include "radiomap/error.hpp"
#include "radiomap/io/esp32_log.hpp"
#include "radiomap/io/ilc.hpp"
#include "radiomap/io/ilc_import.hpp"
#include "radiomap/io/staged_dir.hpp"
#include "radiomap/io/tum.hpp"

namespace fs = std::filesystem;
using namespace radiomap;

namespace {
fs::path tmpdir(const std::string& name) { return test_util::fresh_dir("ilc", name); }
void write_text(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }
template <class E>
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "";
}
std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
/// Entries of `dir` (names), to check that nothing (not even a staging sibling) was left behind.
std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> v;
  for (const auto& e : fs::directory_iterator(dir)) v.push_back(e.path().filename().string());
  std::sort(v.begin(), v.end());
  return v;
}

/// Four walks, a-d (file-name order = index 0-3): a and d are query walks (0 % 3, 3 % 3), b and c map walks.
void write_floor(const fs::path& floor) {
  fs::create_directories(floor / "paths");
  // a: waypoints (0,0) at 1 s and (4,0) at 5 s. Scan at 3 s: 01 (2412 MHz, ch 1) and 02 (5180 MHz, ch 36) kept;
  // 03 at 5975 MHz (6 GHz) dropped as another band; 04 last seen 3 s before the scan: stale (max age 2 s).
  // Scan at 6 s: after the last waypoint (outside).  -> 1 query scan at (2, 0), 2 records.
  write_text(floor / "paths" / "a.txt",
             "#\tSiteID:test\n"
             "1000\tTYPE_WAYPOINT\t0\t0\n"
             "5000\tTYPE_WAYPOINT\t4\t0\n"
             "3000\tTYPE_WIFI\tnet\taa:bb:cc:00:00:01\t-50\t2412\t3000\n"
             "3000\tTYPE_WIFI\t\taa:bb:cc:00:00:02\t-60\t5180\t2990\n"
             "3000\tTYPE_WIFI\tsix\taa:bb:cc:00:00:03\t-70\t5975\t3000\n"
             "3000\tTYPE_WIFI\told\taa:bb:cc:00:00:04\t-80\t2437\t0\n"
             "6000\tTYPE_WIFI\tnet\taa:bb:cc:00:00:01\t-50\t2412\t6000\n");
  // b: (0,0) 10 s, (2,0) 12 s, (2,2) 14 s. Scan at 11 s: only a 6 GHz record (a scan without records).
  // Scan at 13 s: 02 at 5745 MHz (ch 149), 2 s after (2,0) on the leg to (2,2) -> (2, 1).
  write_text(floor / "paths" / "b.txt",
             "10000\tTYPE_WAYPOINT\t0\t0\n"
             "12000\tTYPE_WAYPOINT\t2\t0\n"
             "14000\tTYPE_WAYPOINT\t2\t2\n"
             "11000\tTYPE_WIFI\tsix\taa:bb:cc:00:00:03\t-70\t6015\t11000\n"
             "13000\tTYPE_WIFI\t\taa:bb:cc:00:00:02\t-40\t5745\t13000\n");
  // c: (5,5) 20 s, (9,5) 24 s. Scan at 21 s -> (6, 5).
  write_text(floor / "paths" / "c.txt",
             "20000\tTYPE_WAYPOINT\t5\t5\n"
             "24000\tTYPE_WAYPOINT\t9\t5\n"
             "21000\tTYPE_WIFI\tnet\taa:bb:cc:00:00:01\t-65\t2437\t21000\n");
  // d: (10,10) 30 s, (10,14) 34 s. Scan at 31 s -> (10, 11).
  write_text(floor / "paths" / "d.txt",
             "30000\tTYPE_WAYPOINT\t10\t10\n"
             "34000\tTYPE_WAYPOINT\t10\t14\n"
             "31000\tTYPE_WIFI\tnet\taa:bb:cc:00:00:01\t-55\t2412\t31000\n");
  write_text(floor / "README.md", "not a walk\n");  // not *.txt: ignored
}
}  // namespace

TEST(Esp32Log, FiveGigahertzChannels) {
  const fs::path d = tmpdir("esp32");
  std::vector<WifiScan> scans(1);
  scans[0].stamp = 1.5;
  scans[0].readings = {
      {0xaabbcc000001ULL, "a", -40, 36}, {0xaabbcc000002ULL, "b", -60, 165}, {0xaabbcc000003ULL, "c", -70, 1}};
  io::write_esp32_log((d / "ok.log").string(), scans);
  const auto back = io::read_esp32_log((d / "ok.log").string());
  ASSERT_EQ(back.size(), 1u);
  ASSERT_EQ(back[0].readings.size(), 3u);
  EXPECT_EQ(back[0].readings[0].channel, 36);
  EXPECT_EQ(back[0].readings[1].channel, 165);
  // Between the bands and above 5 GHz: refused, naming the line and field.
  for (const char* ch : {"15", "31", "178"}) {
    write_text(d / "bad.log", std::string("1.0,0,aa:bb:cc:00:00:01,-50,") + ch + ",\"x\"\n");
    EXPECT_NE(error_of<InputError>([&] { io::read_esp32_log((d / "bad.log").string()); }).find(":1: field 'channel'"),
              std::string::npos)
        << ch;
  }
}

TEST(Ilc, BandOfFrequency) {
  EXPECT_EQ(io::band_of_frequency(2412), 2);
  EXPECT_EQ(io::band_of_frequency(2484), 2);
  EXPECT_EQ(io::band_of_frequency(5180), 5);
  EXPECT_EQ(io::band_of_frequency(5825), 5);
  EXPECT_EQ(io::band_of_frequency(5975), 6);  // 6 GHz channel 5: its number alone would read as 2.4 GHz
  EXPECT_EQ(io::channel_of_frequency(5975), 5);
  EXPECT_EQ(io::band_of_frequency(2413), 0);
  EXPECT_EQ(io::band_of_frequency(900), 0);
}

TEST(IlcImport, HandWrittenFloor) {
  const fs::path d = tmpdir("floor");
  write_floor(d / "floor");
  const io::IlcImportResult r = io::import_ilc_floor((d / "floor").string(), (d / "out").string());
  EXPECT_EQ(r.walks, 4u);
  EXPECT_EQ(r.map.walks, 2u);
  EXPECT_EQ(r.query.walks, 2u);
  EXPECT_EQ(r.map.scans, 2u);
  EXPECT_EQ(r.query.scans, 2u);
  EXPECT_EQ(r.query.records, 3u);  // a: 01, 02; d: 01
  EXPECT_EQ(r.map.records, 2u);
  EXPECT_EQ(r.map.waypoints, 5u);
  EXPECT_EQ(r.records_stale_dropped, 1u);
  EXPECT_EQ(r.records_other_band_dropped, 2u);
  EXPECT_EQ(r.scans_outside_waypoints, 1u);
  EXPECT_EQ(entries(d), (std::vector<std::string>{"floor", "out"}));  // no staging sibling left

  const auto q = io::read_esp32_log((d / "out/query/wifi.log").string());
  const auto qgt = io::read_tum((d / "out/query/wifi_gt.tum").string());
  ASSERT_EQ(q.size(), 2u);
  ASSERT_EQ(qgt.size(), 2u);
  EXPECT_NEAR(q[0].stamp, 3.0, 1e-9);
  ASSERT_EQ(q[0].readings.size(), 2u);
  EXPECT_EQ(q[0].readings[0].mac, 0xaabbcc000001ULL);
  EXPECT_EQ(q[0].readings[0].channel, 1);
  EXPECT_EQ(q[0].readings[1].channel, 36);
  EXPECT_EQ(q[0].readings[1].rssi_dbm, -60);
  EXPECT_NEAR(qgt[0].stamp, 3.0, 1e-9);
  EXPECT_NEAR((qgt[0].T_map_robot.translation() - Eigen::Vector3d(2, 0, 0)).norm(), 0.0, 1e-9);
  EXPECT_NEAR(q[1].stamp, 31.0, 1e-9);
  EXPECT_NEAR((qgt[1].T_map_robot.translation() - Eigen::Vector3d(10, 11, 0)).norm(), 0.0, 1e-9);

  const auto m = io::read_esp32_log((d / "out/map/wifi.log").string());
  const auto mgt = io::read_tum((d / "out/map/wifi_gt.tum").string());
  const auto mtraj = io::read_tum((d / "out/map/trajectory_gt.tum").string());
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0].readings.at(0).channel, 149);
  EXPECT_NEAR((mgt.at(0).T_map_robot.translation() - Eigen::Vector3d(2, 1, 0)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((mgt.at(1).T_map_robot.translation() - Eigen::Vector3d(6, 5, 0)).norm(), 0.0, 1e-9);
  ASSERT_EQ(mtraj.size(), 5u);  // b's three waypoints, then c's two
  EXPECT_NEAR(mtraj[2].stamp, 14.0, 1e-9);
  EXPECT_NEAR(mtraj[3].T_map_robot.translation().x(), 5.0, 1e-9);

  const auto j = nlohmann::json::parse(read_all(d / "out/query/run.json"));
  EXPECT_EQ(j.at("format"), "radiomap-run v1");
  EXPECT_EQ(j.at("wifi_scans"), 2);
  EXPECT_EQ(j.at("records_stale_dropped"), 1);
  EXPECT_EQ(j.at("scans_outside_waypoints"), 1);
  ASSERT_EQ(j.at("walks").size(), 2u);
  EXPECT_EQ(j.at("walks")[1].at("file"), "d.txt");
  EXPECT_EQ(j.at("walks")[1].at("index"), 3);

  // Same floor, same options: the same bytes (no wall-clock time in run.json).
  io::IlcImportOptions again;
  again.force = true;
  const std::string before = read_all(d / "out/query/run.json");
  io::import_ilc_floor((d / "floor").string(), (d / "out").string(), again);
  EXPECT_EQ(before, read_all(d / "out/query/run.json"));

  // --query-every 2: walks 0 and 2 (a, c) are the query walks.
  io::IlcImportOptions two;
  two.query_every = 2;
  const auto r2 = io::import_ilc_floor((d / "floor").string(), (d / "out2").string(), two);
  EXPECT_EQ(r2.query.scans, 2u);  // a at 3 s, c at 21 s
  EXPECT_NEAR(io::read_esp32_log((d / "out2/query/wifi.log").string()).at(1).stamp, 21.0, 1e-9);
}

TEST(IlcImport, BadInputWritesNothing) {
  const fs::path d = tmpdir("bad");
  write_floor(d / "floor");
  const std::string floor = (d / "floor").string(), out = (d / "out").string();
  // A malformed line: the file and line are named, and neither the output nor a staging sibling is left.
  std::ofstream(d / "floor/paths/c.txt", std::ios::app) << "22000\tTYPE_WIFI\tnet\tnot-a-mac\t-50\t2412\t22000\n";
  EXPECT_NE(error_of<InputError>([&] { io::import_ilc_floor(floor, out); }).find("c.txt:4: field 'bssid'"),
            std::string::npos);
  EXPECT_EQ(entries(d), std::vector<std::string>{"floor"});

  // A walk without waypoints.
  write_floor(d / "floor");
  write_text(d / "floor/paths/c.txt", "21000\tTYPE_WIFI\tnet\taa:bb:cc:00:00:01\t-65\t2437\t21000\n");
  EXPECT_NE(error_of<InputError>([&] { io::import_ilc_floor(floor, out); }).find("c.txt: no TYPE_WAYPOINT"),
            std::string::npos);
  EXPECT_EQ(entries(d), std::vector<std::string>{"floor"});

  // Two map walks that overlap in time (c moved into b's time span).
  write_floor(d / "floor");
  write_text(d / "floor/paths/c.txt",
             "11000\tTYPE_WAYPOINT\t5\t5\n"
             "15000\tTYPE_WAYPOINT\t9\t5\n"
             "12000\tTYPE_WIFI\tnet\taa:bb:cc:00:00:01\t-65\t2437\t12000\n");
  EXPECT_NE(error_of<InputError>([&] { io::import_ilc_floor(floor, out); }).find("overlaps b.txt"), std::string::npos);
  EXPECT_EQ(entries(d), std::vector<std::string>{"floor"});

  // No paths/ folder; a single walk.
  EXPECT_NE(error_of<InputError>([&] { io::import_ilc_floor((d / "nowhere").string(), out); }).find("no such folder"),
            std::string::npos);
  fs::remove_all(d / "one");
  fs::create_directories(d / "one/paths");
  fs::copy_file(d / "floor/paths/a.txt", d / "one/paths/a.txt");
  EXPECT_NE(error_of<InputError>([&] { io::import_ilc_floor((d / "one").string(), out); }).find("two walks at least"),
            std::string::npos);

  // An existing output is refused (and left as it was) unless force.
  write_floor(d / "floor");
  fs::create_directories(out);
  write_text(d / "out/keep.txt", "mine\n");
  EXPECT_NE(error_of<IoError>([&] { io::import_ilc_floor(floor, out); }).find("already exists"), std::string::npos);
  EXPECT_EQ(entries(d / "out"), std::vector<std::string>{"keep.txt"});
  // A failing import with force does not damage the existing output either.
  std::ofstream(d / "floor/paths/d.txt", std::ios::app) << "bad line\n";
  io::IlcImportOptions force;
  force.force = true;
  EXPECT_NE(error_of<InputError>([&] { io::import_ilc_floor(floor, out, force); }).find("d.txt:4:"), std::string::npos);
  EXPECT_EQ(entries(d / "out"), std::vector<std::string>{"keep.txt"});
}

TEST(StagedDirectory, PublishedWholeOrNotAtAll) {
  const fs::path d = tmpdir("staged");
  {
    io::StagedDirectory s((d / "x").string(), false);
    write_text(fs::path(s.path()) / "f.txt", "1\n");
    EXPECT_FALSE(fs::exists(d / "x"));  // not visible before publish()
  }
  EXPECT_EQ(entries(d), std::vector<std::string>{});  // abandoned: the sibling is gone, x never appeared
  {
    io::StagedDirectory s((d / "x").string(), false);
    write_text(fs::path(s.path()) / "f.txt", "1\n");
    s.publish();
  }
  EXPECT_EQ(entries(d / "x"), std::vector<std::string>{"f.txt"});
  EXPECT_THROW(io::StagedDirectory((d / "x").string(), false), IoError);
  {
    io::StagedDirectory s((d / "x/").string(), true);  // a trailing slash names the same folder
    write_text(fs::path(s.path()) / "g.txt", "2\n");
    s.publish();
  }
  EXPECT_EQ(entries(d / "x"), std::vector<std::string>{"g.txt"});  // replaced whole
  EXPECT_EQ(entries(d), std::vector<std::string>{"x"});
}
