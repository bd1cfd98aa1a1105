#pragma once
/// @file check.hpp
/// The threshold logic of `radiomap check`, on the parsed eval.json document the engine writes
/// (eval::eval_to_json; layout in docs/check.md), read by the one eval.json reader (eval/eval_json.hpp). Plain data in,
/// plain data out: no drawing, no command line.
///
/// Thread safety: every function is pure (no shared state) and may be called from several threads.
#include <cstddef>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "radiomap/check/thresholds.hpp"
#include "radiomap/eval/eval_json.hpp"

namespace radiomap::check {

/// One threshold and what the evaluation measured for it.
struct ThresholdOutcome {
  std::string name;        ///< e.g. "min_recall_at_1.fused", "max_query_time_ms"
  std::string quantity;    ///< human text: "top-1 recall of fused", ...
  std::string unit;        ///< "", "m", "deg", "ms"
  bool is_minimum = true;  ///< true: passes when measured >= limit; false: passes when measured <= limit
  double limit = 0.0;
  double measured = 0.0;
  bool passed = false;
  std::string message;  ///< one line: "min_recall_at_1.fused: measured 0.8571 < required 0.9000"
};

/// One query of the evaluation as a test case.
struct QueryOutcome {
  std::size_t index = 0;  ///< the query's "index" in eval.json
  double stamp = 0.0;     ///< [s]
  std::string scan_file;
  bool correct = false;  ///< the fused top-1 is within the correct radius
  double error_m = 0.0;  ///< [m] fused top-1 error
  double time_ms = 0.0;  ///< [ms] (timing: not deterministic)
  bool has_registration = false;
  double registration_error_m = 0.0;  ///< [m] translation error of the registered pose
  double registration_yaw_deg = 0.0;  ///< [deg]
  bool passed = false;
  std::vector<std::string> reasons;  ///< why it failed (empty when passed), one line each
};

struct CheckConfig {
  int worst_passing_artifacts = 3;  ///< how many of the worst passing queries (largest fused error) get an overlay
};

struct CheckResult {
  std::vector<ThresholdOutcome> thresholds;  ///< in the fixed order of docs/check.md
  std::vector<QueryOutcome> queries;         ///< in eval.json order
  std::size_t thresholds_failed = 0;
  std::size_t queries_failed = 0;
  bool passed = true;  ///< every threshold holds (queries alone do not fail the check)
  /// Indices into `queries` that get an overlay artifact: every failing query, then the worst passing ones
  /// (largest fused error first, ties by index), in that order.
  std::vector<std::size_t> artifact_queries;
  std::string store;        ///< from eval.json
  std::string queries_dir;  ///< from eval.json
};

/// Applies `thr` to an eval.json document (read by eval::read_eval_json). `source` names the document in errors.
/// Throws InputError naming the missing or malformed field ("eval.json: field 'modes.fused.top1_recall':
/// missing"), including a threshold on a mode the document does not have.
CheckResult run_check(const eval::EvalDocument& eval, const Thresholds& thr, const CheckConfig& cfg,
                      const std::string& source);
/// The same on the parsed JSON.
CheckResult run_check(const nlohmann::json& eval, const Thresholds& thr, const CheckConfig& cfg,
                      const std::string& source);
/// The same on the JSON text (parse errors are InputErrors naming `source`).
CheckResult run_check_text(const std::string& eval_json_text, const Thresholds& thr, const CheckConfig& cfg,
                           const std::string& source);

/// JUnit XML (the Ant/Jenkins layout, validated by tests/report/junit.xsd): <testsuites> with two <testsuite>s,
/// "radiomap.thresholds" (one <testcase> per threshold; gating) and "radiomap.queries" (one per query;
/// informational). The rule that keeps junit.xml, check.json and the exit status in agreement:
/// - a failed threshold is a <failure> (message = the one-line reason); nothing else is ever a <failure>, so
///   failures="N" == thresholds_failed, check.json "passed" == (N == 0) and exit_status() == (N ? 1 : 0);
/// - a query that fails its own test (wrong place, registration beyond the registration limits, not converged,
///   slower than max_query_time_ms) is <skipped type="informational"> with its reasons; every query case has a
///   <system-out> line with its measured values (a passing threshold's case has its message there too).
/// Query times are the only non-deterministic values (the time= attributes).
std::string to_junit_xml(const CheckResult& r);
/// The exit status `radiomap check` returns for a result: 0 when every threshold holds, 1 otherwise.
int exit_status(const CheckResult& r);
/// The reasons of a failing query joined by "; " (empty when it passed).
std::string query_reason_line(const QueryOutcome& q);
/// The check summary (check.json): {"passed", "thresholds":[...], "queries_failed", "failures":[lines], ...}.
std::string to_summary_json(const CheckResult& r);
/// The one-line reasons of every failed threshold, in order.
std::vector<std::string> failure_lines(const CheckResult& r);

}  // namespace radiomap::check
