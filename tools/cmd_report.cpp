// radiomap report: the survey report of a store as self-contained HTML and PDF (argument parsing only).
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "radiomap/error.hpp"

#include "radiomap/maps/store.hpp"
#include "radiomap/report/report.hpp"

namespace radiomap::cli {

void register_report(CLI::App& app, Registry& reg) {
  auto* sub = app.add_subcommand(
      "report",
      "Survey report for a survey engineer (docs/report.md): site and survey summary, AP inventory, heatmaps,\n"
      "coverage gaps with their areas, 3D views and, with --eval, the relocalization section (Table I, recall and\n"
      "error charts, trajectory correctness). Writes OUT/index.html (opens offline), OUT/report.pdf (same content),\n"
      "OUT/images/ and OUT/report.json. Progress on stderr.");
  struct Opts {
    std::string store, out, eval, title, date, requirements;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  sub->add_option("STORE", o->store, "Map store directory")->required();
  sub->add_option("--out", o->out, "Output folder (replaced as a whole; nothing partial on failure)")->required();
  sub->add_option("--eval", o->eval, "eval.json of `radiomap eval --out` or `radiomap check` (OUT/eval/eval.json)");
  sub->add_option("--title", o->title, "Report title");
  sub->add_option("--date", o->date,
                  "Report date YYYY-MM-DD printed in the report (default: SOURCE_DATE_EPOCH as a UTC date, else "
                  "'not given'; never the clock, so the same inputs give the same bytes)");
  sub->add_option("--requirements", o->requirements,
                  "Requirements profile (JSON: min_rssi_dbm, min_second_rssi_dbm, min_aps + aps_rssi_dbm, "
                  "min_area_share; docs/report.md): the report says PASS or FAIL and lists the failing areas");
  sub->add_flag("--json", o->json,
                "Print what was written as JSON on stdout: {\"out_dir\", \"html\", \"pdf\", \"json\", \"pdf_pages\", "
                "\"figures\", \"notes\"}");
  reg.add(sub, [o, &reg]() -> int {
    const maps::Store store = maps::Store::open(o->store);
    report::ReportConfig cfg;
    if (!o->title.empty()) cfg.title = o->title;
    cfg.report_date = report::report_date(o->date);
    if (!o->requirements.empty()) cfg.requirements = radio::load_requirements(o->requirements);
    const auto r = report::make_report(store, o->eval, o->out, cfg, stderr_progress(reg));
    if (!reg.quiet)
      for (const auto& n : r.notes) say("note: " + n);
    if (o->json) {
      nlohmann::ordered_json j;
      j["out_dir"] = r.out_dir;
      j["html"] = r.html_path;
      j["pdf"] = r.pdf_path;
      j["json"] = r.json_path;
      j["pdf_pages"] = r.pdf_pages;
      j["figures"] = r.figures;
      j["notes"] = r.notes;
      std::printf("%s\n", j.dump(2).c_str());
      return kOk;
    }
    std::printf("report: %s\n        %s (%d pages, %zu figures)\n", r.html_path.c_str(), r.pdf_path.c_str(),
                r.pdf_pages, r.figures);
    return kOk;
  });
}

}  // namespace radiomap::cli
