// End to end through the real `radiomap` command on a small simulated site (tests/report/small_site.json):
// simulate -> build -> check -> report. The references: the site file (its APs' MACs), the eval.json the engine
// wrote (fused top-1 recall recomputed here by counting its queries), the JUnit schema and Python's xml parser.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "common/test_util.hpp"

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

using test_util::read_bytes;
int sh(const std::string& cmd) { return test_util::shell(cmd); }

const std::string kExe = RADIOMAP_EXE;
const std::string kSrc = std::string(RADIOMAP_SOURCE_DIR) + "/tests/report/";
const std::string kPy = RADIOMAP_PYTHON3;

/// The survey, the store, a check run and a report, made once per build of `radiomap` and shared by the tests
/// (each CTest process would otherwise redo them). Built in a staging folder and renamed, so concurrent test
/// processes never see a half-made fixture.
const fs::path& fixture() {
  static const fs::path dir = [] {
    struct stat st {};
    ::stat(kExe.c_str(), &st);
    const std::string key = std::to_string(st.st_mtime) + "-" + std::to_string(st.st_size);
    const fs::path root = fs::path(RADIOMAP_BINARY_DIR) / "tests" / "report" / "e2e";
    const fs::path done = root / key;
    if (fs::exists(done / "ok")) return done;
    // One process makes it; the others (ctest -j) wait on the lock and then find it made.
    fs::create_directories(root);
    const int lock = ::open((root / ".lock").c_str(), O_CREAT | O_RDWR, 0644);
    if (lock >= 0) ::flock(lock, LOCK_EX);
    struct Unlock {
      int fd;
      ~Unlock() {
        if (fd >= 0) ::close(fd);
      }
    } unlock{lock};
    if (fs::exists(done / "ok")) return done;
    for (const auto& e : fs::directory_iterator(root))  // fixtures of older builds
      if (e.is_directory() && e.path() != done) fs::remove_all(e.path());
    const fs::path tmp = root / (key + ".partial-" + std::to_string(::getpid()));
    fs::remove_all(tmp);
    fs::create_directories(tmp);
    const std::string t = tmp.string();
    std::ofstream(tmp / "loose.json") << R"({"min_recall_at_1": {"fused": 0.01}, "max_mean_error_m": {"fused": 1000}})";
    const std::string q = kExe + " -q ";
    const bool ok =
        sh(q + "simulate " + kSrc + "small_site.json --out " + t + "/survey --lidar-stride 4 --threads 2") == 0 &&
        sh(q + "build --trajectory " + t + "/survey/run0/trajectory_estimate.tum --scans " + t +
           "/survey/run0/lidar --wifi " + t + "/survey/run0/wifi.log --out " + t + "/map.store > /dev/null") == 0 &&
        sh(q + "check " + t + "/map.store --queries " + t + "/survey/run1 --thresholds " + t + "/loose.json --out " +
           t + "/check > " + t + "/check.stdout") == 0 &&
        sh(q + "report " + t + "/map.store --eval " + t + "/check/eval/eval.json --out " + t + "/report > /dev/null") ==
            0;
    if (!ok) return tmp;  // the tests then fail on the missing files, naming them
    std::ofstream(tmp / "ok") << key;
    std::error_code ec;
    fs::rename(tmp, done, ec);  // another process may have won the race: use its fixture
    if (ec) fs::remove_all(tmp);
    return done;
  }();
  return dir;
}

/// A mode's top-1 recall recomputed from the engine's per-query answers (fused: its "correct" flag; lidar, wifi:
/// the first candidate within the configured radius).
double top1_recall(const json& eval, const std::string& mode) {
  const double radius = eval.at("config").at("correct_radius_m").get<double>();
  std::size_t correct = 0;
  for (const auto& q : eval.at("queries")) {
    if (mode == "fused") {
      correct += q.at("fused").is_object() && q.at("fused").at("correct").get<bool>();
    } else {
      const json& c = q.at(mode + "_candidates");
      correct += !c.empty() && c.at(0).at("error_m").get<double>() <= radius;
    }
  }
  return double(correct) / double(eval.at("queries").size());
}

std::string run_check(const fs::path& f, const std::string& thresholds_json, const std::string& out, int* rc) {
  const fs::path thr = f / (out + ".json");
  std::ofstream(thr) << thresholds_json;
  const std::string err = (f / (out + ".stderr")).string();
  *rc = sh(kExe + " -q check " + (f / "map.store").string() + " --eval " + (f / "check/eval/eval.json").string() +
           " --thresholds " + thr.string() + " --out " + (f / out).string() + " --no-artifacts > /dev/null 2> " + err);
  return read_bytes(err);
}

}  // namespace

TEST(CheckCli, ExitsOneNamingTheThresholdJustAboveAndZeroJustBelow) {
  const fs::path& f = fixture();
  const json eval = json::parse(read_bytes(f / "check/eval/eval.json"));
  // The first mode whose recall leaves room above it (the fused one may well be 100 % on this small site).
  std::string mode;
  double recall = 0.0;
  for (const char* m : {"fused", "wifi", "lidar"}) {
    recall = top1_recall(eval, m);
    if (recall > 0.05 && recall < 0.999) {
      mode = m;
      break;
    }
  }
  ASSERT_FALSE(mode.empty()) << "every mode's recall is 0 or 1 on the fixture";
  EXPECT_NEAR(eval["modes"][mode]["top1_recall"].get<double>(), recall, 1e-9);
  char above[160], below[160];
  std::snprintf(above, sizeof above, R"({"min_recall_at_1": {"%s": %.6f}})", mode.c_str(), recall + 1e-4);
  std::snprintf(below, sizeof below, R"({"min_recall_at_1": {"%s": %.6f}})", mode.c_str(), recall - 1e-4);
  int rc = -1;
  const std::string err_above = run_check(f, above, "above", &rc);
  EXPECT_EQ(rc, 1) << err_above;
  EXPECT_NE(err_above.find("check failed: min_recall_at_1." + mode), std::string::npos) << err_above;
  const std::string err_below = run_check(f, below, "below", &rc);
  EXPECT_EQ(rc, 0) << err_below;
  EXPECT_EQ(err_below.find("check failed"), std::string::npos) << err_below;
  // A maximum: the mean fused error just below fails, just above holds.
  const double mean = eval["modes"]["fused"]["mean_error_m"].get<double>();
  char emax[160];
  std::snprintf(emax, sizeof emax, R"({"max_mean_error_m": {"fused": %.6f}})", mean * 0.999);
  EXPECT_NE(run_check(f, emax, "emax", &rc).find("max_mean_error_m.fused"), std::string::npos);
  EXPECT_EQ(rc, 1);
  std::snprintf(emax, sizeof emax, R"({"max_mean_error_m": {"fused": %.6f}})", mean * 1.001 + 1e-6);
  run_check(f, emax, "emax2", &rc);
  EXPECT_EQ(rc, 0);
}

TEST(EvalCli, RefusesABadVerificationOptionNamingItAndWritesNothing) {
  const fs::path& f = fixture();
  for (const std::string bad : {"--verify-radius -1", "--verify-k 0"}) {
    const fs::path out = f / "eval_bad";
    const std::string err = (f / "eval_bad.stderr").string();
    const int rc = sh(kExe + " -q eval " + (f / "map.store").string() + " --queries " + (f / "survey/run1").string() +
                      " " + bad + " --out " + out.string() + " > /dev/null 2> " + err);
    EXPECT_EQ(rc, 2) << bad;
    const std::string msg = read_bytes(err);
    EXPECT_NE(msg.find(bad.substr(0, bad.find(' '))), std::string::npos) << msg;
    EXPECT_FALSE(fs::exists(out)) << bad;
  }
}

// LiDAR-only and Wi-Fi-only query runs through `radiomap eval` (copies of the fixture's run1 without wifi.log, resp.
// without lidar/): the queries are every --stride-th LiDAR frame (their stamps those of lidar/times.txt), resp.
// every Wi-Fi scan (their count that of wifi_gt.tum, one pose per scan); the modes reported are the run's.
// `build --run` takes the same run directory as the explicit --trajectory/--scans/--wifi form.
// `radiomap query` without --wifi: a LiDAR-only query. Frame 000040 of the map run (stamp 104.0 s) is placed at its
// pose in the map, the run's trajectory_estimate.tum line at that stamp (the store was built from it).
TEST(QueryCli, ALidarOnlyQueryFindsTheMapRunsOwnFrame) {
  const fs::path& f = fixture();
  const std::string store = (f / "map.store").string(), scan = (f / "survey/run0/lidar/000040.pcd").string();
  std::vector<double> ref;
  {
    std::ifstream in(f / "survey/run0/trajectory_estimate.tum");
    for (std::string l; std::getline(in, l);) {
      if (l.empty() || l[0] == '#') continue;
      std::istringstream ls(l);
      std::vector<double> v(8);
      for (double& x : v) ls >> x;
      if (std::abs(v[0] - 104.0) < 1e-6) ref = v;
    }
  }
  ASSERT_EQ(ref.size(), 8u) << "no pose at 104.0 s";
  const fs::path out = f / "query_lidar_only.json", err = f / "query_lidar_only.err";
  ASSERT_EQ(sh(kExe + " query " + store + " --scan " + scan + " --json > " + out.string() + " 2> " + err.string()), 0)
      << read_bytes(err);
  const json q = json::parse(read_bytes(out));
  EXPECT_EQ(q["fused"]["branch"], "lidar_only");
  EXPECT_TRUE(q["wifi_candidates"].empty());
  ASSERT_FALSE(q["registration"]["T_map_robot"].is_null());
  const auto& T = q["registration"]["T_map_robot"];
  const double dx = T[3].get<double>() - ref[1], dy = T[7].get<double>() - ref[2];
  EXPECT_LT(std::hypot(dx, dy), 0.3) << q["registration"].dump();
  // Heading: the reference quaternion's yaw against the pose's.
  const double qx = ref[4], qy = ref[5], qz = ref[6], qw = ref[7];
  const double yaw_ref = std::atan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz));
  const double yaw = std::atan2(T[4].get<double>(), T[0].get<double>());
  EXPECT_LT(std::abs(std::remainder(yaw - yaw_ref, 2 * M_PI)), 3.0 * M_PI / 180.0);
  // --tum needs --stamp without a Wi-Fi scan; nothing at all to query is a usage error too.
  const fs::path tum = f / "query_lidar_only.tum";
  fs::remove(tum);
  EXPECT_EQ(sh(kExe + " -q query " + store + " --scan " + scan + " --tum " + tum.string() + " > /dev/null 2>&1"), 2);
  EXPECT_FALSE(fs::exists(tum));
  EXPECT_EQ(sh(kExe + " -q query " + store + " --scan " + scan + " --tum " + tum.string() + " --stamp 104 > /dev/null"),
            0);
  EXPECT_TRUE(fs::exists(tum));
  EXPECT_EQ(sh(kExe + " -q query " + store + " > /dev/null 2>&1"), 2);
}

TEST(EvalCli, EvaluatesLidarOnlyAndWifiOnlyRuns) {
  const fs::path& f = fixture();
  const fs::path lo = f / "run1_lidar_only", wo = f / "run1_wifi_only";
  fs::remove_all(lo);
  fs::remove_all(wo);
  fs::create_directories(lo);
  fs::create_directories(wo);
  fs::create_directory_symlink(f / "survey/run1/lidar", lo / "lidar");
  fs::copy_file(f / "survey/run1/trajectory_gt.tum", lo / "trajectory_gt.tum");
  for (const char* n : {"trajectory_gt.tum", "wifi.log", "wifi_gt.tum"}) fs::copy_file(f / "survey/run1" / n, wo / n);
  auto lines = [](const fs::path& p) {
    std::vector<std::string> v;
    std::ifstream in(p);
    for (std::string l; std::getline(in, l);)
      if (!l.empty() && l[0] != '#') v.push_back(l);
    return v;
  };
  const std::string store = (f / "map.store").string();
  ASSERT_EQ(sh(kExe + " -q eval " + store + " --queries " + lo.string() + " --stride 3 --no-registration --out " +
               (f / "ev_lidar").string() + " > /dev/null"),
            0);
  const json el = json::parse(read_bytes(f / "ev_lidar/eval.json"));
  const std::vector<std::string> times = lines(f / "survey/run1/lidar/times.txt");
  ASSERT_EQ(el["queries"].size(), (times.size() + 2) / 3);
  for (std::size_t k = 0; k < el["queries"].size(); ++k)
    EXPECT_NEAR(el["queries"][k]["stamp"].get<double>(), std::stod(times[3 * k]), 1e-6) << k;
  EXPECT_EQ(el["config"]["queries_kind"], "lidar");
  EXPECT_FALSE(el["modes"].contains("wifi"));
  EXPECT_NEAR(el["modes"]["lidar"]["top1_recall"].get<double>(), top1_recall(el, "lidar"), 1e-9);
  for (const auto& q : el["queries"]) EXPECT_TRUE(q["wifi_candidates"].empty());

  ASSERT_EQ(sh(kExe + " -q eval " + store + " --queries " + wo.string() + " --out " + (f / "ev_wifi").string() +
               " > /dev/null"),
            0);
  const json ew = json::parse(read_bytes(f / "ev_wifi/eval.json"));
  EXPECT_EQ(ew["queries"].size(), lines(wo / "wifi_gt.tum").size());
  EXPECT_EQ(ew["config"]["queries_kind"], "wifi");
  EXPECT_FALSE(ew["modes"].contains("lidar"));
  EXPECT_NEAR(ew["modes"]["wifi"]["top1_recall"].get<double>(), top1_recall(ew, "wifi"), 1e-9);
  // --wifi-kernel-width reaches the engine (eval.json's config) and moves the kernel position; 0 is refused.
  ASSERT_EQ(sh(kExe + " -q eval " + store + " --queries " + wo.string() + " --wifi-kernel-width 0.5 --out " +
               (f / "ev_wifi_kw").string() + " > /dev/null"),
            0);
  const json ek = json::parse(read_bytes(f / "ev_wifi_kw/eval.json"));
  EXPECT_DOUBLE_EQ(ek["config"]["wifi_kernel_width"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(ew["config"]["wifi_kernel_width"].get<double>(), 0.08);
  std::size_t moved = 0;
  for (std::size_t k = 0; k < ew["queries"].size(); ++k)
    moved += ew["queries"][k]["wifi_position"] != ek["queries"][k]["wifi_position"] ? 1 : 0;
  EXPECT_GT(moved, 0u);
  EXPECT_EQ(sh(kExe + " -q eval " + store + " --queries " + wo.string() + " --wifi-kernel-width 0 --out " +
               (f / "ev_wifi_kw0").string() + " > /dev/null 2>&1"),
            2);
  // The profile check's options reach eval.json's config (defaults: the radio's candidates, no LiDAR ones, rays to
  // the sensor's range, the near-horizontal band only); out of range, a usage error.
  const json& pd = ew["config"]["profile_check"];
  EXPECT_EQ(pd["candidates"], "wifi");
  EXPECT_EQ(pd["lidar_k"].get<int>(), 0);
  EXPECT_DOUBLE_EQ(pd["range_m"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(pd["off_horizon_max_deg"].get<double>(), 0.0);
  EXPECT_EQ(pd["model"], "likelihood");
  EXPECT_EQ(pd["fit_sigma"], true);
  EXPECT_DOUBLE_EQ(pd["rank_prior"].get<double>(), 5.0);
  EXPECT_EQ(ew["config"]["radio_answer"], "wifi_position");
  ASSERT_EQ(sh(kExe + " -q eval " + store + " --queries " + wo.string() +
               " --profile-check-selection --profile-check-lidar-k 2 --profile-check-range 30"
               " --profile-check-off-horizon 10 --profile-check-model mean --profile-check-scan-sigma"
               " --profile-check-rank-prior 0.5 --radio-answer-best-match --out " +
               (f / "ev_wifi_pc").string() + " > /dev/null"),
            0);
  const json pc = json::parse(read_bytes(f / "ev_wifi_pc/eval.json"))["config"]["profile_check"];
  EXPECT_EQ(pc["candidates"], "selection");
  EXPECT_EQ(pc["lidar_k"].get<int>(), 2);
  EXPECT_DOUBLE_EQ(pc["range_m"].get<double>(), 30.0);
  EXPECT_DOUBLE_EQ(pc["off_horizon_max_deg"].get<double>(), 10.0);
  EXPECT_EQ(pc["model"], "mean");
  EXPECT_EQ(pc["fit_sigma"], false);
  EXPECT_DOUBLE_EQ(pc["rank_prior"].get<double>(), 0.5);
  EXPECT_EQ(json::parse(read_bytes(f / "ev_wifi_pc/eval.json"))["config"]["radio_answer"], "best_match");
  EXPECT_EQ(sh(kExe + " -q eval " + store + " --queries " + wo.string() + " --profile-check-rank-prior -1 --out " +
               (f / "ev_wifi_pc4").string() + " > /dev/null 2>&1"),
            2);
  EXPECT_EQ(sh(kExe + " -q eval " + store + " --queries " + wo.string() + " --profile-check-model median --out " +
               (f / "ev_wifi_pc3").string() + " > /dev/null 2>&1"),
            2);
  EXPECT_EQ(sh(kExe + " -q eval " + store + " --queries " + wo.string() + " --profile-check-off-horizon 95 --out " +
               (f / "ev_wifi_pc2").string() + " > /dev/null 2>&1"),
            2);

  // build --run: the same keyframes and fingerprints as the fixture's store built from the explicit inputs.
  const fs::path st2 = f / "map_run.store";
  fs::remove_all(st2);
  ASSERT_EQ(sh(kExe + " -q build --run " + (f / "survey/run0").string() + " --out " + st2.string() + " > /dev/null"),
            0);
  for (const char* file : {"keyframes.csv", "descriptors.npy", "fingerprints.csv"}) {
    ASSERT_TRUE(fs::exists(f / "map.store" / file)) << file;
    EXPECT_EQ(read_bytes(st2 / file), read_bytes(f / "map.store" / file)) << file;
  }
}

TEST(CheckCli, JUnitOfTheRealEvaluationValidatesWithTheRightCounts) {
  const fs::path& f = fixture();
  const json eval = json::parse(read_bytes(f / "check/eval/eval.json"));
  const std::size_t n = eval.at("queries").size();
  std::size_t wrong = 0;
  for (const auto& q : eval["queries"])
    if (!(q["fused"].is_object() && q["fused"]["correct"].get<bool>())) ++wrong;
  // loose.json: 2 thresholds that hold; a query fails exactly when its fused top-1 is wrong.
  // Only thresholds gate: no <failure>, the wrong queries are <skipped> (informational).
  EXPECT_EQ(sh(kPy + " " + kSrc + "validate_junit.py " + kSrc + "junit.xsd " + (f / "check/junit.xml").string() + " " +
               std::to_string(2 + n) + " 0 --skipped=" + std::to_string(wrong)),
            0);
  // Artifacts: one overlay per failing query plus the 3 worst passing ones, and the trajectory figure.
  std::size_t fail_png = 0, worst_png = 0;
  for (const auto& e : fs::directory_iterator(f / "check/artifacts")) {
    const std::string name = e.path().filename().string();
    if (name.size() > 8 && name.substr(name.size() - 8) == "fail.png") ++fail_png;
    if (name.size() > 9 && name.substr(name.size() - 9) == "worst.png") ++worst_png;
  }
  EXPECT_EQ(fail_png, wrong);
  EXPECT_EQ(worst_png, std::min<std::size_t>(3, n - wrong));
  EXPECT_TRUE(fs::is_regular_file(f / "check/artifacts/trajectory.png"));
  EXPECT_TRUE(fs::is_regular_file(f / "check/artifacts/trajectory_error.png"));
  const json summary = json::parse(read_bytes(f / "check/check.json"));
  EXPECT_TRUE(summary["passed"].get<bool>());
  EXPECT_EQ(summary["exit_status"].get<int>(), 0);
  EXPECT_EQ(summary["queries_failed"].get<std::size_t>(), wrong);
  // index.html links every artifact and resolves offline (check_html.py), and names each overlay.
  const std::string index = read_bytes(f / "check/index.html");
  std::string names;
  for (const auto& e : fs::directory_iterator(f / "check/artifacts"))
    if (e.path().extension() == ".png") names += " " + e.path().filename().string();
  EXPECT_EQ(sh(kPy + " " + kSrc + "check_html.py " + (f / "check/index.html").string() + names), 0);
  EXPECT_NE(index.find("PASSED"), std::string::npos);
}

/// The real command's three verdicts on one result: exit status, check.json and junit.xml.
struct Verdicts {
  int rc = -1;
  json summary;
  std::string junit;
};
Verdicts run_check_all(const fs::path& f, const std::string& thresholds_json, const std::string& out) {
  Verdicts v;
  run_check(f, thresholds_json, out, &v.rc);
  v.summary = json::parse(read_bytes(f / out / "check.json"));
  v.junit = (f / out / "junit.xml").string();
  return v;
}

TEST(CheckCli, AFailedRegistrationThresholdGivesExitOneFailedJsonAndJUnitFailures) {
  const fs::path& f = fixture();
  const json eval = json::parse(read_bytes(f / "check/eval/eval.json"));
  // The smallest registration error of a correctly placed query: a limit below it fails the mean for sure.
  double smallest = 1e9;
  for (const auto& q : eval["queries"])
    if (q["fused"].is_object() && q["fused"]["correct"].get<bool>() && q["registration"].is_object() &&
        q["registration"].contains("translation_error_m") && q["registration"]["translation_error_m"].is_number())
      smallest = std::min(smallest, q["registration"]["translation_error_m"].get<double>());
  ASSERT_LT(smallest, 1e9) << "no registered, correctly placed query in the fixture";
  char thr[120];
  std::snprintf(thr, sizeof thr, R"({"max_registration_error_m": %.9g})", smallest * 0.5);
  const Verdicts v = run_check_all(f, thr, "reg_fail");
  EXPECT_EQ(v.rc, 1);
  EXPECT_FALSE(v.summary["passed"].get<bool>());
  EXPECT_EQ(v.summary["exit_status"].get<int>(), 1);
  EXPECT_EQ(sh(kPy + " " + kSrc + "validate_junit.py " + kSrc + "junit.xsd " + v.junit + " " +
               std::to_string(1 + eval["queries"].size()) + " 1 max_registration_error_m"),
            0);
}

TEST(CheckCli, OnlyInformationalFailuresGiveExitZeroAndNoJUnitFailure) {
  const fs::path& f = fixture();
  const json eval = json::parse(read_bytes(f / "check/eval/eval.json"));
  // A limit just above the mean registration error of the correct queries holds, while the queries above the
  // mean (there is one unless all are equal) fail their own, informational case.
  double sum = 0, largest = 0;
  std::size_t n = 0;
  for (const auto& q : eval["queries"])
    if (q["fused"].is_object() && q["fused"]["correct"].get<bool>() && q["registration"].is_object() &&
        q["registration"].contains("translation_error_m") && q["registration"]["translation_error_m"].is_number()) {
      const double e = q["registration"]["translation_error_m"].get<double>();
      sum += e;
      largest = std::max(largest, e);
      ++n;
    }
  ASSERT_GT(n, 1u);
  const double limit = sum / double(n) * 1.0001;
  ASSERT_GT(largest, limit) << "every registration error equals the mean";
  char thr[120];
  std::snprintf(thr, sizeof thr, R"({"max_registration_error_m": %.9g})", limit);
  const Verdicts v = run_check_all(f, thr, "info_only");
  EXPECT_EQ(v.rc, 0);
  EXPECT_TRUE(v.summary["passed"].get<bool>());
  const std::size_t failing = v.summary["queries_failed"].get<std::size_t>();
  EXPECT_GE(failing, 1u);
  EXPECT_EQ(sh(kPy + " " + kSrc + "validate_junit.py " + kSrc + "junit.xsd " + v.junit + " " +
               std::to_string(1 + eval["queries"].size()) + " 0 --skipped=" + std::to_string(failing)),
            0);
}

TEST(CheckCli, BadThresholdsExitThreeNamingTheKeyAndWriteNothing) {
  const fs::path& f = fixture();
  int rc = -1;
  const std::string err =
      run_check(f, R"({"min_recall_at_1": {"fused": 0.5}, "max_mean_eror_m": {"fused": 5}})", "badkey", &rc);
  EXPECT_EQ(rc, 3);
  EXPECT_NE(err.find("field 'max_mean_eror_m': unknown key"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(f / "badkey"));
  for (const auto& e : fs::directory_iterator(f))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();  // a staging folder
}

TEST(ReportCli, RealStoreGivesARealPdfAndASelfContainedHtml) {
  const fs::path& f = fixture();
  const fs::path pdf = f / "report/report.pdf";
  ASSERT_TRUE(fs::is_regular_file(pdf));
  const fs::path pages = f / "pages";
  fs::create_directories(pages);
  ASSERT_EQ(sh("pdftoppm -r 20 -png " + pdf.string() + " " + (pages / "p").string()), 0);
  EXPECT_GE(std::distance(fs::directory_iterator(pages), fs::directory_iterator{}), 3);
  ASSERT_EQ(sh("pdftotext " + pdf.string() + " " + (f / "report.txt").string()), 0);
  const std::string text = read_bytes(f / "report.txt");
  // Every AP of the site file is in the inventory table.
  const json site = json::parse(read_bytes(kSrc + "small_site.json"));
  for (const auto& ap : site["access_points"])
    EXPECT_NE(text.find(ap["mac"].get<std::string>()), std::string::npos) << ap["mac"];
  EXPECT_NE(text.find("Table I"), std::string::npos);
  EXPECT_NE(text.find("Coverage gaps"), std::string::npos);
  std::string macs;
  for (const auto& ap : site["access_points"]) macs += " " + ap["mac"].get<std::string>();
  EXPECT_EQ(sh(kPy + " " + kSrc + "check_html.py " + (f / "report/index.html").string() + macs), 0);
  std::size_t images = 0;
  for (const auto& e : fs::directory_iterator(f / "report/images")) images += e.path().extension() == ".png";
  EXPECT_GE(images, 8u);  // heatmaps, gaps, two 3D views, recall, error, trajectory
}

// PDF text a reader can read: every word pdftotext finds is set at 7 pt or more. pdftotext -bbox gives each word's
// box; its height is the font's ascent + descent, 1.164 em for DejaVu Sans (0.928 + 0.236), so a word at 7 pt is
// 8.15 pt tall. pdffonts confirms the one embedded font. The raster text inside the figures is measured by
// FiguresKeepTheirTextAtSevenPoints.
void expect_every_word_at_seven_points(const fs::path& pdf, const fs::path& scratch) {
  ASSERT_TRUE(fs::is_regular_file(pdf));
  ASSERT_EQ(sh("pdftotext -bbox " + pdf.string() + " " + (scratch / "bbox.html").string()), 0);
  const std::string html = read_bytes(scratch / "bbox.html");
  std::size_t words = 0;
  double smallest_pt = 1e9;
  for (std::size_t at = html.find("<word "); at != std::string::npos; at = html.find("<word ", at + 1)) {
    auto attr = [&](const char* name) {
      const std::size_t k = html.find(std::string(name) + "=\"", at);
      return std::stod(html.substr(k + std::string(name).size() + 2));
    };
    const double h = attr("yMax") - attr("yMin");
    smallest_pt = std::min(smallest_pt, h / 1.164);
    ++words;
  }
  ASSERT_GT(words, 200u);
  std::printf("%zu words, smallest %.2f pt\n", words, smallest_pt);
  EXPECT_GE(smallest_pt, 7.0 - 0.01);
  ASSERT_EQ(sh("pdffonts " + pdf.string() + " > " + (scratch / "fonts.txt").string()), 0);
  EXPECT_NE(read_bytes(scratch / "fonts.txt").find("DejaVuSans"), std::string::npos);
}

// The raster text inside the figures (axis labels, legends) a reader sees at 7 pt or more: report.json gives each
// figure's smallest text (cap height in px, the renderer's); poppler gives where each image sits (page and ppi).
// Returns the figures' captions.
std::vector<std::string> expect_figure_text_at_seven_points(const fs::path& report_dir, const fs::path& scratch) {
  const fs::path pdf = report_dir / "report.pdf";
  const json j = json::parse(read_bytes(report_dir / "report.json"));
  std::vector<int> caps;
  std::vector<bool> landscape;
  std::vector<std::string> captions;
  for (const auto& s : j.at("sections"))
    for (const auto& b : s.at("blocks"))
      if (b.contains("figure")) {
        caps.push_back(b["figure"]["pdf"]["text_cap_px"].get<int>());
        landscape.push_back(b["figure"]["pdf"]["landscape"].get<bool>());
        captions.push_back(b["figure"]["caption"].get<std::string>());
      }
  fs::create_directories(scratch);
  const auto images = test_util::pdf_images(pdf, scratch);
  const auto land = test_util::pdf_landscape_pages(pdf, scratch);
  EXPECT_GE(caps.size(), 8u);
  EXPECT_EQ(images.size(), caps.size());
  double smallest = 1e9;
  for (std::size_t k = 0; k < std::min(images.size(), caps.size()); ++k) {
    EXPECT_GT(caps[k], 0) << "figure " << k + 1 << " states no text size";
    const double pt = test_util::text_pt(caps[k], images[k].ppi);
    smallest = std::min(smallest, pt);
    EXPECT_GE(pt, test_util::seven_pt_within_rounding(images[k].ppi)) << "figure " << k + 1;
    EXPECT_EQ(bool(land.at(images[k].page)), landscape[k]) << "figure " << k + 1;
  }
  EXPECT_EQ(j.at("pdf_figures_below_min_text").get<int>(), 0);
  std::printf("%zu figures, smallest text inside them %.2f pt\n", images.size(), smallest);
  return captions;
}

TEST(ReportCli, EveryPdfWordIsAtLeastSevenPoints) {
  expect_every_word_at_seven_points(fixture() / "report/report.pdf", fixture());
}

// ---- The command line's own messages (issue 14): one error format, the nearest valid name, -q, progress, --json.

namespace {

/// The names of a help text's "Subcommands:" section (CLI11: two spaces, the name, then its description).
std::vector<std::string> subcommands_in_help(const std::string& help) {
  std::vector<std::string> names;
  const std::size_t at = help.find("Subcommands:\n");
  if (at == std::string::npos) return names;
  std::istringstream in(help.substr(at + 13));
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("  ", 0) != 0 || line.size() < 3 || line[2] == ' ') continue;  // a wrapped description line
    names.push_back(line.substr(2, line.find(' ', 2) - 2));
  }
  return names;
}

/// The comma-separated names after "valid: " in an error message.
std::vector<std::string> valid_list(const std::string& message) {
  std::vector<std::string> names;
  const std::size_t at = message.find("valid: ");
  if (at == std::string::npos) return names;
  std::istringstream in(message.substr(at + 7, message.find('\n', at) - at - 7));
  for (std::string n; std::getline(in, n, ',');) names.push_back(n.substr(n.find_first_not_of(' ')));
  return names;
}

/// This file's own outputs: not in the shared fixture folder, whose tests look for staging folders there.
const fs::path& own() { return test_util::suite_dir("report_cli"); }

test_util::CmdResult cli(const std::string& args, const std::string& log_name) {
  return test_util::run_logged(kExe + " " + args, own() / (log_name + ".log"));
}

}  // namespace

TEST(CliMessages, AMistypedCommandOrKindNamesTheNearestAndEveryValidOneTheHelpLists) {
  const auto help = cli("--help", "cli_help");
  ASSERT_EQ(help.code, 0);
  const std::vector<std::string> commands = subcommands_in_help(help.out);
  ASSERT_GE(commands.size(), 10u) << help.out;
  const auto typo = cli("bild", "cli_bild");
  EXPECT_EQ(typo.code, 2);
  EXPECT_EQ(typo.out.rfind("radiomap: error: unknown command 'bild'; did you mean 'build'?", 0), 0u) << typo.out;
  EXPECT_EQ(valid_list(typo.out), commands) << typo.out;

  const auto render_help = cli("render --help", "cli_render_help");
  ASSERT_EQ(render_help.code, 0);
  const std::vector<std::string> kinds = subcommands_in_help(render_help.out);
  ASSERT_GE(kinds.size(), 5u) << render_help.out;
  const auto kind = cli("render heatmapp " + (fixture() / "map.store").string(), "cli_kind");
  EXPECT_EQ(kind.code, 2);
  EXPECT_EQ(kind.out.rfind("radiomap: error: unknown render kind 'heatmapp'; did you mean 'heatmap'?", 0), 0u)
      << kind.out;
  EXPECT_EQ(valid_list(kind.out), kinds) << kind.out;
}

TEST(CliMessages, EveryUsageErrorAndEveryBadInputHasTheOneErrorFormat) {
  const std::string store = (fixture() / "map.store").string();
  const std::vector<std::pair<std::string, int>> cases = {
      {"build --nonsense", 2},
      {"verify", 2},
      {"render heatmap " + store + " --px-per-m abc --out " + (own() / "cli_x.png").string(), 2},
      {"verify " + (fixture() / "no_such.store").string(), 3},
      {"render heatmap " + store + " --ap no-such-ap --out " + (own() / "cli_ap.png").string(), 2},
  };
  int n = 0;
  for (const auto& [args, code] : cases) {
    const auto r = cli(args, "cli_err_" + std::to_string(n++));
    EXPECT_EQ(r.code, code) << args << "\n" << r.out;
    EXPECT_EQ(r.out.rfind("radiomap: error: ", 0), 0u) << args << "\n" << r.out;
  }
  EXPECT_FALSE(fs::exists(own() / "cli_ap.png"));
  // --ap with a name no fingerprint hears lists those that are heard (every AP of the site file, by MAC).
  const std::string ap = read_bytes(own() / "cli_err_4.log");
  const json site = json::parse(read_bytes(kSrc + "small_site.json"));
  for (const auto& a : site.at("access_points"))
    EXPECT_NE(ap.find(a.at("mac").get<std::string>()), std::string::npos) << ap;
}

TEST(CliMessages, QuietLeavesNothingOnStderrButErrors) {
  const std::string store = (fixture() / "map.store").string();
  const std::vector<std::string> commands = {
      "-q verify " + store, "-q info " + store,
      "-q render heatmap " + store + " --out " + (own() / "cli_quiet.png").string(),
      "-q render view3d " + store + " --out " + (own() / "cli_quiet3d.png").string()};
  int n = 0;
  for (const auto& c : commands) {
    const fs::path err = fixture() / ("cli_quiet_" + std::to_string(n++) + ".stderr");
    ASSERT_EQ(sh(kExe + " " + c + " > /dev/null 2> " + err.string()), 0) << c;
    EXPECT_EQ(read_bytes(err), "") << c;
  }
  const fs::path err = own() / "cli_quiet_error.stderr";
  EXPECT_EQ(sh(kExe + " -q verify " + (fixture() / "no_such.store").string() + " 2> " + err.string()), 3);
  EXPECT_EQ(read_bytes(err).rfind("radiomap: error: ", 0), 0u) << read_bytes(err);
}

// On a terminal (util-linux `script` gives the command a pseudo-terminal) a stage's progress rewrites one line
// (carriage return + erase to the end of the line) and ends it once; into a file every update is a plain line.
TEST(CliMessages, ProgressRewritesOneLineOnATerminalAndPrintsPlainLinesOtherwise) {
  const std::string store = (fixture() / "map.store").string();
  const fs::path tty = own() / "cli_tty.out", plain = own() / "cli_plain.err";
  ASSERT_EQ(sh("script -qec '" + kExe + " verify " + store + "' /dev/null > " + tty.string()), 0);
  ASSERT_EQ(sh(kExe + " verify " + store + " > /dev/null 2> " + plain.string()), 0);
  const auto count = [](const std::string& s, const std::string& what) {
    std::size_t n = 0;
    for (std::size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
    return n;
  };
  const std::string t = read_bytes(tty), p = read_bytes(plain);
  // Plain: one line per update, no control characters.
  std::istringstream lines(p);
  std::size_t plain_updates = 0;
  for (std::string line; std::getline(lines, line);) plain_updates += line.rfind("[checksums] ", 0) == 0;
  EXPECT_GE(plain_updates, 2u) << p;
  EXPECT_EQ(count(p, "\r"), 0u);
  EXPECT_EQ(count(p, "\033["), 0u);
  // Terminal: the same stage updated several times on one line, which is ended once.
  std::size_t tty_lines_with_stage = 0;
  std::istringstream tl(t);
  for (std::string line; std::getline(tl, line);)
    tty_lines_with_stage += line.find("[checksums] ") != std::string::npos;
  EXPECT_GE(count(t, "\r[checksums] "), 2u) << t;
  EXPECT_EQ(tty_lines_with_stage, 1u) << t;
  EXPECT_GE(count(t, "\033[K"), 2u);
}

TEST(CliMessages, VerifyCheckAndReportPrintJsonThatAgreesWithWhatTheyWrote) {
  const fs::path& f = fixture();
  const std::string store = (f / "map.store").string();
  // verify --json: ok, and as many layers as the manifest has checksums (read here from the file).
  const auto v = cli("-q verify --json " + store, "cli_verify_json");
  ASSERT_EQ(v.code, 0) << v.out;
  const json vj = json::parse(v.out);
  const json manifest = json::parse(read_bytes(f / "map.store/manifest.json"));
  EXPECT_TRUE(vj.at("ok").get<bool>());
  EXPECT_TRUE(vj.at("broken_layer").is_null());
  // A layer is a file of the store with its SHA-256 in manifest.json's "layers".
  std::size_t layers = 0;
  for (const auto& l : manifest.at("layers")) layers += l.contains("sha256");
  ASSERT_GT(layers, 10u);
  EXPECT_EQ(vj.at("layers_checked").get<std::size_t>(), layers);
  // check --json prints check.json.
  const fs::path thr = own() / "cli_loose.json";
  std::ofstream(thr) << R"({"min_recall_at_1": {"fused": 0.01}})";
  const auto c = cli("-q check " + store + " --eval " + (f / "check/eval/eval.json").string() + " --thresholds " +
                         thr.string() + " --out " + (own() / "cli_check").string() + " --no-artifacts --json",
                     "cli_check_json");
  ASSERT_EQ(c.code, 0) << c.out;
  EXPECT_EQ(json::parse(c.out), json::parse(read_bytes(own() / "cli_check/check.json")));
  // report --json: the files it names exist, and its page count is poppler's reading of the PDF.
  const auto r = cli("-q report " + store + " --out " + (own() / "cli_report").string() + " --json", "cli_report_json");
  ASSERT_EQ(r.code, 0) << r.out;
  const json rj = json::parse(r.out);
  for (const char* k : {"html", "pdf", "json"}) EXPECT_TRUE(fs::is_regular_file(rj.at(k).get<std::string>())) << k;
  ASSERT_EQ(sh("pdfinfo " + rj.at("pdf").get<std::string>() + " > " + (own() / "cli_pdfinfo.txt").string()), 0);
  const std::string info = read_bytes(own() / "cli_pdfinfo.txt");
  const std::size_t at = info.find("Pages:");
  ASSERT_NE(at, std::string::npos) << info;
  EXPECT_EQ(rj.at("pdf_pages").get<int>(), std::stoi(info.substr(at + 6)));
}

// --requirements: a profile is checked and printed (the small site is covered at -75 dBm, so a -75 profile passes,
// and one asking -20 dBm everywhere fails); a bad profile is exit 3 naming the file and field, nothing written.
TEST(ReportCli, RequirementsProfilePassesOrFailsAndABadOneWritesNothing) {
  const fs::path& f = fixture();
  const std::string store = (f / "map.store").string();
  std::ofstream(own() / "req_ok.json") << R"({"name": "data", "min_rssi_dbm": -75, "min_area_share": 0.9})";
  std::ofstream(own() / "req_hard.json") << R"({"name": "hard", "min_rssi_dbm": -20})";
  std::ofstream(own() / "req_bad.json") << R"({"name": "bad", "min_rssi_dbm": -67, "min_aps": "two"})";
  ASSERT_EQ(sh(kExe + " -q report " + store + " --requirements " + (own() / "req_ok.json").string() + " --out " +
               (own() / "req_ok").string() + " > /dev/null"),
            0);
  ASSERT_EQ(sh("pdftotext " + (own() / "req_ok/report.pdf").string() + " " + (own() / "req_ok.txt").string()), 0);
  EXPECT_NE(read_bytes(own() / "req_ok.txt").find("Requirements: data (PASS)"), std::string::npos);
  ASSERT_EQ(sh(kExe + " -q report " + store + " --requirements " + (own() / "req_hard.json").string() + " --out " +
               (own() / "req_hard").string() + " > /dev/null"),
            0);
  ASSERT_EQ(sh("pdftotext " + (own() / "req_hard/report.pdf").string() + " " + (own() / "req_hard.txt").string()), 0);
  EXPECT_NE(read_bytes(own() / "req_hard.txt").find("Requirements: hard (FAIL)"), std::string::npos);
  const auto bad =
      test_util::run_logged(kExe + " -q report " + store + " --requirements " + (own() / "req_bad.json").string() +
                                " --out " + (own() / "req_bad").string(),
                            own() / "req_bad.log");
  EXPECT_EQ(bad.code, 3) << bad.out;
  EXPECT_NE(bad.out.find("req_bad.json: field 'min_aps'"), std::string::npos) << bad.out;
  EXPECT_FALSE(fs::exists(own() / "req_bad"));
}

// One page per AP: the report's ap_pages section has a figure for every AP of the store's aps.csv (read here), most
// heard first, whose caption gives that AP's MAC, channel, times heard and estimated position from the layer.
TEST(ReportCli, EveryApGetsItsOwnPageWithItsPositionFromTheApsLayer) {
  const fs::path& f = fixture();
  struct Ap {
    std::string mac;
    int channel, heard;
    double x, y;
    bool valid;
  };
  std::vector<Ap> aps;
  std::istringstream in(read_bytes(f / "map.store/aps.csv"));
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#' || line.rfind("mac,", 0) == 0) continue;
    std::vector<std::string> c;
    std::istringstream ls(line);
    for (std::string cell; std::getline(ls, cell, ',');) c.push_back(cell);
    aps.push_back({c[0], std::stoi(c[1]), std::stoi(c[2]), std::stod(c[5]), std::stod(c[6]), c[4] == "1"});
  }
  ASSERT_GE(aps.size(), 4u);
  const json report = json::parse(read_bytes(f / "report/report.json"));
  const json* pages = nullptr;
  for (const auto& s : report.at("sections"))
    if (s.at("id") == "ap_pages") pages = &s;
  ASSERT_NE(pages, nullptr);
  std::vector<std::string> captions;
  for (const auto& b : pages->at("blocks"))
    if (b.contains("figure")) captions.push_back(b.at("figure").at("caption"));
  ASSERT_EQ(captions.size(), aps.size());
  int last_heard = 1 << 30;
  for (const auto& cap : captions) {
    const auto it =
        std::find_if(aps.begin(), aps.end(), [&](const Ap& a) { return cap.find(a.mac) != std::string::npos; });
    ASSERT_NE(it, aps.end()) << cap;
    EXPECT_NE(cap.find("channel " + std::to_string(it->channel) + ":"), std::string::npos) << cap;
    EXPECT_NE(cap.find("heard in " + std::to_string(it->heard) + " fingerprints"), std::string::npos) << cap;
    if (it->valid) {
      const auto one = [](double v) {  // one decimal, and no "-0.0" (the report prints none)
        char b[32];
        std::snprintf(b, sizeof b, "%.1f", v);
        return std::string(b) == "-0.0" ? std::string("0.0") : std::string(b);
      };
      const std::string want = "x " + one(it->x) + ", y " + one(it->y);
      EXPECT_NE(cap.find(want), std::string::npos) << cap << " (expected " << want << ")";
    }
    EXPECT_LE(it->heard, last_heard) << "most heard first";
    last_heard = it->heard;
  }
}

TEST(ReportCli, FiguresKeepTheirTextAtSevenPoints) {
  expect_figure_text_at_seven_points(fixture() / "report", own() / "figure_text");
}

// The mine example (510 x 200 m of drifts): too large for one page at a readable map scale, so the whole map goes on
// a landscape page and the main maps get details; every word and every figure's text stays >= 7 pt.
TEST(ReportCli, TheMineReportKeepsEveryWordAndEveryFigureTextAtSevenPoints) {
  const fs::path dir = own() / "mine";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string d = dir.string();
  for (const auto& [args, log] : std::vector<std::pair<std::string, std::string>>{
           {"simulate " + std::string(RADIOMAP_SOURCE_DIR) + "/examples/sites/mine.json --out " + d +
                "/survey --runs run0 --lidar-stride 20 --threads 2",
            "mine_simulate"},
           {"build --trajectory " + d + "/survey/run0/trajectory_estimate.tum --scans " + d +
                "/survey/run0/lidar --wifi " + d + "/survey/run0/wifi.log --out " + d + "/map.store",
            "mine_build"},
           {"report " + d + "/map.store --out " + d + "/report", "mine_report"}}) {
    const auto r = cli(args, log);
    ASSERT_EQ(r.code, 0) << r.out;
  }
  expect_every_word_at_seven_points(dir / "report/report.pdf", dir);
  const auto captions = expect_figure_text_at_seven_points(dir / "report", dir / "figure_text");
  std::size_t details = 0;
  for (const auto& c : captions) details += c.find(" Detail ") != std::string::npos;
  EXPECT_GE(details, 4u);  // the strongest-RSSI map and the gaps map, in details
  fs::remove_all(dir / "survey");
}
