// The engine and evaluation options shared by query, eval and check (engine_options.hpp).
#include "engine_options.hpp"

namespace radiomap::cli {

void EngineSwitches::apply(reloc::RelocConfig& cfg) const {
  cfg.wifi.scorer = scorer;
  cfg.run_registration = !no_registration;
  cfg.run_verification = !no_verification;
  cfg.verification.use_map_score = !no_map_score;
  cfg.use_noise_test = !no_noise_test;
  cfg.use_weak_test = !no_weak_test;
  cfg.run_profile_check = !no_profile_check;
  cfg.profile_check_wifi_candidates = !profile_check_selection;
  cfg.profile_check.fit_sigma = !profile_check_scan_sigma;
  cfg.profile_check.model = reloc::model_from_name(profile_check_model);
  cfg.radio_answer_at_wifi_position = !radio_answer_best_match;
  cfg.radio_answer_refine = !no_radio_answer_refine;
}

void add_engine_options(CLI::App* sub, EngineSwitches& sw, reloc::RelocConfig& cfg) {
  sub->add_option("--scorer", sw.scorer, "Wi-Fi scorer: paper, wknn, sorensen, gaussian")->capture_default_str();
  sub->add_option("--agree-radius", cfg.selection.agree_radius_m,
                  "Intersection by place: LiDAR and Wi-Fi candidates agree within this distance [m]; 0 = per query, "
                  "the Wi-Fi candidates' spread clamped to 1.5-5 m")
      ->capture_default_str();
  sub->add_option("--noise-threshold", cfg.noise.variance_threshold,
                  "Immerkaer variance (normalised image) at or above which LiDAR is noisy")
      ->capture_default_str();
  sub->add_flag("--no-registration", sw.no_registration,
                "Skip GICP: the pose is the candidate's with the yaw prior (faster; no registration error)");
  sub->add_flag("--no-verification", sw.no_verification,
                "Skip the scan-matching verification of the first candidates (the paper's selection alone)");
  sub->add_flag("--no-map-score", sw.no_map_score,
                "Verification: rank by the scan score alone (how well the map explains the scan), not x the map score");
  sub->add_option("--verify-k", cfg.verify_k,
                  "Candidates of the selection verified by scan matching (--no-verification for none)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  sub->add_option("--verify-k-lidar-only", cfg.verify_k_lidar_only,
                  "Candidates verified when K_f is the LiDAR list alone (Wi-Fi weak or absent); 0 = --verify-k")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  sub->add_option(
         "--verify-k-no-radio", cfg.verify_k_no_radio,
         "Candidates verified when the query has no Wi-Fi at all (a LiDAR-only run); 0 = --verify-k-lidar-only")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  sub->add_option("--verify-cover-no-radio", cfg.verify_cover_no_radio_m,
                  "[m] A query with no Wi-Fi at all is also verified around seeds covering the whole map: one per "
                  "keyframe farther than this from every other seed (0 = off: the LiDAR candidates only); for a "
                  "multi-ring (3-D) scanner")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  sub->add_option("--planar-cover-no-radio", cfg.planar_cover_no_radio_m,
                  "[m] The same for a single-ring (2-D) scanner, whose descriptor often misses the place")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  sub->add_option("--verify-cover-max-seeds", cfg.verify_cover_max_seeds,
                  "At most this many covering seeds per query, those whose keyframes' descriptors are nearest the "
                  "query's (0 = no limit)")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  sub->add_option("--verify-extra-k", cfg.verify_extra_k,
                  "Also verify the first N Wi-Fi and the first N LiDAR candidates that are not near a verified one "
                  "(a right place the selection left out still gets scan-matched)")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  sub->add_option("--verify-wifi-floor", cfg.verify_wifi_floor,
                  "Verified candidates ordered by score x (F + (1 - F) x their Wi-Fi support relative to the best "
                  "one's); 1 = by scan-match score alone")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  sub->add_option("--verify-wifi-weak-weight", cfg.verify_wifi_weak_weight,
                  "Where the radio is judged weak (the lidar_only branch), its support weighs this share of what it "
                  "weighs otherwise in that order (1 = the same, 0 = not at all)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  sub->add_option("--verify-local-radio-floor", cfg.verify_local_radio_floor,
                  "Verified candidates' order also x (F + (1 - F) exp(-max(0, D - D_min - tolerance) / scale)), D "
                  "how far the map's own fingerprints at the matched place read from the query's scan [dB]; 1 = off")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  sub->add_option("--verify-local-radio-radius", cfg.verify_local_radio_radius_m,
                  "[m] Map fingerprints this close to a matched place are its own radio (0 = off)")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  sub->add_option("--verify-local-radio-scale", cfg.verify_local_radio_scale_db,
                  "[dB] Scale of that disagreement in the order's factor")
      ->check(CLI::Range(0.01, 1000.0))
      ->capture_default_str();
  sub->add_option("--verify-local-radio-tolerance", cfg.verify_local_radio_tolerance_db,
                  "[dB] A disagreement within this of the best place's is not counted (a scanner's noise)")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  sub->add_option("--verify-wifi-sigma", cfg.verify_wifi_sigma_factor,
                  "Width of the Wi-Fi support kernel, in spreads of the Wi-Fi candidates")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  sub->add_option("--verify-radius", cfg.verification.search_radius_m,
                  "Scan matching searches this far around each verified candidate [m]")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  sub->add_option("--verify-displacement-weight", cfg.verification.displacement_weight_per_m,
                  "Scan matching's score loses this much per metre its pose moves from the candidate it verifies: of "
                  "two poses that match alike (doors one period apart), the nearer one wins (0 = none) [1/m]")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  sub->add_flag_callback(
      "--verify-displacement-everywhere", [&cfg] { cfg.verify_displacement_prior_fused_only = false; },
      "Apply --verify-displacement-weight in every branch, not only where the selection's LiDAR and Wi-Fi "
      "candidates agree (the fused branch)");
  sub->add_option("--verify-max-range", cfg.verification.max_range_m,
                  "Scan matching uses the query points up to this horizontal range [m]")
      ->check(CLI::Range(1.0, 1000.0))
      ->capture_default_str();
  sub->add_option("--verify-yaw-window", cfg.verification.yaw_window_deg,
                  "Scan matching searches this many degrees on each side of the descriptor's heading (and of its "
                  "opposite); 180 = every heading; a single-ring scanner takes --planar-yaw-window instead [deg]")
      ->check(CLI::Range(0.0, 180.0))
      ->capture_default_str();
  sub->add_option("--verify-yaw-step", cfg.verification.yaw_step_deg, "Scan matching's heading step [deg]")
      ->check(CLI::Range(0.05, 45.0))
      ->capture_default_str();
  sub->add_option("--verify-other-headings", cfg.verification.other_headings_weight,
                  "Also search every other heading, its score weighted by this (0 = only the descriptor's heading "
                  "and its opposite; 1 = every heading alike)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  sub->add_option("--verify-other-headings-step", cfg.verification.other_headings_step_deg,
                  "The other headings' step [deg]")
      ->check(CLI::Range(0.05, 45.0))
      ->capture_default_str();
  sub->add_option("--planar-yaw-window", cfg.planar_yaw_window_deg,
                  "For a single-ring (2-D) scanner, the yaw window instead (180 = every heading; 0 = "
                  "--verify-yaw-window) [deg]")
      ->check(CLI::Range(0.0, 180.0))
      ->capture_default_str();
  sub->add_option("--planar-yaw-step", cfg.planar_yaw_step_deg,
                  "For a single-ring scanner, the heading step instead (0 = --verify-yaw-step) [deg]")
      ->check(CLI::Range(0.0, 45.0))
      ->capture_default_str();
  sub->add_option("--planar-levels", cfg.planar_levels,
                  "For a single-ring scanner, the branch-and-bound levels instead (0 = --verify-levels; work, not "
                  "answers)")
      ->check(CLI::Range(0, 6))
      ->capture_default_str();
  sub->add_option("--verify-levels", cfg.verification.levels,
                  "Scan matching's branch-and-bound levels above the fine grid (0 = score every pose; the result is "
                  "the same, only the work differs)")
      ->check(CLI::Range(0, 6))
      ->capture_default_str();
  sub->add_option("--verify-threads", cfg.verification.threads,
                  "Threads the verification's seeds are scan-matched on (the answers do not depend on it)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  sub->add_option("--registration-threads", cfg.registration_threads,
                  "Threads the registration runs on: 2 registers an ambiguous verification's runner-up beside the "
                  "winner (the answers do not depend on it)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  sub->add_flag("--no-profile-check", sw.no_profile_check,
                "Where the LiDAR is noisy and the radio weak (or scattered), keep the candidates' order instead of "
                "checking the first of them against the noisy scan's wall distances");
  sub->add_option("--profile-check-spread", cfg.profile_check_spread_m,
                  "Also check a noisy scan whose radio is not weak but whose Wi-Fi candidates spread wider than this "
                  "[m] (0 = only where the radio is weak)")
      ->check(CLI::Range(0.0, 10000.0))
      ->capture_default_str();
  sub->add_flag("--profile-check-selection", sw.profile_check_selection,
                "The profile check re-orders the selection's first candidates (K_f) instead of the radio's (K_w)");
  sub->add_option("--profile-check-lidar-k", cfg.profile_check_lidar_k,
                  "The profile check also checks the LiDAR's first this many candidates, each unless a radio "
                  "candidate already lies within its search radius")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  sub->add_option("--profile-check-k", cfg.profile_check.k,
                  "Candidates the profile check re-orders (the radio's first, or the selection's with "
                  "--profile-check-selection)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  sub->add_option("--profile-check-radius", cfg.profile_check.search_radius_m,
                  "The profile check searches positions this far around each candidate [m]")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  sub->add_option("--profile-check-step", cfg.profile_check.search_step_m,
                  "The grid step of the positions the profile check searches [m]")
      ->check(CLI::Range(0.05, 100.0))
      ->capture_default_str();
  sub->add_option("--profile-check-range", cfg.profile_check.range_m,
                  "The profile check's map rays reach this far [m]; a ray with no wall within it reads this (0 = the "
                  "LiDAR's max range)")
      ->check(CLI::Range(0.0, 10000.0))
      ->capture_default_str();
  sub->add_option("--profile-check-off-horizon", cfg.profile_check.off_horizon_max_deg,
                  "The profile check also reads the returns up to this far off the horizon [deg], each ring against "
                  "the map's walls, floor and ceiling (at most the near-horizontal band's 5 deg: only that band)")
      ->check(CLI::Range(0.0, 89.0))
      ->capture_default_str();
  sub->add_option("--profile-check-model", sw.profile_check_model,
                  "How the profile check scores a pose: likelihood (every return's, a return read at the sensor's "
                  "min or max range as censored) or mean (each degree's mean range against its expected mean)")
      ->check(CLI::IsMember({"likelihood", "mean"}))
      ->capture_default_str();
  sub->add_option("--profile-check-rank-prior", cfg.profile_check.rank_prior,
                  "The candidates' order (the radio's) as the profile check's prior: the i-th has prior probability "
                  "(1 + i)^-this (0 = the scan's likelihood alone orders them)")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  sub->add_flag("--profile-check-scan-sigma", sw.profile_check_scan_sigma,
                "The profile check keeps the noise test's noise level instead of refitting it to the returns at the "
                "best pose it finds (the noise test reads about 0.7 of the true level off a clamped image)");
  sub->add_flag("--no-radio-answer-refine", sw.no_radio_answer_refine,
                "Where the radio alone answers a noisy scan, keep its Wi-Fi position estimate instead of moving it to "
                "the scan's most likely position nearby (the profile check within --radio-answer-refine-radius)");
  sub->add_option("--radio-answer-refine-radius", cfg.radio_answer_refine_radius_m,
                  "How far the profile check may move the radio's answer to a noisy scan [m]")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  sub->add_flag("--radio-answer-best-match", sw.radio_answer_best_match,
                "Where the radio alone answers a noisy scan (neither verified nor profile-checked), answer with its "
                "best match's fingerprint instead of the Wi-Fi position estimate");
  sub->add_flag("--no-noise-test", sw.no_noise_test, "Never discard the LiDAR candidates");
  sub->add_flag("--no-weak-test", sw.no_weak_test, "Never discard the Wi-Fi candidates");
}

void add_protocol_options(CLI::App* sub, eval::EvalConfig& cfg) {
  sub->add_option("--stride", cfg.query_stride,
                  "Every n-th Wi-Fi scan is a query (every n-th LiDAR frame in a LiDAR-only run)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_flag("--horizontal", cfg.horizontal,
                "Errors and correctness on the horizontal distance (ground truth with a poor altitude)");
  sub->add_option("--radius", cfg.correct_radius_m, "A candidate is correct within this distance [m]")
      ->capture_default_str();
  sub->add_option("--lidar-noise", cfg.lidar_noise_var,
                  "Variance of Gaussian noise added to the normalised range image of degraded queries")
      ->capture_default_str();
  sub->add_option("--noise-fraction", cfg.noise_fraction, "Fraction of queries degraded")->capture_default_str();
  sub->add_option("--seed", cfg.seed, "Seed of the degradation")->capture_default_str();
}

}  // namespace radiomap::cli
