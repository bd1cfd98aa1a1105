#include "radiomap/check/check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>

#include "radiomap/error.hpp"
#include "radiomap/eval/eval_json.hpp"
#include "radiomap/io/text.hpp"
#include "radiomap/statistics.hpp"

namespace radiomap::check {
namespace {

using nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string fmt(double v) {
  if (std::isnan(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

ThresholdOutcome judge(std::string name, std::string quantity, std::string unit, bool is_min, double limit,
                       double measured) {
  ThresholdOutcome o;
  o.name = std::move(name);
  o.quantity = std::move(quantity);
  o.unit = std::move(unit);
  o.is_minimum = is_min;
  o.limit = limit;
  o.measured = measured;
  const std::string u = o.unit.empty() ? "" : " " + o.unit;
  if (std::isnan(measured)) {
    o.passed = false;
    o.message = o.name + ": " + o.quantity + " was not measured (null in the evaluation); required " +
                (is_min ? ">= " : "<= ") + fmt(limit) + u;
    return o;
  }
  o.passed = is_min ? measured >= limit : measured <= limit;
  o.message = o.name + ": " + o.quantity + " measured " + fmt(measured) + u +
              (o.passed ? (is_min ? " >= required " : " <= allowed ") : (is_min ? " < required " : " > allowed ")) +
              fmt(limit) + u;
  return o;
}

}  // namespace

CheckResult run_check(const eval::EvalDocument& eval, const Thresholds& thr, const CheckConfig& cfg,
                      const std::string& source) {
  CheckResult r;
  r.store = eval.store.value_or("");
  r.queries_dir = eval.queries_dir.value_or("");
  const double correct_radius_m = eval.config && eval.config->correct_radius_m ? *eval.config->correct_radius_m : kNaN;
  auto need = [&](const auto& field, const std::string& path) -> const auto& {
    return eval::require(field, source, path);
  };
  auto number = [&](const std::optional<double>& field, const std::string& path) {
    const double d = need(field, path);
    if (std::isnan(d)) throw InputError(source, 0, path, "expected a number, got null");
    return d;
  };

  // --- Per-query outcomes (also the source of the median query time).
  const auto& queries = need(eval.queries, "queries");
  std::vector<double> times;
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const eval::QueryRecord& q = queries[i];
    const std::string path = "queries[" + std::to_string(i) + "]";
    QueryOutcome o;
    o.index = need(q.index, path + ".index");
    o.stamp = q.stamp.value_or(0.0);
    o.scan_file = q.scan_file.value_or("");
    o.time_ms = number(q.time_ms, path + ".time_ms");
    times.push_back(o.time_ms);

    const eval::FusedRecord& fused = need(q.fused, path + ".fused");
    o.error_m = need(fused.error_m, path + ".fused.error_m");  // NaN (null): no candidate to measure
    o.correct = need(fused.correct, path + ".fused.correct");
    if (!o.correct) {
      std::string why = "fused top-1 is " + fmt(o.error_m) + " m from the ground truth";
      if (!std::isnan(correct_radius_m)) why += " (> " + fmt(correct_radius_m) + " m)";
      if (!fused.branch.empty()) why += ", branch " + fused.branch;
      o.reasons.push_back(why);
    }

    if (q.registration) {
      const eval::RegistrationRecord& reg = *q.registration;
      o.has_registration = true;
      // A query without a pose has no registration error: not measured (NaN).
      o.registration_error_m = reg.translation_error_m.value_or(kNaN);
      o.registration_yaw_deg = reg.yaw_error_deg.value_or(kNaN);
      const bool converged = need(reg.converged, path + ".registration.converged");
      if ((thr.min_converged_fraction || thr.max_registration_error_m) && !converged)
        o.reasons.push_back("registration did not converge");
      if (thr.max_registration_error_m && !(o.registration_error_m <= *thr.max_registration_error_m))
        o.reasons.push_back("registration error " + fmt(o.registration_error_m) + " m > allowed " +
                            fmt(*thr.max_registration_error_m) + " m");
      if (thr.max_registration_yaw_deg && !(o.registration_yaw_deg <= *thr.max_registration_yaw_deg))
        o.reasons.push_back("registration yaw error " + fmt(o.registration_yaw_deg) + " deg > allowed " +
                            fmt(*thr.max_registration_yaw_deg) + " deg");
    } else if (thr.max_registration_error_m || thr.max_registration_yaw_deg || thr.min_converged_fraction) {
      o.reasons.push_back("not registered");
    }
    if (thr.max_query_time_ms && o.time_ms > *thr.max_query_time_ms)
      o.reasons.push_back("query took " + fmt(o.time_ms) + " ms > allowed " + fmt(*thr.max_query_time_ms) + " ms");
    o.passed = o.reasons.empty();
    if (!o.passed) ++r.queries_failed;
    r.queries.push_back(std::move(o));
  }

  // --- Thresholds, in the fixed order of docs/check.md.
  auto mode = [&](const char* m) -> const eval::ModeRecord& {
    const auto& modes = need(eval.modes, "modes");
    const auto it = modes.find(m);
    if (it == modes.end()) eval::missing_field(source, std::string("modes.") + m);
    return it->second;
  };
  for (const char* m : kModes) {
    const auto it = thr.min_recall_at_1.find(m);
    if (it == thr.min_recall_at_1.end()) continue;
    const eval::ModeRecord& md = mode(m);
    const std::string path = std::string("modes.") + m;
    double recall;
    if (md.top1_recall) {
      recall = *md.top1_recall;
    } else {
      const auto& at = need(md.recall_at, path + ".recall_at");
      if (at.empty()) throw InputError(source, 0, path + ".recall_at", "expected a non-empty array of numbers");
      recall = at[0];
    }
    r.thresholds.push_back(
        judge(std::string("min_recall_at_1.") + m, std::string("top-1 recall of ") + m, "", true, it->second, recall));
  }
  for (const char* m : kModes) {
    const auto it = thr.max_mean_error_m.find(m);
    if (it == thr.max_mean_error_m.end()) continue;
    r.thresholds.push_back(judge(std::string("max_mean_error_m.") + m, std::string("mean top-1 error of ") + m, "m",
                                 false, it->second,
                                 need(mode(m).mean_error_m, std::string("modes.") + m + ".mean_error_m")));
  }
  // Registration refines a correct place: its errors are measured over the queries whose fused top-1 is correct
  // (a wrong place is already counted by the recall thresholds and would swamp the mean).
  auto mean_over_correct = [&](double QueryOutcome::*field) {
    double sum = 0.0;
    std::size_t n = 0;
    for (const auto& q : r.queries)
      if (q.correct && q.has_registration && !std::isnan(q.*field)) {
        sum += q.*field;
        ++n;
      }
    return n ? sum / double(n) : kNaN;
  };
  if (thr.max_registration_error_m)
    r.thresholds.push_back(
        judge("max_registration_error_m", "mean registration translation error (correctly placed queries)", "m", false,
              *thr.max_registration_error_m, mean_over_correct(&QueryOutcome::registration_error_m)));
  if (thr.max_registration_yaw_deg)
    r.thresholds.push_back(judge("max_registration_yaw_deg", "mean registration yaw error (correctly placed queries)",
                                 "deg", false, *thr.max_registration_yaw_deg,
                                 mean_over_correct(&QueryOutcome::registration_yaw_deg)));
  if (thr.min_converged_fraction) {
    const eval::RegistrationSummaryRecord& reg = need(eval.registration, "registration");
    r.thresholds.push_back(judge("min_converged_fraction", "fraction of converged registrations", "", true,
                                 *thr.min_converged_fraction,
                                 need(reg.converged_fraction, "registration.converged_fraction")));
  }
  if (thr.max_query_time_ms || thr.max_median_query_time_ms) {
    // Measured from the queries themselves, so that the check and its per-query cases agree.
    const double max_t = times.empty() ? kNaN : *std::max_element(times.begin(), times.end());
    if (thr.max_query_time_ms)
      r.thresholds.push_back(
          judge("max_query_time_ms", "slowest query time", "ms", false, *thr.max_query_time_ms, max_t));
    if (thr.max_median_query_time_ms)
      r.thresholds.push_back(judge("max_median_query_time_ms", "median query time", "ms", false,
                                   *thr.max_median_query_time_ms, median(times)));
  }

  for (const auto& t : r.thresholds)
    if (!t.passed) ++r.thresholds_failed;
  r.passed = r.thresholds_failed == 0;

  // --- Artifacts: every failing query, then the worst passing ones.
  std::vector<std::size_t> passing;
  for (std::size_t i = 0; i < r.queries.size(); ++i) (r.queries[i].passed ? passing : r.artifact_queries).push_back(i);
  std::stable_sort(passing.begin(), passing.end(), [&](std::size_t a, std::size_t b) {
    const double ea = std::isnan(r.queries[a].error_m) ? 0.0 : r.queries[a].error_m;
    const double eb = std::isnan(r.queries[b].error_m) ? 0.0 : r.queries[b].error_m;
    return ea > eb;
  });
  const std::size_t n_worst = std::min<std::size_t>(passing.size(), std::max(0, cfg.worst_passing_artifacts));
  r.artifact_queries.insert(r.artifact_queries.end(), passing.begin(), passing.begin() + n_worst);
  return r;
}

CheckResult run_check(const nlohmann::json& eval, const Thresholds& thr, const CheckConfig& cfg,
                      const std::string& source) {
  return run_check(eval::read_eval_json(eval, source), thr, cfg, source);
}

CheckResult run_check_text(const std::string& eval_json_text, const Thresholds& thr, const CheckConfig& cfg,
                           const std::string& source) {
  return run_check(eval::read_eval_json(eval_json_text, source), thr, cfg, source);
}

std::string to_junit_xml(const CheckResult& r) {
  auto seconds = [](double ms) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6f", std::isfinite(ms) && ms > 0 ? ms / 1000.0 : 0.0);
    return std::string(buf);
  };
  double total_ms = 0.0;
  for (const auto& q : r.queries) total_ms += q.time_ms;
  const std::size_t tests = r.thresholds.size() + r.queries.size();
  // The rule (docs/check.md "JUnit, check.json and the exit code agree"): only the thresholds gate. A failed
  // threshold is a <failure>; a query that fails its own informational test is <skipped> with the reason, so that
  // failures="N" in the XML is exactly the number of failed thresholds, check.json's "passed" is failures == 0 and
  // the exit status is 1 exactly when failures > 0.
  const std::size_t failures = r.thresholds_failed;
  std::string x = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  x += "<testsuites name=\"radiomap check\" tests=\"" + std::to_string(tests) + "\" failures=\"" +
       std::to_string(failures) + "\" errors=\"0\" time=\"" + seconds(total_ms) + "\">\n";
  // Suite 1: thresholds (gating).
  x += "  <testsuite name=\"radiomap.thresholds\" tests=\"" + std::to_string(r.thresholds.size()) + "\" failures=\"" +
       std::to_string(r.thresholds_failed) + "\" errors=\"0\" skipped=\"0\" time=\"0.000000\">\n";
  x += "    <properties>\n";
  x += "      <property name=\"store\" value=\"" + io::escape_markup(r.store) + "\"/>\n";
  x += "      <property name=\"queries_dir\" value=\"" + io::escape_markup(r.queries_dir) + "\"/>\n";
  x += "      <property name=\"gating\" value=\"yes: a failed threshold fails the check (exit 1)\"/>\n";
  x += "    </properties>\n";
  for (const auto& t : r.thresholds) {
    x += "    <testcase classname=\"radiomap.thresholds\" name=\"" + io::escape_markup(t.name) + "\" time=\"0.000000\"";
    if (t.passed) {
      x += ">\n      <system-out>" + io::escape_markup(t.message) + "</system-out>\n    </testcase>\n";
    } else {
      x += ">\n      <failure type=\"threshold\" message=\"" + io::escape_markup(t.message) + "\">" +
           io::escape_markup(t.message) + "</failure>\n    </testcase>\n";
    }
  }
  x += "  </testsuite>\n";
  // Suite 2: queries (informational: never a <failure>).
  x += "  <testsuite name=\"radiomap.queries\" tests=\"" + std::to_string(r.queries.size()) +
       "\" failures=\"0\" errors=\"0\" skipped=\"" + std::to_string(r.queries_failed) + "\" time=\"" +
       seconds(total_ms) + "\">\n";
  x += "    <properties>\n";
  x += "      <property name=\"gating\" value=\"no: informational; a failing query is reported as skipped with its "
       "reason and does not fail the check\"/>\n";
  x += "    </properties>\n";
  for (const auto& q : r.queries) {
    char name[64];
    std::snprintf(name, sizeof name, "query_%04zu", q.index);
    x += "    <testcase classname=\"radiomap.queries\" name=\"" + std::string(name) +
         (q.scan_file.empty() ? std::string() : " " + io::escape_markup(q.scan_file)) + "\" time=\"" +
         seconds(q.time_ms) + "\">\n";
    if (!q.passed) {
      const std::string msg = "informational, does not gate: " + query_reason_line(q);
      x += "      <skipped type=\"informational\" message=\"" + io::escape_markup(msg) + "\">" +
           io::escape_markup(msg) + "</skipped>\n";
    }
    x += "      <system-out>" + std::string(q.passed ? "PASS" : "FAIL (informational)") + ": stamp " + fmt(q.stamp) +
         " s, fused error " + fmt(q.error_m) + " m, " + (q.correct ? "correct" : "wrong place") +
         (q.has_registration
              ? ", registration error " + fmt(q.registration_error_m) + " m / " + fmt(q.registration_yaw_deg) + " deg"
              : std::string(", not registered")) +
         "</system-out>\n";
    x += "    </testcase>\n";
  }
  x += "  </testsuite>\n</testsuites>\n";
  return x;
}

std::string query_reason_line(const QueryOutcome& q) {
  std::string msg;
  for (std::size_t i = 0; i < q.reasons.size(); ++i) msg += (i ? "; " : "") + q.reasons[i];
  return msg;
}

int exit_status(const CheckResult& r) { return r.thresholds_failed == 0 ? 0 : 1; }

std::vector<std::string> failure_lines(const CheckResult& r) {
  std::vector<std::string> out;
  for (const auto& t : r.thresholds)
    if (!t.passed) out.push_back(t.message);
  return out;
}

std::string to_summary_json(const CheckResult& r) {
  using oj = nlohmann::ordered_json;
  auto num = [](double v) { return std::isfinite(v) ? oj(v) : oj(nullptr); };
  nlohmann::ordered_json j;
  j["passed"] = r.passed;
  j["exit_status"] = exit_status(r);
  j["rule"] =
      "only thresholds gate: passed == (thresholds_failed == 0) == (junit.xml failures == 0) == (exit status 0); "
      "failing queries are informational (junit <skipped>)";
  j["store"] = r.store;
  j["queries_dir"] = r.queries_dir;
  j["thresholds_total"] = r.thresholds.size();
  j["thresholds_failed"] = r.thresholds_failed;
  j["queries_total"] = r.queries.size();
  j["queries_failed"] = r.queries_failed;
  j["junit"] = {{"tests", r.thresholds.size() + r.queries.size()},
                {"failures", r.thresholds_failed},
                {"skipped", r.queries_failed}};
  j["failures"] = failure_lines(r);
  auto& th = j["thresholds"] = nlohmann::ordered_json::array();
  for (const auto& t : r.thresholds) {
    nlohmann::ordered_json o;
    o["name"] = t.name;
    o["quantity"] = t.quantity;
    o["kind"] = t.is_minimum ? "min" : "max";
    o["limit"] = t.limit;
    o["measured"] = num(t.measured);
    o["unit"] = t.unit;
    o["passed"] = t.passed;
    o["message"] = t.message;
    th.push_back(std::move(o));
  }
  auto& qs = j["queries"] = nlohmann::ordered_json::array();
  for (const auto& q : r.queries) {
    nlohmann::ordered_json o;
    o["index"] = q.index;
    o["scan_file"] = q.scan_file;
    o["passed"] = q.passed;
    o["correct"] = q.correct;
    o["error_m"] = num(q.error_m);
    o["registration_error_m"] = q.has_registration ? num(q.registration_error_m) : oj(nullptr);
    o["reasons"] = q.reasons;
    qs.push_back(std::move(o));
  }
  j["artifact_queries"] = nlohmann::ordered_json::array();
  for (std::size_t i : r.artifact_queries) j["artifact_queries"].push_back(r.queries[i].index);
  // Timing: the only values that change from run to run.
  auto& timing = j["timing"];
  timing["query_ms"] = nlohmann::ordered_json::array();
  for (const auto& q : r.queries) timing["query_ms"].push_back(num(q.time_ms));
  return j.dump(2) + "\n";
}

}  // namespace radiomap::check
