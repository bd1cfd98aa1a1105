// Issue 15 through the real command: a full disk (a small tmpfs), concurrent writers of one store (the lock and the
// publish-time check), the simulator's numeric guards, exit codes that say what failed (bad input 3 naming the
// file, out of memory 3 as such), strict Wi-Fi logs. Every test runs what a user would run and checks the exit
// code, the message and that nothing partial is left; where a store existed it must still verify.
//
// RADIOMAP_TEST_EXE=/path/to/radiomap runs the same tests against another build (how they were seen to fail
// before the fixes).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/statvfs.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "../maps/fixture.hpp"
#include "common/test_util.hpp"
#include "radiomap/io/text.hpp"
#include "radiomap/io/wigle.hpp"
#include "radiomap/maps/store_lock.hpp"

namespace fs = std::filesystem;
using namespace radiomap;
using nlohmann::json;

namespace {

std::string exe() {
  const char* e = std::getenv("RADIOMAP_TEST_EXE");
  return e && *e ? e : RADIOMAP_EXE;
}

const fs::path& root() { return test_util::suite_dir("hardening"); }
fs::path fresh(const std::string& name) { return test_util::fresh_dir("hardening", name); }

using test_util::CmdResult;
CmdResult run(const std::string& args, const std::string& prefix = "") {
  static int n = 0;
  return test_util::run_logged(prefix + exe() + " " + args, root() / ("cmd_" + std::to_string(++n) + ".log"));
}

/// A child process running the command (stdout + stderr to `log`); returns its pid.
pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    std::vector<char*> argv;
    const std::string e = exe();
    argv.push_back(const_cast<char*>(e.c_str()));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(e.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

int wait_exit(pid_t pid) {
  int st = 0;
  ::waitpid(pid, &st, 0);
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

std::vector<std::string> temporaries(const fs::path& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(dir, ec))
    if (e.path().filename().string().find(".tmp-") != std::string::npos) out.push_back(e.path().string());
  return out;
}

std::string build_args(const fixture::Survey& s, const std::string& out) {
  return "--trajectory " + s.trajectory + " --scans " + s.scans + " --wifi " + s.wifi + " --out " + out;
}

int sessions_of(const std::string& store) {
  return static_cast<int>(json::parse(io::read_file(store + "/manifest.json"))["sessions"].size());
}

/// A tmpfs of `megabytes` mounted for the test's lifetime; `ok` is false (and `why` says so) where it cannot mount.
struct Tmpfs {
  fs::path dir;
  bool ok = false;
  std::string why;
  explicit Tmpfs(const fs::path& at, int megabytes) : dir(at) {
    fs::create_directories(dir);
    const std::string opts = "size=" + std::to_string(megabytes) + "m";
    if (::mount("tmpfs", dir.c_str(), "tmpfs", 0, opts.c_str()) == 0)
      ok = true;
    else
      why = std::string("cannot mount a tmpfs at ") + dir.string() + " (" + std::strerror(errno) +
            "): the full-disk test needs root (CAP_SYS_ADMIN)";
  }
  ~Tmpfs() {
    if (ok) ::umount2(dir.c_str(), MNT_DETACH);
  }
  std::uint64_t free_bytes() const {
    struct statvfs v {};
    ::statvfs(dir.c_str(), &v);
    return static_cast<std::uint64_t>(v.f_bavail) * v.f_frsize;
  }
  /// Fills the file system so that about `leave` bytes stay free.
  void fill_leaving(std::uint64_t leave) const {
    fs::remove(dir / "filler");
    const std::uint64_t avail = free_bytes();
    if (avail <= leave) return;
    std::ofstream f(dir / "filler", std::ios::binary);
    const std::string block(1 << 16, 'f');
    std::uint64_t left = avail - leave;
    while (left > 0) {
      const std::uint64_t n = std::min<std::uint64_t>(left, block.size());
      f.write(block.data(), static_cast<std::streamsize>(n));
      left -= n;
    }
  }
};

const fixture::Survey& survey() {
  static const fixture::Survey s = fixture::write_survey((root() / "survey").string(), 60, 100.0, 0.0);
  return s;
}

}  // namespace

// ------------------------------------------------------------------------------------------------------------------
// Defect 1: a full disk.

TEST(FullDisk, BuildSimulateAndAppendSayNoSpaceAndLeaveNothing) {
  const fs::path d = fresh("enospc");
  Tmpfs t(d / "tmpfs", 20);
  if (!t.ok) GTEST_SKIP() << t.why;
  const auto& s = survey();
  const std::string out = (t.dir / "store").string();
  // How big the store is, then builds that run out of room at several points of the write (scans, map cloud,
  // OctoMap, the CSV layers, the manifest).
  ASSERT_EQ(run("build --quiet " + build_args(s, out)).code, 0);
  std::uintmax_t store_bytes = 0;
  for (const auto& e : fs::recursive_directory_iterator(out))
    if (e.is_regular_file()) store_bytes += e.file_size();
  fs::remove_all(out);
  ASSERT_GT(store_bytes, 100000u);
  for (const double fraction : {0.0, 0.05, 0.3, 0.6, 0.9}) {
    t.fill_leaving(static_cast<std::uint64_t>(fraction * static_cast<double>(store_bytes)));
    const CmdResult r = run("build --quiet " + build_args(s, out));
    EXPECT_EQ(r.code, 3) << "free " << fraction << " of the store: " << r.out;
    EXPECT_NE(r.out.find("no space left on device"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(t.dir.string()), std::string::npos) << "the message names the path: " << r.out;
    EXPECT_FALSE(fs::exists(out));
    EXPECT_TRUE(temporaries(t.dir).empty()) << temporaries(t.dir).front();
  }
  // An existing store survives a full disk during --append and --force, and still verifies.
  fs::remove(t.dir / "filler");
  ASSERT_EQ(run("build --quiet " + build_args(s, out)).code, 0);
  const std::string manifest = io::read_file(out + "/manifest.json");
  t.fill_leaving(store_bytes / 4);
  CmdResult r = run("build --quiet --append " + out + " --trajectory " + s.trajectory + " --scans " + s.scans +
                    " --wifi " + s.wifi);
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("no space left on device"), std::string::npos) << r.out;
  r = run("build --quiet --force " + build_args(s, out));
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_EQ(io::read_file(out + "/manifest.json"), manifest);
  EXPECT_TRUE(temporaries(t.dir).empty());
  EXPECT_EQ(run("verify --quiet " + out).code, 0);
  // The simulator too.
  t.fill_leaving(64 * 1024);
  r = run("simulate --quiet " + std::string(RADIOMAP_SOURCE_DIR) + "/tests/report/small_site.json --runs run0 --out " +
          (t.dir / "sim").string());
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("no space left on device"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(t.dir / "sim"));
  EXPECT_TRUE(temporaries(t.dir).empty());
}

// ------------------------------------------------------------------------------------------------------------------
// Defect 2: concurrent writers.

TEST(StoreLockCli, ASecondWriterWaitsOrIsRefusedByOption) {
  const fs::path d = fresh("lock");
  const auto& s = survey();
  const std::string out = (d / "store").string();
  ASSERT_EQ(run("build --quiet " + build_args(s, out)).code, 0);
  const std::string append =
      "build --quiet --append " + out + " --trajectory " + s.trajectory + " --scans " + s.scans + " --wifi " + s.wifi;
  pid_t waiter = -1;
  {
    const maps::StoreLock held = maps::StoreLock::acquire(out);  // this test is the other writer
    CmdResult r = run(append + " --no-wait");
    EXPECT_EQ(r.code, 3) << r.out;
    EXPECT_NE(r.out.find("pid " + std::to_string(::getpid())), std::string::npos) << r.out;
    const auto t0 = std::chrono::steady_clock::now();
    r = run(append + " --lock-timeout 1");
    EXPECT_EQ(r.code, 3) << r.out;
    EXPECT_GE(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
    EXPECT_NE(r.out.find("--lock-timeout"), std::string::npos) << r.out;
    EXPECT_EQ(sessions_of(out), 1);
    // By default it waits, says so, and goes on once the lock is free.
    waiter = spawn({"build", "--append", out, "--trajectory", s.trajectory, "--scans", s.scans, "--wifi", s.wifi},
                   d / "waiter.log");
    // (the waiter starts slowly on a loaded machine: wait for its message rather than for a fixed time)
    bool said = false;
    for (int i = 0; i < 1200 && !said; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      said = io::read_file((d / "waiter.log").string()).find("waiting") != std::string::npos;
    }
    EXPECT_TRUE(said) << io::read_file((d / "waiter.log").string());
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    EXPECT_EQ(::waitpid(waiter, nullptr, WNOHANG), 0) << "the second writer did not wait";
    EXPECT_EQ(sessions_of(out), 1);
  }  // the lock is released here
  EXPECT_EQ(wait_exit(waiter), 0) << io::read_file((d / "waiter.log").string());
  EXPECT_EQ(sessions_of(out), 2);
  EXPECT_EQ(run("verify --quiet " + out).code, 0);
}

TEST(StoreLockCli, TwoConcurrentAppendsLoseNoSurvey) {
  const fs::path d = fresh("concurrent");
  const auto& s = survey();
  const auto b = fixture::write_survey((d / "b").string(), 120, 500.0, 30.0, 0, 0x100);
  const auto c = fixture::write_survey((d / "c").string(), 120, 900.0, 60.0, 0, 0x200);
  const std::string out = (d / "store").string();
  ASSERT_EQ(run("build --quiet " + build_args(s, out)).code, 0);
  const pid_t p1 = spawn({"build", "--append", out, "--trajectory", b.trajectory, "--scans", b.scans, "--wifi", b.wifi},
                         d / "a1.log");
  const pid_t p2 = spawn({"build", "--append", out, "--trajectory", c.trajectory, "--scans", c.scans, "--wifi", c.wifi},
                         d / "a2.log");
  const int rc1 = wait_exit(p1), rc2 = wait_exit(p2);
  const std::string l1 = io::read_file((d / "a1.log").string()), l2 = io::read_file((d / "a2.log").string());
  EXPECT_EQ(rc1, 0) << l1;
  EXPECT_EQ(rc2, 0) << l2;
  EXPECT_EQ(sessions_of(out), 3) << "a survey was lost";
  const json m = json::parse(io::read_file(out + "/manifest.json"));
  EXPECT_EQ(m["store_version"], 3);
  EXPECT_NE((l1 + l2).find("version 2"), std::string::npos);
  EXPECT_NE((l1 + l2).find("version 3"), std::string::npos);
  EXPECT_EQ(run("verify --quiet " + out).code, 0);
  EXPECT_TRUE(temporaries(d).empty());
}

TEST(StoreLockCli, PublishRefusesWhenTheStoreChangedBehindTheLock) {
  // A writer that ignores the lock (an older radiomap; here the test editing the manifest) replaces the store while
  // a build runs: the build must not publish over it.
  const fs::path d = fresh("behind");
  const auto& s = survey();
  const auto big = fixture::write_survey((d / "big").string(), 400, 500.0, 30.0, 0, 0x100);
  const std::string out = (d / "store").string();
  ASSERT_EQ(run("build --quiet " + build_args(s, out)).code, 0);
  const pid_t pid =
      spawn({"build", "--append", out, "--trajectory", big.trajectory, "--scans", big.scans, "--wifi", big.wifi},
            d / "append.log");
  const fs::path tmp = d / (".store.tmp-" + std::to_string(pid));
  bool seen = false;
  for (int i = 0; i < 2000 && !seen; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    std::error_code ec;
    seen = fs::exists(tmp, ec);
  }
  ASSERT_TRUE(seen) << "the append never started writing";
  json m = json::parse(io::read_file(out + "/manifest.json"));
  m["tool_version"] = "foreign-writer";
  std::ofstream(out + "/manifest.json") << m.dump(2) << "\n";
  const int rc = wait_exit(pid);
  const std::string log = io::read_file((d / "append.log").string());
  EXPECT_EQ(rc, 3) << log;
  EXPECT_NE(log.find("changed while this build ran"), std::string::npos) << log;
  EXPECT_EQ(json::parse(io::read_file(out + "/manifest.json"))["tool_version"], "foreign-writer");
  EXPECT_TRUE(temporaries(d).empty());
}

// ------------------------------------------------------------------------------------------------------------------
// Defect 3: the simulator's numbers.

namespace {

// The first obstacle of a site, added (a 0.2 m box 0.9 m beside small_site.json's first run) when it has none.
json& obstacle(json& site) {
  json& list = site["geometry"]["obstacles"];
  if (list.is_null() || list.empty())
    list = json::array({{{"shape", "box"}, {"center", {14, 1.0}}, {"size_m", {0.2, 0.2}}}});
  return list[0];
}

}  // namespace

TEST(SimulateGuards, AbsurdNumbersAreRefusedByFieldQuickly) {
  const fs::path d = fresh("simguards");
  const json base = json::parse(io::read_file(std::string(RADIOMAP_SOURCE_DIR) + "/tests/report/small_site.json"));
  struct Case {
    std::string what, field;
    std::function<void(json&)> edit;
  };
  const std::vector<Case> cases = {
      {"start time 1e308", "runs[0].start_time_s", [](json& j) { j["runs"][0]["start_time_s"] = 1e308; }},
      {"width 1e308", "width_m", [](json& j) { j["geometry"]["spaces"][0]["width_m"] = 1e308; }},
      {"speed 1e-9", "runs[0].speed_mps", [](json& j) { j["runs"][0]["speed_mps"] = 1e-9; }},
      {"AP position 1e308", "access_points[0].position", [](json& j) { j["access_points"][0]["position"][0] = 1e308; }},
      {"wall loss 1e308", "attenuation_db",
       [](json& j) {
         j["geometry"]["materials"] = {{"drywall", {{"attenuation_db", 1e308}}}};
       }},
      {"path loss 1e308", "radio.pl_d0_db", [](json& j) { j["radio"]["pl_d0_db"] = 1e308; }},
      {"exponent 1e308", "radio.path_loss_exponent", [](json& j) { j["radio"]["path_loss_exponent"] = 1e308; }},
      {"door every 1e-9 m", "every_m",
       [](json& j) {
         j["geometry"]["spaces"][0]["features"][0]["every_m"] = 1e-9;
         j["geometry"]["spaces"][0]["features"][0]["width_m"] = 1e-10;
       }},
      {"waypoint 1e308", "runs[0].waypoints", [](json& j) { j["runs"][0]["waypoints"][1][0] = 1e308; }},
      // Obstacles (a box 0.9 m beside the path unless edited): was exit 4 (vector larger than max_size) for a far
      // corner; a 1e-9 m box and a 1e-300 m top were accepted; a 10^6-copy grid took 30 s and 0.9 GB per entry.
      {"obstacle center 1e308", "geometry.obstacles[0]",
       [](json& j) {
         obstacle(j)["center"] = {1e308, 0};
       }},
      {"obstacle size 1e308", "geometry.obstacles[0]",
       [](json& j) {
         obstacle(j)["size_m"] = {1e308, 1e308};
       }},
      {"obstacle radius 1e300", "geometry.obstacles[0]",
       [](json& j) {
         json& o = obstacle(j);
         o.erase("size_m");
         o["shape"] = "cylinder";
         o["radius_m"] = 1e300;
       }},
      {"obstacle grid every 1e308", "geometry.obstacles[0]",
       [](json& j) {
         obstacle(j)["grid"] = {{"count", {2, 1}}, {"every_m", {1e308, 0}}};
       }},
      {"obstacle size 1e-9", "geometry.obstacles[0]",
       [](json& j) {
         obstacle(j)["size_m"] = {1e-9, 1e-9};
       }},
      {"obstacle height 1e-300", "geometry.obstacles[0].height_m", [](json& j) { obstacle(j)["height_m"] = 1e-300; }},
      {"obstacle grid 1000 x 1000", "geometry.obstacles[0].grid",
       [](json& j) {
         obstacle(j)["center"] = {100, 100};
         obstacle(j)["grid"] = {{"count", {1000, 1000}}, {"every_m", {0.5, 0.5}}};
       }},
  };
  for (const auto& c : cases) {
    json j = base;
    c.edit(j);
    const fs::path site = d / "site.json";
    std::ofstream(site) << j.dump();
    const auto t0 = std::chrono::steady_clock::now();
    const CmdResult r = run("simulate --quiet " + site.string() + " --lidar-stride 50 --out " + (d / "out").string(),
                            "timeout -s KILL 60 ");
    EXPECT_EQ(r.code, 3) << c.what << ": " << r.out;
    EXPECT_NE(r.out.find(c.field), std::string::npos) << c.what << ": " << r.out;
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 30.0) << c.what;
    EXPECT_FALSE(fs::exists(d / "out")) << c.what;
    EXPECT_TRUE(temporaries(d).empty()) << c.what;
    fs::remove_all(d / "out");
    for (const auto& t : temporaries(d)) fs::remove_all(t);
  }
}

// ------------------------------------------------------------------------------------------------------------------
// Defect 7: the right exit code, the file named.

TEST(ExitCodes, BadInputIsThreeAndNamesTheFile) {
  const fs::path d = fresh("codes");
  const auto& s = survey();
  const std::string out = (d / "store").string();
  // A scan with a coordinate near 3e38.
  const fs::path scans = d / "scans";
  fs::copy(s.scans, scans, fs::copy_options::recursive);
  fs::copy_file(fs::path(s.dir) / "run.json", d / "run.json");  // the LiDAR model, next to the scans
  LidarScan far = fixture::scan_at(s.motion.pose(0.05), fixture::model());
  far.points[3] = Eigen::Vector3f(3e38f, 0, 0);
  io::write_pcd_binary((scans / "000000.pcd").string(), far);
  CmdResult r = run("build --quiet --trajectory " + s.trajectory + " --scans " + scans.string() + " --wifi " + s.wifi +
                    " --out " + out);
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("000000.pcd"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out));
  // voxel_m = 1e-9.
  std::ofstream(d / "tiny.json") << "{\"map\": {\"voxel_m\": 1e-9}}";
  r = run("build --quiet " + build_args(s, out) + " --config " + (d / "tiny.json").string());
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("voxel_m"), std::string::npos) << r.out;
  // An empty or garbage file where an ILC path file is expected (no --trajectory).
  std::ofstream(d / "empty.txt").close();
  std::ofstream(d / "garbage.txt") << "\x01\x02 this is not a Wi-Fi log\n";
  for (const char* f : {"empty.txt", "garbage.txt"}) {
    r = run("build --quiet --wifi " + (d / f).string() + " --out " + out);
    EXPECT_EQ(r.code, 3) << f << ": " << r.out;
    EXPECT_NE(r.out.find(f), std::string::npos) << r.out;
  }
  // A directory where a JSON file is expected.
  fs::create_directories(d / "adir.json");
  r = run("build --quiet " + build_args(s, out) + " --config " + (d / "adir.json").string());
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("is a directory"), std::string::npos) << r.out;
}

TEST(ExitCodes, OutOfMemoryIsSaidAsSuchOnAValidFile) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer reserves terabytes of address space: ulimit -v cannot be used under it";
#else
  const fs::path d = fresh("oom");
  const auto& s = survey();
  // A valid cloud of 12 million points (144 MB of floats) read under a 600 MB address-space limit.
  LidarScan big;
  big.points.assign(12000000, Eigen::Vector3f(1, 2, 3));
  const std::string pcd = (d / "big.pcd").string();
  io::write_pcd_binary(pcd, big);
  const std::string store = (d / "store").string();
  ASSERT_EQ(run("build --quiet " + build_args(s, store)).code, 0);
  const CmdResult r =
      run("query " + store + " --scan " + pcd + " --wifi " + s.wifi, "ulimit -v 600000 2>/dev/null && ");
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("out of memory"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("malformed"), std::string::npos) << r.out;
#endif
}

// ------------------------------------------------------------------------------------------------------------------
// Defect 8: strict Wi-Fi logs.

TEST(WifiLogs, BackwardsTimesAndJunkRowsAreNotAcceptedSilently) {
  const fs::path d = fresh("wifi");
  const auto& s = survey();
  const std::string out = (d / "store").string();
  // An ESP32 log whose scan times go backwards.
  std::vector<WifiScan> scans = s.wifi_scans;
  ASSERT_GE(scans.size(), 3u);
  std::swap(scans[1].stamp, scans[2].stamp);
  io::write_esp32_log((d / "back.log").string(), scans);
  CmdResult r = run("build --quiet --trajectory " + s.trajectory + " --scans " + s.scans + " --wifi " +
                    (d / "back.log").string() + " --out " + out);
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("back.log:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("t_s"), std::string::npos) << r.out;
  // A WiGLE CSV with a 2 MB junk row: an error naming its line, not a silent skip.
  std::vector<io::WigleRow> wrows;
  for (const auto& scan : s.wifi_scans)
    for (const auto& a : scan.readings) {
      io::WigleRow w;
      w.reading = a;
      w.first_seen_unix = scan.stamp;
      wrows.push_back(w);
    }
  io::write_wigle_csv((d / "good.csv").string(), wrows);
  const auto lines = io::read_lines((d / "good.csv").string());
  std::string junk(2 << 20, 'z');
  for (std::size_t i = 100; i < junk.size(); i += 1000) junk[i] = ',';
  {
    std::ofstream f(d / "junk.csv");
    for (std::size_t i = 0; i < lines.size(); ++i) f << lines[i] << "\n" << (i == 2 ? junk + "\n" : "");
  }
  r = run("build --quiet --wifi " + (d / "junk.csv").string() + " --trajectory " + s.trajectory + " --out " + out);
  EXPECT_EQ(r.code, 3) << r.out.substr(0, 500);
  EXPECT_NE(r.out.find("junk.csv:4"), std::string::npos) << r.out.substr(0, 500);
  EXPECT_FALSE(fs::exists(out));
  // Rows of other radios are skipped, and the build says how many.
  {
    std::ofstream f(d / "ble.csv");
    for (std::size_t i = 0; i < lines.size(); ++i)
      f << lines[i] << "\n"
        << (i == 2 ? "aa:bb:cc:dd:ee:ff,phone,Misc [LE],1970-01-01 00:01:41,0,-60,0,0,0,1,BLE\n" : "");
  }
  r = run("build --wifi " + (d / "ble.csv").string() + " --trajectory " + s.trajectory + " --out " + out);
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("1 of " + std::to_string(wrows.size() + 1) + " rows skipped"), std::string::npos) << r.out;
}

TEST(ExitCodes, CheckEvalFindsScanFilesBesideTheEvalFileAndNamesIt) {
  // eval.json keeps scan_file as given to `radiomap eval` (relative here); `check --eval` run from elsewhere looks
  // in the working directory, then beside eval.json, and names eval.json (not "(inline JSON)") when it finds none.
  const fs::path d = fresh("evalpaths");
  const auto s = fixture::write_survey((d / "survey").string(), 40, 100.0, 0.0);
  fs::copy_file(s.trajectory, d / "survey" / "trajectory_gt.tum");
  const std::string store = (d / "store").string();
  ASSERT_EQ(run("build --quiet " + build_args(s, store)).code, 0);
  const CmdResult e = run("--quiet eval " + store + " --queries survey --out ev", "cd " + d.string() + " && ");
  ASSERT_EQ(e.code, 0) << e.out;
  ASSERT_NE(io::read_file((d / "ev/eval.json").string()).find("\"survey/lidar/"), std::string::npos);
  fs::copy_file(d / "ev/eval.json", d / "eval.json");
  const std::string thr = std::string(RADIOMAP_SOURCE_DIR) + "/examples/ci/thresholds.json";
  CmdResult r = run("--quiet check " + store + " --eval " + (d / "eval.json").string() + " --thresholds " + thr +
                        " --out " + (d / "ci").string(),
                    "cd / && ");
  EXPECT_TRUE(r.code == 0 || r.code == 1) << r.out;  // the check ran (its verdict is not the point here)
  EXPECT_TRUE(fs::exists(d / "ci/artifacts/trajectory.png")) << r.out;
  r = run("--quiet check " + store + " --eval " + (d / "ev/eval.json").string() + " --thresholds " + thr + " --out " +
              (d / "ci2").string(),
          "cd / && ");
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find((d / "ev/eval.json").string()), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("(inline JSON)"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d / "ci2"));
}

// ------------------------------------------------------------------------------------------------------------------
// Defect 5: a JSON number beyond double (1e400) is bad input in every JSON reader, not an internal error.

TEST(Json, ANumberBeyondDoubleIsBadInputEverywhere) {
  const fs::path d = fresh("json1e400");
  const auto& s = survey();
  const std::string store = (d / "store").string();
  ASSERT_EQ(run("build --quiet " + build_args(s, store)).code, 0);
  std::string site = io::read_file(std::string(RADIOMAP_SOURCE_DIR) + "/tests/report/small_site.json");
  site.replace(site.find("\"speed_mps\": 2.0"), 16, "\"speed_mps\": 1e400");
  std::ofstream(d / "site.json") << site;
  std::ofstream(d / "thr.json") << "{\"min_converged_fraction\": 1e400}";
  std::ofstream(d / "eval.json") << "{\"queries\": [], \"num_queries\": 1e400}";
  std::ofstream(d / "ok_thr.json") << "{\"min_converged_fraction\": 0.5}";
  const std::string thr = (d / "thr.json").string(), eval = (d / "eval.json").string();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"simulate " + (d / "site.json").string() + " --out " + (d / "sim").string(), "site.json"},
      {"check " + store + " --eval " + eval + " --thresholds " + thr + " --out " + (d / "c1").string(), "thr.json"},
      {"check " + store + " --eval " + eval + " --thresholds " + (d / "ok_thr.json").string() + " --out " +
           (d / "c2").string(),
       "eval.json"},
      {"render recall --eval-json " + eval + " --out " + (d / "r.png").string(), "eval.json"},
      {"report " + store + " --eval " + eval + " --out " + (d / "rep").string(), "eval.json"},
  };
  for (const auto& [args, file] : cases) {
    const CmdResult r = run("--quiet " + args);
    EXPECT_EQ(r.code, 3) << args << "\n" << r.out;
    EXPECT_NE(r.out.find(file), std::string::npos) << args << "\n" << r.out;
    EXPECT_EQ(r.out.find("internal error"), std::string::npos) << args << "\n" << r.out;
  }
  EXPECT_TRUE(temporaries(d).empty());
}
