#include "radiomap/check/check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>

#include "radiomap/error.hpp"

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

/// Reads eval.json fields, naming the dotted path of any field that is missing or has the wrong type.
struct Reader {
  const std::string& source;

  const json& get(const json& parent, const std::string& key, const std::string& path) const {
    if (!parent.is_object()) throw InputError(source, 0, path, "expected an object");
    const auto it = parent.find(key);
    if (it == parent.end()) throw InputError(source, 0, path.empty() ? key : path + "." + key, "missing");
    return *it;
  }
  /// A number, or NaN when the field is null (a statistic that could not be measured).
  double number_or_null(const json& parent, const std::string& key, const std::string& path) const {
    const json& v = get(parent, key, path);
    if (v.is_null()) return kNaN;
    if (!v.is_number()) throw InputError(source, 0, join(path, key), "expected a number, got " + v.dump());
    return v.get<double>();
  }
  double number(const json& parent, const std::string& key, const std::string& path) const {
    const double d = number_or_null(parent, key, path);
    if (std::isnan(d)) throw InputError(source, 0, join(path, key), "expected a number, got null");
    return d;
  }
  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }
};

/// Median by the usual rule (mean of the two middle values for an even count); NaN when empty.
double median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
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

CheckResult run_check(const json& eval, const Thresholds& thr, const CheckConfig& cfg, const std::string& source) {
  const Reader rd{source};
  if (!eval.is_object()) throw InputError(source, "expected a JSON object (the eval.json document)");
  CheckResult r;
  if (auto it = eval.find("store"); it != eval.end() && it->is_string()) r.store = it->get<std::string>();
  if (auto it = eval.find("queries_dir"); it != eval.end() && it->is_string()) r.queries_dir = it->get<std::string>();

  double correct_radius_m = kNaN;
  if (auto it = eval.find("config"); it != eval.end() && it->is_object())
    if (auto c = it->find("correct_radius_m"); c != it->end() && c->is_number()) correct_radius_m = c->get<double>();

  // --- Per-query outcomes (also the source of the median query time).
  const json& queries = rd.get(eval, "queries", "");
  if (!queries.is_array()) throw InputError(source, 0, "queries", "expected an array");
  std::vector<double> times;
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const json& q = queries[i];
    const std::string path = "queries[" + std::to_string(i) + "]";
    QueryOutcome o;
    o.index = static_cast<std::size_t>(rd.number(q, "index", path));
    if (auto it = q.find("stamp"); it != q.end() && it->is_number()) o.stamp = it->get<double>();
    if (auto it = q.find("scan_file"); it != q.end() && it->is_string()) o.scan_file = it->get<std::string>();
    o.time_ms = rd.number(q, "time_ms", path);
    times.push_back(o.time_ms);

    const json& fused = rd.get(q, "fused", path);
    if (fused.is_null()) {
      o.correct = false;
      o.error_m = kNaN;
      o.reasons.push_back("no fused candidate");
    } else {
      o.error_m = rd.number_or_null(fused, "error_m", path + ".fused");
      const json& c = rd.get(fused, "correct", path + ".fused");
      if (!c.is_boolean()) throw InputError(source, 0, path + ".fused.correct", "expected true or false");
      o.correct = c.get<bool>();
      if (!o.correct) {
        std::string why = "fused top-1 is " + fmt(o.error_m) + " m from the ground truth";
        if (!std::isnan(correct_radius_m)) why += " (> " + fmt(correct_radius_m) + " m)";
        if (auto b = fused.find("branch"); b != fused.end() && b->is_string())
          why += ", branch " + b->get<std::string>();
        o.reasons.push_back(why);
      }
    }

    const auto reg_it = q.find("registration");
    if (reg_it != q.end() && !reg_it->is_null()) {
      const json& reg = *reg_it;
      o.has_registration = true;
      o.registration_error_m = rd.number_or_null(reg, "translation_error_m", path + ".registration");
      o.registration_yaw_deg = rd.number_or_null(reg, "yaw_error_deg", path + ".registration");
      const json& conv = rd.get(reg, "converged", path + ".registration");
      if (!conv.is_boolean()) throw InputError(source, 0, path + ".registration.converged", "expected true or false");
      if ((thr.min_converged_fraction || thr.max_registration_error_m) && !conv.get<bool>())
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
  const json* modes = nullptr;
  if (!thr.min_recall_at_1.empty() || !thr.max_mean_error_m.empty()) modes = &rd.get(eval, "modes", "");
  for (const char* m : kModes) {
    const auto it = thr.min_recall_at_1.find(m);
    if (it == thr.min_recall_at_1.end()) continue;
    const json& mode = rd.get(*modes, m, "modes");
    const std::string path = std::string("modes.") + m;
    double recall;
    if (mode.contains("top1_recall")) {
      recall = rd.number_or_null(mode, "top1_recall", path);
    } else {
      const json& at = rd.get(mode, "recall_at", path);
      if (!at.is_array() || at.empty() || !(at[0].is_number() || at[0].is_null()))
        throw InputError(source, 0, path + ".recall_at", "expected a non-empty array of numbers");
      recall = at[0].is_null() ? kNaN : at[0].get<double>();
    }
    r.thresholds.push_back(
        judge(std::string("min_recall_at_1.") + m, std::string("top-1 recall of ") + m, "", true, it->second, recall));
  }
  for (const char* m : kModes) {
    const auto it = thr.max_mean_error_m.find(m);
    if (it == thr.max_mean_error_m.end()) continue;
    const json& mode = rd.get(*modes, m, "modes");
    r.thresholds.push_back(judge(std::string("max_mean_error_m.") + m, std::string("mean top-1 error of ") + m, "m",
                                 false, it->second,
                                 rd.number_or_null(mode, "mean_error_m", std::string("modes.") + m)));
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
    const json& reg = rd.get(eval, "registration", "");
    r.thresholds.push_back(judge("min_converged_fraction", "fraction of converged registrations", "", true,
                                 *thr.min_converged_fraction,
                                 rd.number_or_null(reg, "converged_fraction", "registration")));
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

CheckResult run_check_text(const std::string& eval_json_text, const Thresholds& thr, const CheckConfig& cfg,
                           const std::string& source) {
  json doc;
  try {
    doc = json::parse(eval_json_text);
  } catch (const json::parse_error& e) {
    throw InputError(source, std::string("not valid JSON: ") + e.what());
  }
  return run_check(doc, thr, cfg, source);
}

std::string xml_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (unsigned char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      case '\n':
        out += "&#10;";
        break;
      case '\t':
        out += "&#9;";
        break;
      default:
        if (c < 0x20)
          out += ' ';  // other control characters are not allowed in XML 1.0
        else
          out += static_cast<char>(c);
    }
  }
  return out;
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
  const std::size_t failures = r.thresholds_failed + r.queries_failed;
  std::string x = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  x += "<testsuites name=\"radiomap check\" tests=\"" + std::to_string(tests) + "\" failures=\"" +
       std::to_string(failures) + "\" errors=\"0\" time=\"" + seconds(total_ms) + "\">\n";
  // Suite 1: thresholds.
  x += "  <testsuite name=\"radiomap.thresholds\" tests=\"" + std::to_string(r.thresholds.size()) + "\" failures=\"" +
       std::to_string(r.thresholds_failed) + "\" errors=\"0\" skipped=\"0\" time=\"0.000000\">\n";
  x += "    <properties>\n";
  x += "      <property name=\"store\" value=\"" + xml_escape(r.store) + "\"/>\n";
  x += "      <property name=\"queries_dir\" value=\"" + xml_escape(r.queries_dir) + "\"/>\n";
  x += "    </properties>\n";
  for (const auto& t : r.thresholds) {
    x += "    <testcase classname=\"radiomap.thresholds\" name=\"" + xml_escape(t.name) + "\" time=\"0.000000\"";
    if (t.passed) {
      x += "/>\n";
    } else {
      x += ">\n      <failure type=\"threshold\" message=\"" + xml_escape(t.message) + "\">" + xml_escape(t.message) +
           "</failure>\n    </testcase>\n";
    }
  }
  x += "  </testsuite>\n";
  // Suite 2: queries.
  x += "  <testsuite name=\"radiomap.queries\" tests=\"" + std::to_string(r.queries.size()) + "\" failures=\"" +
       std::to_string(r.queries_failed) + "\" errors=\"0\" skipped=\"0\" time=\"" + seconds(total_ms) + "\">\n";
  for (const auto& q : r.queries) {
    char name[64];
    std::snprintf(name, sizeof name, "query_%04zu", q.index);
    x += "    <testcase classname=\"radiomap.queries\" name=\"" + std::string(name) +
         (q.scan_file.empty() ? std::string() : " " + xml_escape(q.scan_file)) + "\" time=\"" + seconds(q.time_ms) +
         "\">\n";
    if (!q.passed) {
      std::string msg;
      for (std::size_t i = 0; i < q.reasons.size(); ++i) msg += (i ? "; " : "") + q.reasons[i];
      x += "      <failure type=\"query\" message=\"" + xml_escape(msg) + "\">" + xml_escape(msg) + "</failure>\n";
    }
    x += "      <system-out>stamp " + fmt(q.stamp) + " s, fused error " + fmt(q.error_m) + " m, " +
         (q.correct ? "correct" : "wrong place") +
         (q.has_registration
              ? ", registration error " + fmt(q.registration_error_m) + " m / " + fmt(q.registration_yaw_deg) + " deg"
              : std::string(", not registered")) +
         "</system-out>\n";
    x += "    </testcase>\n";
  }
  x += "  </testsuite>\n</testsuites>\n";
  return x;
}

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
  j["store"] = r.store;
  j["queries_dir"] = r.queries_dir;
  j["thresholds_total"] = r.thresholds.size();
  j["thresholds_failed"] = r.thresholds_failed;
  j["queries_total"] = r.queries.size();
  j["queries_failed"] = r.queries_failed;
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
