// radiomap eval: the evaluation protocol (Table I) of a query traversal against a store (argument parsing only).
#include <cstdio>
#include <memory>

#include "cli.hpp"
#include "engine_options.hpp"
#include "radiomap/eval/eval.hpp"
#include "radiomap/maps/store.hpp"
#include "wifi_options.hpp"

namespace radiomap::cli {

void register_eval(CLI::App& app, Registry& reg) {
  auto* sub = app.add_subcommand(
      "eval",
      "Run every query of a traversal with ground truth against a store: recall@N and "
      "per-rank errors for LiDAR, Wi-Fi and fused (Table I), registration error, times. Recall counts the "
      "queries that have a map place within the radius of their truth; those off the map "
      "are counted and left out of it (the errors include them).");
  struct Opts {
    std::string store, queries, out;
    WifiOptions wifi;
    eval::EvalConfig cfg;
    EngineSwitches engine;
  };
  auto o = std::make_shared<Opts>();
  sub->add_option("STORE", o->store, "Map store directory")->required();
  sub->add_option("--queries", o->queries,
                  "Query run directory: trajectory_gt.tum and lidar/ and/or wifi.log (a LiDAR-only run queries its "
                  "frames, a Wi-Fi-only run its scans); a protocol.json in it is honoured (docs/evaluation.md)")
      ->required();
  sub->add_option("--out", o->out, "Write eval.json, eval.csv and table.md into this directory");
  add_protocol_options(sub, o->cfg);
  sub->add_option("--max-rank", o->cfg.max_rank, "recall@N for N = 1..this")->capture_default_str();
  add_wifi_options(sub, o->wifi);
  sub->add_option("--extractor", o->cfg.extractor,
                  "Recompute the keyframe descriptors with this extractor (fourier, scancontext, histogram, onnx)");
  sub->add_option("--extractor-params", o->cfg.extractor_params, "Its parameters as a JSON object");
  add_engine_options(sub, o->engine, o->cfg.reloc);
  reg.add(sub, [o, &reg]() {
    eval::EvalConfig cfg = o->cfg;
    o->engine.apply(cfg.reloc);
    apply_wifi_options(o->wifi, cfg.reloc);
    const maps::Store store = maps::Store::open(o->store);
    const eval::EvalResult r = eval::evaluate(store, o->queries, cfg, stderr_progress(reg));
    if (!o->out.empty()) eval::write_eval_outputs(r, o->out);
    std::printf("%s", eval::eval_table_markdown(r).c_str());
    return kOk;
  });
}

}  // namespace radiomap::cli
