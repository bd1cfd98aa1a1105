// index.html of a `radiomap check` output folder: what a reviewer opens first. The verdict with the rule that
// gates it, the thresholds, the trajectory figures and every overlay with its query's reasons; relative links only.
#include <cstdio>
#include <filesystem>
#include <string>

#include "radiomap/check/check.hpp"
#include "radiomap/io/atomic_file.hpp"
#include "radiomap/io/text.hpp"
#include "radiomap/report/report.hpp"

namespace fs = std::filesystem;

namespace radiomap::report {
namespace {

std::string esc(const std::string& s) { return io::escape_markup(s); }

std::string num(double v, const char* f = "%.4g") {
  if (!(v == v)) return "n/a";
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  std::string s = b;
  if (s == "-0") s = "0";
  return s;
}

/// The path of `p` relative to `base` with '/' separators (both under the same folder).
std::string rel(const std::string& p, const std::string& base) {
  return fs::path(p).lexically_relative(fs::path(base)).generic_string();
}

}  // namespace

std::string write_check_index(const check::CheckResult& r, const std::string& out_dir,
                              const std::vector<std::string>& artifacts) {
  const bool ok = check::exit_status(r) == 0;
  std::string h;
  h += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  h += "<title>radiomap check: " + std::string(ok ? "PASSED" : "FAILED") + "</title>\n";
  h += "<style>\nbody{font-family:sans-serif;margin:1.5em;max-width:1400px;color:#222}\n"
       "table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid #bbb;padding:3px 8px;text-align:left;"
       "vertical-align:top}th{background:#eee}\n.pass{color:#00704f;font-weight:bold}.fail{color:#b34700;"
       "font-weight:bold}\n.verdict{font-size:1.4em;padding:0.4em 0.8em;display:inline-block;border:2px solid}\n"
       "figure{display:inline-block;margin:0.5em;vertical-align:top;max-width:660px}img{max-width:640px;"
       "border:1px solid #ccc}\nfigcaption{font-size:0.9em}\n</style>\n</head>\n<body>\n";
  h += "<h1>radiomap check</h1>\n";
  h += "<p class=\"verdict " + std::string(ok ? "pass" : "fail") + "\">" +
       (ok ? "PASSED: every threshold holds (exit 0)"
           : "FAILED: " + std::to_string(r.thresholds_failed) + " of " + std::to_string(r.thresholds.size()) +
                 " thresholds failed (exit 1)") +
       "</p>\n";
  h += "<p>Store <code>" + esc(r.store) + "</code>, queries <code>" + esc(r.queries_dir) + "</code>. " +
       std::to_string(r.queries.size() - r.queries_failed) + " of " + std::to_string(r.queries.size()) +
       " queries pass their own test.</p>\n";
  h += "<p><b>The rule:</b> only the thresholds gate. A failed threshold is a JUnit &lt;failure&gt; and makes the exit "
       "status 1 and check.json's <code>passed</code> false; a failing query is informational (JUnit &lt;skipped&gt; "
       "with its reason) and never fails the check.</p>\n";
  h += "<p>Files: ";
  for (const char* f : {"junit.xml", "check.json", "eval/eval.json", "eval/eval.csv", "eval/table.md"})
    if (fs::exists(fs::path(out_dir) / f)) h += "<a href=\"" + std::string(f) + "\">" + f + "</a> ";
  h += "</p>\n";
  h += "<h2>Thresholds (gating)</h2>\n<table>\n<tr><th>verdict</th><th>threshold</th><th>measured</th><th>limit</th>"
       "<th>message</th></tr>\n";
  for (const auto& t : r.thresholds)
    h += "<tr><td class=\"" + std::string(t.passed ? "pass\">PASS" : "fail\">FAIL") + "</td><td>" + esc(t.name) +
         "</td><td>" + num(t.measured) + (t.unit.empty() ? "" : " " + esc(t.unit)) + "</td><td>" +
         (t.is_minimum ? "&gt;= " : "&lt;= ") + num(t.limit) + (t.unit.empty() ? "" : " " + esc(t.unit)) + "</td><td>" +
         esc(t.message) + "</td></tr>\n";
  if (r.thresholds.empty()) h += "<tr><td colspan=\"5\">no threshold was set</td></tr>\n";
  h += "</table>\n";

  // Figures: the trajectory views first, then the overlays in the order of artifact_queries.
  std::vector<std::string> traj, overlays;
  for (const auto& a : artifacts)
    (fs::path(a).filename().string().rfind("trajectory", 0) == 0 ? traj : overlays).push_back(a);
  if (!traj.empty()) {
    h += "<h2>Trajectory</h2>\n";
    for (const auto& a : traj) {
      const std::string f = rel(a, out_dir);
      const std::string cap = f.find("error") != std::string::npos
                                  ? "Error of the estimate per query (registered pose, else fused top-1)."
                                  : "The check's verdict per query (green circle passes, vermillion X fails).";
      h += "<figure><a href=\"" + esc(f) + "\"><img src=\"" + esc(f) + "\" alt=\"" + esc(f) +
           "\"></a><figcaption><code>" + esc(fs::path(f).filename().string()) + "</code>: " + cap +
           "</figcaption></figure>\n";
    }
  }
  h += "<h2>Queries with an overlay</h2>\n";
  if (overlays.empty()) h += "<p>No overlay was drawn (--no-artifacts, or no query to show).</p>\n";
  for (std::size_t k = 0; k < overlays.size() && k < r.artifact_queries.size(); ++k) {
    const auto& q = r.queries.at(r.artifact_queries[k]);
    const std::string f = rel(overlays[k], out_dir);
    char name[64];
    std::snprintf(name, sizeof name, "query %04zu", q.index);
    h += "<figure><a href=\"" + esc(f) + "\"><img src=\"" + esc(f) + "\" alt=\"" + esc(f) +
         "\"></a><figcaption><span class=\"" + std::string(q.passed ? "pass\">PASS" : "fail\">FAIL") +
         "</span> <code>" + esc(fs::path(f).filename().string()) + "</code> " + name + " " + esc(q.scan_file) +
         ": fused error " + num(q.error_m, "%.2f") + " m" +
         (q.has_registration ? ", registration error " + num(q.registration_error_m, "%.2f") + " m" : "") +
         (q.passed ? std::string(" (one of the worst passing)") : ". " + esc(check::query_reason_line(q))) +
         "</figcaption></figure>\n";
  }
  h += "<h2>All queries</h2>\n<table>\n<tr><th>query</th><th>scan</th><th>verdict</th><th>fused error [m]</th>"
       "<th>registration error [m]</th><th>reasons (informational)</th></tr>\n";
  for (const auto& q : r.queries)
    h += "<tr><td>" + std::to_string(q.index) + "</td><td>" + esc(q.scan_file) + "</td><td class=\"" +
         std::string(q.passed ? "pass\">PASS" : "fail\">FAIL") + "</td><td>" + num(q.error_m, "%.2f") + "</td><td>" +
         (q.has_registration ? num(q.registration_error_m, "%.2f") : std::string("-")) + "</td><td>" +
         esc(check::query_reason_line(q)) + "</td></tr>\n";
  h += "</table>\n</body>\n</html>\n";
  const std::string path = (fs::path(out_dir) / "index.html").string();
  io::write_file_atomic(path, h);
  return path;
}

}  // namespace radiomap::report
