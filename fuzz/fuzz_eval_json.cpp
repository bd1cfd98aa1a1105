// eval.json (written by `radiomap eval`, read by check, render and report): its one reader eval::read_eval_json,
// the query reader, and check::run_check_text with every threshold set, so that every field the check asks for is
// asked for.
#include "fuzz_common.hpp"
#include "radiomap/check/check.hpp"
#include "radiomap/check/thresholds.hpp"
#include "radiomap/eval/eval_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace radiomap;
  static const check::Thresholds thr = check::parse_thresholds(
      R"({"min_recall_at_1": {"lidar": 0.5, "wifi": 0.5, "fused": 0.5},
          "max_mean_error_m": {"lidar": 5, "wifi": 5, "fused": 5},
          "max_registration_error_m": 1, "max_registration_yaw_deg": 5, "min_converged_fraction": 0.5,
          "max_query_time_ms": 1000, "max_median_query_time_ms": 500})",
      "fuzz thresholds");
  check::CheckConfig cfg;
  cfg.worst_passing_artifacts = 3;
  const std::string text(fuzz::as_text(data, size));
  RADIOMAP_FUZZ_EXPECT_ONLY_RADIOMAP_ERRORS(eval::read_eval_json(text, "fuzz-eval.json"));
  RADIOMAP_FUZZ_EXPECT_ONLY_RADIOMAP_ERRORS(eval::read_query_json(text, "fuzz-query.json"));
  RADIOMAP_FUZZ_EXPECT_ONLY_RADIOMAP_ERRORS({
    const check::CheckResult r = check::run_check_text(text, thr, cfg, "fuzz-eval.json");
    (void)check::to_junit_xml(r);
    (void)check::to_summary_json(r);
  });
  return 0;
}
