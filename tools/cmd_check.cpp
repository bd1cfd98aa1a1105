// radiomap check: the CI gate. Runs the evaluation (or reads one), applies the thresholds, writes JUnit XML, the
// check summary and image artifacts; exit 0 when every threshold holds, 1 when one fails (argument parsing only).
#include <cstdio>
#include <filesystem>
#include <memory>

#include "cli.hpp"
#include "engine_options.hpp"
#include "radiomap/check/check.hpp"
#include "radiomap/check/output_dir.hpp"
#include "radiomap/check/thresholds.hpp"
#include "radiomap/error.hpp"
#include "radiomap/io/text.hpp"

#include "radiomap/eval/eval.hpp"
#include "radiomap/eval/eval_json.hpp"
#include "radiomap/maps/store.hpp"
#include "radiomap/report/report.hpp"

namespace radiomap::cli {

void register_check(CLI::App& app, Registry& reg) {
  auto* sub = app.add_subcommand(
      "check",
      "CI gate: evaluate relocalization on a query traversal and compare with thresholds (docs/check.md).\n"
      "Writes OUT/junit.xml (one test case per threshold and per query), OUT/check.json, OUT/eval/ (eval.json,\n"
      "eval.csv, table.md), OUT/artifacts/ (an overlay for every failing query and the worst passing ones, the\n"
      "trajectory by verdict and by error) and OUT/index.html (all of it on one page).\n"
      "Only thresholds gate: junit.xml failures = failed thresholds; a failing query is informational (<skipped>).\n"
      "Exit 0: every threshold holds; 1: one failed (one line per failure on stderr); 3: bad input.");
  struct Opts {
    std::string store, queries, thresholds, out, eval;
    int worst = 3;
    bool no_artifacts = false, json = false;
    eval::EvalConfig cfg;
    EngineSwitches engine;
  };
  auto o = std::make_shared<Opts>();
  sub->add_option("STORE", o->store, "Map store directory")->required();
  sub->add_option("--queries", o->queries, "Query run directory (trajectory_gt.tum, lidar/, wifi.log)");
  sub->add_option("--thresholds", o->thresholds, "Thresholds JSON file (docs/check.md)")->required();
  sub->add_option("--out", o->out, "Output folder (replaced as a whole; nothing partial on failure)")->required();
  sub->add_option("--eval", o->eval, "Check this eval.json instead of running the evaluation");
  sub->add_option("--worst", o->worst, "Overlays for this many of the worst passing queries")->capture_default_str();
  sub->add_flag("--no-artifacts", o->no_artifacts, "Do not render overlay images");
  sub->add_flag("--json", o->json, "Print check.json on stdout instead of the PASS/FAIL lines");
  add_protocol_options(sub, o->cfg);
  add_engine_options(sub, o->engine, o->cfg.reloc);
  reg.add(sub, [o, &reg]() -> int {
    // Thresholds first: a bad file fails before any work.
    const check::Thresholds thr = check::load_thresholds(o->thresholds);
    if (o->eval.empty() && o->queries.empty()) throw UsageError("check: give --queries DIR (or --eval eval.json)");
    const auto progress = stderr_progress(reg);
    const maps::Store store = maps::Store::open(o->store);
    std::string eval_text, eval_source;
    eval::EvalResult evaluated;
    const bool ran = o->eval.empty();
    if (ran) {
      eval::EvalConfig cfg = o->cfg;
      o->engine.apply(cfg.reloc);
      evaluated = eval::evaluate(store, o->queries, cfg, progress);
      eval_text = eval::eval_to_json(evaluated);
      eval_source = "eval.json (evaluation of " + o->queries + ")";
    } else {
      eval_text = io::read_file(o->eval);
      eval_source = o->eval;
    }
    check::CheckConfig ccfg;
    ccfg.worst_passing_artifacts = o->worst;
    const check::CheckResult res = check::run_check_text(eval_text, thr, ccfg, eval_source);

    check::StagedDir staged(o->out);
    const std::filesystem::path dir(staged.path());
    std::filesystem::create_directories(dir / "eval");
    if (ran)
      eval::write_eval_outputs(evaluated, (dir / "eval").string());
    else
      check::write_file_atomic((dir / "eval" / "eval.json").string(), eval_text);
    check::write_file_atomic((dir / "junit.xml").string(), check::to_junit_xml(res));
    check::write_file_atomic((dir / "check.json").string(), check::to_summary_json(res));
    std::vector<std::string> artifacts;
    if (!o->no_artifacts) {
      std::filesystem::create_directories(dir / "artifacts");
      artifacts = report::render_check_artifacts(store, eval_text, res, (dir / "artifacts").string(), progress,
                                                 ran ? std::string() : o->eval);
    }
    report::write_check_index(res, dir.string(), artifacts);
    staged.commit();

    if (o->json) {
      std::fputs(check::to_summary_json(res).c_str(), stdout);
    } else {
      for (const auto& t : res.thresholds) std::printf("%s %s\n", t.passed ? "PASS" : "FAIL", t.message.c_str());
      std::printf("queries: %zu of %zu pass (informational); %zu artifacts; outputs in %s (index.html)\n",
                  res.queries.size() - res.queries_failed, res.queries.size(), artifacts.size(),
                  staged.final_path().c_str());
    }
    std::fflush(stdout);
    for (const auto& line : check::failure_lines(res)) say("check failed: " + line);
    return check::exit_status(res) == 0 ? kOk : kCheckFailed;
  });
}

}  // namespace radiomap::cli
