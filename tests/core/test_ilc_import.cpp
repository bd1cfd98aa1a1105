// `radiomap import ilc` in the library (io::import_ilc_floor), io::StagedDirectory, and the ESP32 log's 5 GHz
// channels. References: a hand-written floor whose every expected value is worked out by hand in the comments.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <random>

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
  scans[0].readings = {{0xaabbcc000001ULL, "a", -40, 36},
                       {0xaabbcc000002ULL, "b", -60, 165},
                       {0xaabbcc000003ULL, "c", -70, 1},
                       {0x112233445501ULL, "tag", -80, 0}};  // channel 0: a Bluetooth LE advertiser
  io::write_esp32_log((d / "ok.log").string(), scans);
  const auto back = io::read_esp32_log((d / "ok.log").string());
  ASSERT_EQ(back.size(), 1u);
  ASSERT_EQ(back[0].readings.size(), 4u);
  EXPECT_EQ(back[0].readings[0].channel, 36);
  EXPECT_EQ(back[0].readings[1].channel, 165);
  EXPECT_EQ(back[0].readings[3].channel, 0);
  EXPECT_EQ(back[0].readings[3].ssid, "tag");
  // Negative, between the bands and above 5 GHz: refused, naming the line and field.
  for (const char* ch : {"-1", "15", "31", "178"}) {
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

// ---- Bluetooth LE advertisers (io::add_ble_readings, the import's ble_window_s) -----------------------------------

TEST(IlcBle, AddedReadingsMatchABruteForceWindow) {
  // Random scans and advertisements (repeated stamps and MACs, a MAC shared with a Wi-Fi reading); the reference
  // is a direct pass over every record for every scan.
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> ms(0, 60000), mac(0, 11), rssi(-110, -30);
  std::vector<WifiScan> scans(40);
  for (std::size_t i = 0; i < scans.size(); ++i) {
    scans[i].stamp = 1.5 * static_cast<double>(i + 1);
    scans[i].readings = {{0xaabbcc000001ULL, "wifi", -50, 6}};
  }
  std::vector<io::BleRecord> ble(500);
  for (std::size_t i = 0; i < ble.size(); ++i) {
    ble[i].stamp = static_cast<double>(ms(rng) / 250 * 250) / 1000.0;  // quarter-second ticks: ties at the bounds
    const int m = mac(rng);
    ble[i].mac = m == 0 ? 0xaabbcc000001ULL : 0x112233445500ULL + static_cast<Mac>(m);
    ble[i].rssi_dbm = rssi(rng);
    ble[i].name = "n" + std::to_string(i);
  }
  std::stable_sort(ble.begin(), ble.end(), [](const auto& a, const auto& b) { return a.stamp < b.stamp; });
  for (const double window : {0.25, 3.0, 10.0}) {
    std::vector<WifiScan> got = scans;
    const std::size_t added = io::add_ble_readings(got, ble, window);
    std::size_t expect_added = 0;
    for (std::size_t i = 0; i < scans.size(); ++i) {
      std::map<Mac, std::pair<int, std::string>> best;  // the first record at the strongest RSSI
      for (const auto& b : ble)
        if (b.stamp > scans[i].stamp - window && b.stamp <= scans[i].stamp && b.mac != 0xaabbcc000001ULL) {
          auto it = best.find(b.mac);
          if (it == best.end() || b.rssi_dbm > it->second.first) best[b.mac] = {b.rssi_dbm, b.name};
        }
      ASSERT_EQ(got[i].readings.size(), 1 + best.size()) << "scan " << i << " window " << window;
      EXPECT_EQ(got[i].readings[0].rssi_dbm, -50);  // the Wi-Fi reading of the shared MAC stays
      std::size_t k = 1;
      for (const auto& [m, v] : best) {
        EXPECT_EQ(got[i].readings[k].mac, m);
        EXPECT_EQ(got[i].readings[k].rssi_dbm, v.first);
        EXPECT_EQ(got[i].readings[k].ssid, v.second);
        EXPECT_EQ(got[i].readings[k].channel, 0);
        ++k;
      }
      expect_added += best.size();
    }
    EXPECT_EQ(added, expect_added);
    EXPECT_GT(added, 0u);
  }
  std::vector<WifiScan> none = scans;
  EXPECT_EQ(io::add_ble_readings(none, ble, 0.0), 0u);
  EXPECT_EQ(none[5].readings.size(), 1u);
  std::vector<io::BleRecord> unsorted = ble;
  std::swap(unsorted.front(), unsorted.back());
  EXPECT_THROW(io::add_ble_readings(none, unsorted, 1.0), UsageError);
  EXPECT_THROW(io::add_ble_readings(none, ble, std::nan("")), UsageError);
}

TEST(IlcBle, AdvertisersJoinTheScansOfTheirOwnWalk) {
  const fs::path d = tmpdir("ble");
  fs::create_directories(d / "floor/paths");
  // a (query walk 0): scans at 3 s and 4 s. Advertisements: ..:01 at 1.5 s (-60, the strongest) and 2.5 s (-70),
  // the iBeacon ..:02 at 2.9 s (-75), ..:03 at 3.0 s (-90, at the scan's stamp: heard with it), ..:04 at 3.001 s
  // (after the first scan), and one from the Wi-Fi AP's own MAC (its Wi-Fi reading stays).
  write_text(d / "floor/paths/a.txt",
             "1000\tTYPE_WAYPOINT\t0\t0\n"
             "5000\tTYPE_WAYPOINT\t4\t0\n"
             "1500\tTYPE_BLUE\ttag\t11:22:33:44:55:01\t-60\n"
             "2500\tTYPE_BLUE\ttag\t11:22:33:44:55:01\t-70\n"
             "2900\tTYPE_BEACON\tuuid\t1\t2\t-59\t-75\t2.0\t11:22:33:44:55:02\t2900\n"
             "3000\tTYPE_BLUE\t\t11:22:33:44:55:03\t-90\n"
             "3000\tTYPE_BLUE\tdup\taa:bb:cc:00:00:01\t-40\n"
             "3000\tTYPE_WIFI\tnet\taa:bb:cc:00:00:01\t-50\t2412\t3000\n"
             "3001\tTYPE_BLUE\t\t11:22:33:44:55:04\t-60\n"
             "4000\tTYPE_WIFI\tnet\taa:bb:cc:00:00:01\t-52\t2412\t4000\n");
  // b (map walk 1): one scan at 11 s; its 10 s window reaches back to a's time, but only b's own record joins.
  write_text(d / "floor/paths/b.txt",
             "10000\tTYPE_WAYPOINT\t0\t0\n"
             "12000\tTYPE_WAYPOINT\t2\t0\n"
             "10500\tTYPE_BLUE\ttag\t11:22:33:44:55:01\t-65\n"
             "11000\tTYPE_WIFI\t\taa:bb:cc:00:00:02\t-40\t5745\t11000\n");
  // c (map walk 2): no Bluetooth.
  write_text(d / "floor/paths/c.txt",
             "20000\tTYPE_WAYPOINT\t5\t5\n"
             "24000\tTYPE_WAYPOINT\t9\t5\n"
             "21000\tTYPE_WIFI\tnet\taa:bb:cc:00:00:01\t-65\t2437\t21000\n");
  const std::string floor = (d / "floor").string();
  const io::IlcImportResult r = io::import_ilc_floor(floor, (d / "out").string());  // the default: 10 s
  EXPECT_EQ(r.query.records, 2u);                                                   // Wi-Fi records only
  EXPECT_EQ(r.query.ble_readings, 7u);
  EXPECT_EQ(r.map.ble_readings, 1u);
  const auto q = io::read_esp32_log((d / "out/query/wifi.log").string());
  ASSERT_EQ(q.size(), 2u);
  // Sorted by MAC: ..:01 -60 "tag", ..:02 -75 "", ..:03 -90, then the Wi-Fi AP.
  ASSERT_EQ(q[0].readings.size(), 4u);
  EXPECT_EQ(q[0].readings[0].mac, 0x112233445501ULL);
  EXPECT_EQ(q[0].readings[0].rssi_dbm, -60);
  EXPECT_EQ(q[0].readings[0].ssid, "tag");
  EXPECT_EQ(q[0].readings[0].channel, 0);
  EXPECT_EQ(q[0].readings[1].rssi_dbm, -75);
  EXPECT_EQ(q[0].readings[1].ssid, "");
  EXPECT_EQ(q[0].readings[2].rssi_dbm, -90);
  EXPECT_EQ(q[0].readings[3].mac, 0xaabbcc000001ULL);
  EXPECT_EQ(q[0].readings[3].rssi_dbm, -50);
  EXPECT_EQ(q[0].readings[3].channel, 1);
  ASSERT_EQ(q[1].readings.size(), 5u);  // + ..:04
  EXPECT_EQ(q[1].readings[3].mac, 0x112233445504ULL);
  const auto m = io::read_esp32_log((d / "out/map/wifi.log").string());
  ASSERT_EQ(m.size(), 2u);
  ASSERT_EQ(m[0].readings.size(), 2u);
  EXPECT_EQ(m[0].readings[0].rssi_dbm, -65);
  EXPECT_EQ(m[1].readings.size(), 1u);
  const auto j = nlohmann::json::parse(read_all(d / "out/query/run.json"));
  EXPECT_EQ(j.at("ble_window_s"), 10.0);
  EXPECT_EQ(j.at("ble_readings"), 7);
  EXPECT_EQ(j.at("walks")[0].at("ble_records"), 6);

  // A 1 s window: the first scan hears (2, 3] (..:01 at -70 now), the second (3, 4] (..:04 only).
  io::IlcImportOptions one;
  one.ble_window_s = 1.0;
  EXPECT_EQ(io::import_ilc_floor(floor, (d / "one").string(), one).query.ble_readings, 4u);
  const auto q1 = io::read_esp32_log((d / "one/query/wifi.log").string());
  EXPECT_EQ(q1[0].readings.at(0).rssi_dbm, -70);
  EXPECT_EQ(q1[1].readings.size(), 2u);
  // 0: Wi-Fi only, and the Bluetooth lines are not read at all (a malformed one passes).
  std::ofstream(d / "floor/paths/c.txt", std::ios::app) << "22000\tTYPE_BLUE\tx\tnot-a-mac\t-50\n";
  io::IlcImportOptions off;
  off.ble_window_s = 0;
  const auto r0 = io::import_ilc_floor(floor, (d / "off").string(), off);
  EXPECT_EQ(r0.query.ble_readings + r0.map.ble_readings, 0u);
  EXPECT_EQ(io::read_esp32_log((d / "off/query/wifi.log").string())[0].readings.size(), 1u);
  // With the window on, that line is bad input: named, nothing written.
  EXPECT_NE(
      error_of<InputError>([&] { io::import_ilc_floor(floor, (d / "bad").string()); }).find("c.txt:4: field 'mac'"),
      std::string::npos);
  EXPECT_FALSE(fs::exists(d / "bad"));
  std::ofstream(d / "floor/paths/b.txt", std::ios::app) << "12000\tTYPE_BEACON\tuuid\t1\n";
  EXPECT_NE(error_of<InputError>([&] { io::import_ilc_floor(floor, (d / "bad").string()); }).find("b.txt:5:"),
            std::string::npos);
  io::IlcImportOptions negative;
  negative.ble_window_s = -1;
  EXPECT_THROW(io::import_ilc_floor(floor, (d / "neg").string(), negative), UsageError);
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
