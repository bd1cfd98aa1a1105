// The threshold logic of `radiomap check` on hand-written eval.json documents: known values -> known pass/fail.
// The JUnit XML is validated against tests/report/junit.xsd with lxml and read back by Python's xml parser.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "common/test_util.hpp"
#include "radiomap/check/check.hpp"
#include "radiomap/check/output_dir.hpp"
#include "radiomap/check/thresholds.hpp"
#include "radiomap/error.hpp"
#include "radiomap/eval/eval_json.hpp"

using namespace radiomap;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

struct Q {
  bool correct;
  double error_m;
  double time_ms;
  double reg_err_m;
};

/// A hand-written eval.json: 4 queries, 3 of them correct (fused recall 3/4 = 0.75 by construction).
json make_eval(const std::vector<Q>& qs = {
                   {true, 1.0, 10, 0.1}, {true, 2.5, 40, 0.2}, {false, 30.0, 20, 4.0}, {true, 0.5, 30, 0.3}}) {
  json modes;
  modes["lidar"] = {{"recall_at", json::array({0.5, 0.75})}, {"top1_recall", 0.5}, {"mean_error_m", 12.0}};
  modes["wifi"] = {{"recall_at", json::array({0.25, 0.5})}, {"mean_error_m", 6.0}};  // no top1_recall: recall_at[0]
  modes["fused"] = {{"recall_at", json::array({0.75, 1.0})}, {"top1_recall", 0.75}, {"mean_error_m", 8.5}};
  json queries = json::array();
  for (std::size_t i = 0; i < qs.size(); ++i) {
    queries.push_back(
        {{"index", i},
         {"stamp", 100.0 + i},
         {"scan_file", "lidar/" + std::to_string(i) + ".pcd"},
         {"fused", {{"error_m", qs[i].error_m}, {"correct", qs[i].correct}, {"branch", "intersection"}}},
         {"registration", {{"converged", true}, {"translation_error_m", qs[i].reg_err_m}, {"yaw_error_deg", 0.5}}},
         {"time_ms", qs[i].time_ms}});
  }
  return {{"store", "corridors.store"},
          {"queries_dir", "survey/run1"},
          {"num_queries", qs.size()},
          {"config", {{"correct_radius_m", 3.0}}},
          {"modes", modes},
          {"registration",
           {{"translation_error_m", {{"mean", 1.15}, {"median", 0.25}, {"max", 4.0}}},
            {"yaw_error_deg", {{"mean", 0.5}, {"median", 0.5}, {"max", 0.5}}},
            {"converged_fraction", 1.0}}},
          {"timing_ms", {{"median", 25.0}, {"max", 40.0}}},
          {"queries", queries}};
}

check::CheckResult run(const json& eval, const std::string& thresholds_json) {
  return check::run_check(eval, check::parse_thresholds(thresholds_json, "thr.json"), check::CheckConfig{},
                          "eval.json");
}

const check::ThresholdOutcome& find(const check::CheckResult& r, const std::string& name) {
  for (const auto& t : r.thresholds)
    if (t.name == name) return t;
  throw std::runtime_error("no threshold " + name);
}

int validate_junit(const fs::path& xml, std::size_t tests, std::size_t failures, const std::string& names = "") {
  const std::string cmd = std::string(RADIOMAP_PYTHON3) + " " + RADIOMAP_SOURCE_DIR +
                          "/tests/report/validate_junit.py " + RADIOMAP_SOURCE_DIR + "/tests/report/junit.xsd " +
                          xml.string() + " " + std::to_string(tests) + " " + std::to_string(failures) + " " + names;
  return std::system(cmd.c_str());
}

}  // namespace

TEST(CheckThresholds, RecallJustAboveFailsJustBelowPasses) {
  const auto above = run(make_eval(), R"({"min_recall_at_1": {"fused": 0.7501}})");
  EXPECT_FALSE(above.passed);
  ASSERT_EQ(above.thresholds.size(), 1u);
  EXPECT_EQ(above.thresholds_failed, 1u);
  EXPECT_DOUBLE_EQ(above.thresholds[0].measured, 0.75);
  ASSERT_EQ(check::failure_lines(above).size(), 1u);
  EXPECT_NE(check::failure_lines(above)[0].find("min_recall_at_1.fused"), std::string::npos);
  EXPECT_NE(check::failure_lines(above)[0].find("0.75 < required 0.7501"), std::string::npos)
      << check::failure_lines(above)[0];

  const auto below = run(make_eval(), R"({"min_recall_at_1": {"fused": 0.7499}})");
  EXPECT_TRUE(below.passed);
  EXPECT_TRUE(check::failure_lines(below).empty());
  // Equal to the limit holds (a minimum is inclusive).
  EXPECT_TRUE(run(make_eval(), R"({"min_recall_at_1": {"fused": 0.75}})").passed);
}

TEST(CheckThresholds, WifiRecallFallsBackToRecallAtOne) {
  EXPECT_DOUBLE_EQ(run(make_eval(), R"({"min_recall_at_1": {"wifi": 0.1}})").thresholds[0].measured, 0.25);
}

TEST(CheckThresholds, MaxErrorJustBelowFailsJustAboveHolds) {
  EXPECT_FALSE(run(make_eval(), R"({"max_mean_error_m": {"fused": 8.49}})").passed);
  EXPECT_TRUE(run(make_eval(), R"({"max_mean_error_m": {"fused": 8.51}})").passed);
  // Over the correctly placed queries 0, 1, 3: (0.1 + 0.2 + 0.3) / 3 = 0.2 (query 2's 4 m is a wrong place).
  EXPECT_NEAR(run(make_eval(), R"({"max_registration_error_m": 1})").thresholds[0].measured, 0.2, 1e-12);
  EXPECT_FALSE(run(make_eval(), R"({"max_registration_error_m": 0.199})").passed);
  EXPECT_TRUE(run(make_eval(), R"({"max_registration_error_m": 0.201})").passed);
  EXPECT_FALSE(run(make_eval(), R"({"max_registration_yaw_deg": 0.49})").passed);
  EXPECT_TRUE(run(make_eval(), R"({"max_registration_yaw_deg": 0.51, "min_converged_fraction": 1.0})").passed);
}

TEST(CheckThresholds, QueryTimesComeFromTheQueries) {
  // Times 10, 40, 20, 30: max 40, median (20 + 30) / 2 = 25.
  const auto r = run(make_eval(), R"({"max_query_time_ms": 39.9, "max_median_query_time_ms": 25.1})");
  EXPECT_DOUBLE_EQ(find(r, "max_query_time_ms").measured, 40.0);
  EXPECT_FALSE(find(r, "max_query_time_ms").passed);
  EXPECT_DOUBLE_EQ(find(r, "max_median_query_time_ms").measured, 25.0);
  EXPECT_TRUE(find(r, "max_median_query_time_ms").passed);
  EXPECT_FALSE(r.passed);
  // Query 1 (40 ms) fails on time, query 2 fails on place.
  EXPECT_FALSE(r.queries[1].passed);
  EXPECT_NE(r.queries[1].reasons.at(0).find("40 ms > allowed 39.9 ms"), std::string::npos);
}

TEST(CheckThresholds, FixedOrderAndEveryThreshold) {
  const auto r = run(make_eval(), R"({"max_query_time_ms": 100, "max_mean_error_m": {"fused": 9, "lidar": 20},
      "min_recall_at_1": {"fused": 0.5, "wifi": 0.2, "lidar": 0.4}, "max_registration_error_m": 2,
      "max_registration_yaw_deg": 1, "min_converged_fraction": 0.5, "max_median_query_time_ms": 50,
      "description": "demo"})");
  std::vector<std::string> names;
  for (const auto& t : r.thresholds) names.push_back(t.name);
  const std::vector<std::string> want = {
      "min_recall_at_1.lidar",  "min_recall_at_1.wifi",     "min_recall_at_1.fused",    "max_mean_error_m.lidar",
      "max_mean_error_m.fused", "max_registration_error_m", "max_registration_yaw_deg", "min_converged_fraction",
      "max_query_time_ms",      "max_median_query_time_ms"};
  EXPECT_EQ(names, want);
  EXPECT_TRUE(r.passed);
}

TEST(CheckThresholds, RegistrationWithoutCorrectQueriesIsNotMeasured) {
  const auto r = run(make_eval({{false, 9.0, 10, 0.1}, {false, 8.0, 10, 0.1}}), R"({"max_registration_error_m": 5})");
  EXPECT_FALSE(r.passed);
  EXPECT_NE(r.thresholds[0].message.find("not measured"), std::string::npos);
}

TEST(CheckThresholds, QueriesFailIndividuallyWithoutFailingTheCheck) {
  const auto r = run(make_eval(), R"({"min_recall_at_1": {"fused": 0.5}, "max_registration_error_m": 2})");
  EXPECT_TRUE(r.passed);
  ASSERT_EQ(r.queries.size(), 4u);
  EXPECT_EQ(r.queries_failed, 1u);
  EXPECT_FALSE(r.queries[2].passed);
  // Wrong place and a registration error of 4 m > 2 m: two reasons.
  ASSERT_EQ(r.queries[2].reasons.size(), 2u);
  EXPECT_NE(r.queries[2].reasons[0].find("30 m from the ground truth (> 3 m)"), std::string::npos);
  EXPECT_NE(r.queries[2].reasons[1].find("registration error 4 m > allowed 2 m"), std::string::npos);
}

TEST(CheckThresholds, ArtifactsAreFailingThenWorstPassing) {
  check::CheckConfig cfg;
  cfg.worst_passing_artifacts = 2;
  const auto r = check::run_check(make_eval(), check::parse_thresholds("{}", "t"), cfg, "e");
  // Failing: query 2. Passing errors: q0 1.0, q1 2.5, q3 0.5 -> worst two are q1, q0.
  EXPECT_EQ(r.artifact_queries, (std::vector<std::size_t>{2, 1, 0}));
  cfg.worst_passing_artifacts = 0;
  EXPECT_EQ(check::run_check(make_eval(), check::parse_thresholds("{}", "t"), cfg, "e").artifact_queries,
            (std::vector<std::size_t>{2}));
}

TEST(CheckThresholds, NullStatisticFailsAsNotMeasured) {
  json e = make_eval();
  e["registration"]["converged_fraction"] = nullptr;
  const auto r = run(e, R"({"min_converged_fraction": 0.1})");
  EXPECT_FALSE(r.passed);
  EXPECT_NE(r.thresholds[0].message.find("not measured"), std::string::npos);
}

TEST(CheckThresholds, BadThresholdFilesNameTheKey) {
  EXPECT_NE(test_util::input_error_of([] {
              check::parse_thresholds(R"({"min_recal_at_1": {}})", "thr.json");
            }).find("thr.json: field 'min_recal_at_1': unknown key"),
            std::string::npos);
  EXPECT_NE(test_util::input_error_of([] {
              check::parse_thresholds(R"({"min_recall_at_1": {"fusion": 0.5}})", "thr.json");
            }).find("field 'min_recall_at_1.fusion': unknown mode"),
            std::string::npos);
  EXPECT_NE(test_util::input_error_of([] {
              check::parse_thresholds(R"({"min_recall_at_1": {"fused": 1.5}})", "thr.json");
            }).find("'min_recall_at_1.fused': out of range"),
            std::string::npos);
  EXPECT_NE(test_util::input_error_of([] {
              check::parse_thresholds(R"({"max_query_time_ms": "fast"})", "thr.json");
            }).find("'max_query_time_ms': expected a number"),
            std::string::npos);
  EXPECT_NE(test_util::input_error_of([] {
              check::parse_thresholds("[1, 2]", "thr.json");
            }).find("thr.json: expected a JSON object"),
            std::string::npos);
  EXPECT_NE(
      test_util::input_error_of([] { check::parse_thresholds("{", "thr.json"); }).find("thr.json: not valid JSON"),
      std::string::npos);
  EXPECT_NE(
      test_util::input_error_of([] { check::load_thresholds("/nonexistent/thr.json"); }).find("/nonexistent/thr.json"),
      std::string::npos);
}

TEST(CheckThresholds, BadEvalDocumentsNameTheField) {
  json e = make_eval();
  e["queries"][1].erase("time_ms");
  EXPECT_NE(test_util::input_error_of([&] { run(e, "{}"); }).find("eval.json: field 'queries[1].time_ms': missing"),
            std::string::npos);
  e = make_eval();
  e["modes"].erase("wifi");
  EXPECT_NE(test_util::input_error_of([&] {
              run(e, R"({"min_recall_at_1": {"wifi": 0.5}})");
            }).find("field 'modes.wifi': missing"),
            std::string::npos);
  e = make_eval();
  e["modes"]["fused"]["mean_error_m"] = "far";
  EXPECT_NE(test_util::input_error_of([&] {
              run(e, R"({"max_mean_error_m": {"fused": 5}})");
            }).find("field 'modes.fused.mean_error_m': expected a number"),
            std::string::npos);
  EXPECT_NE(test_util::input_error_of([] {
              check::run_check_text("{\"queries\": ", check::Thresholds{}, check::CheckConfig{}, "x/eval.json");
            }).find("x/eval.json: not valid JSON"),
            std::string::npos);
}

// The check reads what the one writer writes, including a query the engine could not answer (no candidate, no
// pose: null position and error, no registration error), which fails as a query without making the document bad.
TEST(CheckThresholds, ReadsTheWritersDocumentOfAQueryWithoutAPose) {
  eval::EvalResult r;
  r.store = "s.store";
  eval::EvalQuery q;
  q.index = 7;
  q.scan_file = "lidar/7.pcd";
  r.queries.push_back(q);
  eval::summarize(r);
  const auto res = check::run_check_text(eval::eval_to_json(r),
                                         check::parse_thresholds(R"({"max_registration_error_m": 1})", "thr.json"),
                                         check::CheckConfig{}, "eval.json");
  ASSERT_EQ(res.queries.size(), 1u);
  EXPECT_EQ(res.queries[0].index, 7u);
  EXPECT_FALSE(res.queries[0].correct);
  EXPECT_TRUE(std::isnan(res.queries[0].error_m));
  EXPECT_TRUE(std::isnan(res.queries[0].registration_error_m));
  EXPECT_EQ(res.queries_failed, 1u);
  EXPECT_FALSE(res.passed);  // the mean over correctly placed queries is not measured
}

TEST(CheckJUnit, ValidatesAndCountsAsAConsumerReadsThem) {
  const auto r = run(make_eval(), R"({"min_recall_at_1": {"fused": 0.8, "lidar": 0.4}, "max_query_time_ms": 100})");
  ASSERT_EQ(r.thresholds.size(), 3u);
  // 3 thresholds + 4 queries; the one failure is min_recall_at_1.fused (gating); query 2 (wrong place) is
  // informational: skipped with its reason, not a failure.
  const fs::path d = test_util::fresh_dir("check", "junit");
  test_util::write_text(d / "junit.xml", check::to_junit_xml(r));
  EXPECT_EQ(validate_junit(d / "junit.xml", 7, 1, "--skipped=1 min_recall_at_1.fused 'skip:query_0002 lidar/2.pcd'"),
            0);
  EXPECT_EQ(check::exit_status(r), 1);
  // The validator can fail: wrong expected counts, and a document the schema rejects.
  EXPECT_NE(validate_junit(d / "junit.xml", 7, 2), 0);
  EXPECT_NE(validate_junit(d / "junit.xml", 7, 1, "--skipped=0"), 0);
  test_util::write_text(d / "broken.xml",
                        "<testsuites><testsuite name=\"x\" tests=\"-1\" failures=\"0\" errors=\"0\"/></testsuites>");
  EXPECT_NE(validate_junit(d / "broken.xml", 0, 0), 0);
  fs::remove_all(d);
}

// The rule of docs/check.md: junit.xml, check.json and the exit status always agree; only thresholds gate.
TEST(CheckAgreement, AFailedRegistrationThresholdFailsAllThree) {
  // Mean registration error over the 3 correct queries: (0.1 + 0.2 + 0.3) / 3 = 0.2 m > 0.15 m allowed.
  const auto r = run(make_eval(), R"({"max_registration_error_m": 0.15})");
  EXPECT_EQ(check::exit_status(r), 1);
  const json s = json::parse(check::to_summary_json(r));
  EXPECT_FALSE(s["passed"].get<bool>());
  EXPECT_EQ(s["exit_status"].get<int>(), 1);
  EXPECT_EQ(s["junit"]["failures"].get<int>(), 1);
  EXPECT_NE(s["failures"][0].get<std::string>().find("measured 0.2 m > allowed 0.15 m"), std::string::npos)
      << s["failures"];
  const fs::path d = test_util::fresh_dir("check", "agree_fail");
  test_util::write_text(d / "junit.xml", check::to_junit_xml(r));
  // Gating: the threshold's case is the one failure; queries 1 (0.2 m), 2 (wrong, 4 m) and 3 (0.3 m) exceed
  // 0.15 m on their own and are skipped (informational).
  EXPECT_EQ(validate_junit(d / "junit.xml", 5, 1, "--skipped=3 max_registration_error_m 'skip:query_0002 lidar/2.pcd'"),
            0);
  fs::remove_all(d);
}

TEST(CheckAgreement, OnlyInformationalFailuresExitZeroWithNoJUnitFailure) {
  // 0.25 m holds for the mean (0.2 m) while query 3 (0.3 m) and query 2 (wrong place, 4 m) fail their own case.
  const auto r = run(make_eval(), R"({"max_registration_error_m": 0.25, "min_recall_at_1": {"fused": 0.5}})");
  EXPECT_EQ(r.queries_failed, 2u);
  EXPECT_EQ(check::exit_status(r), 0);
  const json s = json::parse(check::to_summary_json(r));
  EXPECT_TRUE(s["passed"].get<bool>());
  EXPECT_EQ(s["exit_status"].get<int>(), 0);
  EXPECT_EQ(s["junit"]["failures"].get<int>(), 0);
  const fs::path d = test_util::fresh_dir("check", "agree_info");
  const std::string xml = check::to_junit_xml(r);
  test_util::write_text(d / "junit.xml", xml);
  EXPECT_EQ(validate_junit(d / "junit.xml", 6, 0, "--skipped=2 'skip:query_0003 lidar/3.pcd'"), 0);
  EXPECT_EQ(xml.find("<failure"), std::string::npos);
  EXPECT_NE(xml.find("registration error 0.3 m &gt; allowed 0.25 m"), std::string::npos) << xml;
  fs::remove_all(d);
}

TEST(CheckJUnit, EscapesMarkupInNames) {
  json e = make_eval();
  e["queries"][0]["scan_file"] = "weird <&> \"name\".pcd";
  e["store"] = "a&b";
  const fs::path d = test_util::fresh_dir("check", "escape");
  test_util::write_text(d / "junit.xml", check::to_junit_xml(run(e, "{}")));
  EXPECT_EQ(validate_junit(d / "junit.xml", 4, 0, "--skipped=1"), 0);
  fs::remove_all(d);
}

TEST(CheckSummary, JsonCarriesFailuresAndIsDeterministicOutsideTiming) {
  const auto r = run(make_eval(), R"({"min_recall_at_1": {"fused": 0.9}})");
  const json s = json::parse(check::to_summary_json(r));
  EXPECT_FALSE(s["passed"].get<bool>());
  EXPECT_EQ(s["thresholds_failed"].get<int>(), 1);
  EXPECT_EQ(s["queries_failed"].get<int>(), 1);
  ASSERT_EQ(s["failures"].size(), 1u);
  EXPECT_NE(s["failures"][0].get<std::string>().find("min_recall_at_1.fused"), std::string::npos);
  EXPECT_EQ(s["timing"]["query_ms"], json::array({10.0, 40.0, 20.0, 30.0}));
  EXPECT_EQ(check::to_summary_json(r),
            check::to_summary_json(run(make_eval(), R"({"min_recall_at_1": {"fused": 0.9}})")));
}

TEST(CheckOutput, StagedDirPublishesAllOrNothing) {
  const fs::path d = test_util::fresh_dir("check", "staged");
  const std::string out = (d / "out").string();
  {
    check::StagedDir s(out);
    test_util::write_text(fs::path(s.path()) / "a.txt", "first");
    // Not committed: nothing published, staging removed.
  }
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(fs::is_empty(d));
  {
    check::StagedDir s(out);
    test_util::write_text(fs::path(s.path()) / "a.txt", "first");
    s.commit();
  }
  EXPECT_TRUE(fs::exists(fs::path(out) / "a.txt"));
  {
    check::StagedDir s(out + "/");
    test_util::write_text(fs::path(s.path()) / "b.txt", "second");
    s.commit();
  }
  EXPECT_FALSE(fs::exists(fs::path(out) / "a.txt"));  // replaced whole
  EXPECT_TRUE(fs::exists(fs::path(out) / "b.txt"));
  check::write_file_atomic((d / "f.txt").string(), "bytes");
  std::ifstream in(d / "f.txt");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "bytes");
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(d)) ++entries;
  EXPECT_EQ(entries, 2u);  // out/ and f.txt, no leftovers
  fs::remove_all(d);
}
