// radiomap eval: the evaluation protocol (Table I) of a query traversal against a store (argument parsing only).
#include <cstdio>
#include <memory>

#include "cli.hpp"
#include "radiomap/eval/eval.hpp"
#include "radiomap/maps/store.hpp"

namespace radiomap::cli {

void register_eval(CLI::App& app, Registry& reg) {
  auto* sub = app.add_subcommand("eval",
                                 "Run every query of a traversal with ground truth against a store: recall@N and "
                                 "per-rank errors for LiDAR, Wi-Fi and fused (Table I), registration error, times.");
  struct Opts {
    std::string store, queries, out, scorer = "sorensen";
    eval::EvalConfig cfg;
    bool no_registration = false, no_noise_test = false, no_weak_test = false, no_verification = false,
         no_map_score = false;
  };
  auto o = std::make_shared<Opts>();
  sub->add_option("STORE", o->store, "Map store directory")->required();
  sub->add_option("--queries", o->queries, "Query run directory (trajectory_gt.tum, lidar/, wifi.log)")->required();
  sub->add_option("--out", o->out, "Write eval.json, eval.csv and table.md into this directory");
  sub->add_option("--lidar-noise", o->cfg.lidar_noise_var,
                  "Variance of Gaussian noise added to the normalised range image of degraded queries")
      ->capture_default_str();
  sub->add_option("--noise-fraction", o->cfg.noise_fraction, "Fraction of queries degraded")->capture_default_str();
  sub->add_option("--seed", o->cfg.seed, "Seed of the degradation")->capture_default_str();
  sub->add_option("--stride", o->cfg.query_stride, "Every n-th Wi-Fi scan is a query")->capture_default_str();
  sub->add_option("--radius", o->cfg.correct_radius_m, "A candidate is correct within this distance [m]")
      ->capture_default_str();
  sub->add_option("--max-rank", o->cfg.max_rank, "recall@N for N = 1..this")->capture_default_str();
  sub->add_option("--scorer", o->scorer, "Wi-Fi scorer: paper, wknn, sorensen, gaussian")->capture_default_str();
  sub->add_option("--agree-radius", o->cfg.reloc.selection.agree_radius_m,
                  "Intersection by place: LiDAR and Wi-Fi candidates agree within this distance [m]")
      ->capture_default_str();
  sub->add_option("--noise-threshold", o->cfg.reloc.noise.variance_threshold,
                  "Immerkaer variance (normalised image) at or above which LiDAR is noisy")
      ->capture_default_str();
  sub->add_option("--extractor", o->cfg.extractor,
                  "Recompute the keyframe descriptors with this extractor (fourier, scancontext, histogram, onnx)");
  sub->add_option("--extractor-params", o->cfg.extractor_params, "Its parameters as a JSON object");
  sub->add_flag("--no-registration", o->no_registration, "Skip GICP (faster; no registration error)");
  sub->add_flag("--no-verification", o->no_verification,
                "Skip the scan-matching verification of the first candidates (the paper's selection alone)");
  sub->add_flag("--no-map-score", o->no_map_score,
                "Verification: rank by the scan score alone (how well the map explains the scan), not x the map score");
  sub->add_option("--verify-k", o->cfg.reloc.verify_k,
                  "Candidates of the selection verified by scan matching (--no-verification for none)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  sub->add_option("--verify-radius", o->cfg.reloc.verification.search_radius_m,
                  "Scan matching searches this far around each verified candidate [m]")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  sub->add_flag("--no-noise-test", o->no_noise_test, "Never discard the LiDAR candidates");
  sub->add_flag("--no-weak-test", o->no_weak_test, "Never discard the Wi-Fi candidates");
  reg.add(sub, [o, &reg]() {
    eval::EvalConfig cfg = o->cfg;
    cfg.reloc.wifi.scorer = o->scorer;
    cfg.reloc.run_registration = !o->no_registration;
    cfg.reloc.run_verification = !o->no_verification;
    cfg.reloc.verification.use_map_score = !o->no_map_score;
    cfg.reloc.use_noise_test = !o->no_noise_test;
    cfg.reloc.use_weak_test = !o->no_weak_test;
    const maps::Store store = maps::Store::open(o->store);
    const eval::EvalResult r = eval::evaluate(store, o->queries, cfg, stderr_progress(reg));
    if (!o->out.empty()) eval::write_eval_outputs(r, o->out);
    std::printf("%s", eval::eval_table_markdown(r).c_str());
    return kOk;
  });
}

}  // namespace radiomap::cli
