// The pipeline and the evaluation against references: known poses of an exactly ray-cast scene, and recall /
// rank statistics computed by hand for a hand-made set of candidates.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <random>

#include "radiomap/angles.hpp"
#include "radiomap/error.hpp"
#include "radiomap/eval/eval.hpp"
#include "radiomap/eval/eval_json.hpp"
#include "radiomap/reloc/relocalizer.hpp"
#include "synthetic.hpp"

namespace radiomap {
namespace {

using namespace reloc;
using namespace eval;

using test::pose;

// Log-distance path loss from a few APs: an analytic radio map.
WifiScan radio(double x, double y) {
  const double aps[][2] = {{-10, -4}, {-4, 8}, {2, 0}, {9, -4}, {14, 8}, {5, 6}};
  WifiScan s;
  for (int i = 0; i < 6; ++i) {
    const double d = std::max(1.0, std::hypot(x - aps[i][0], y - aps[i][1]));
    ApReading r;
    r.mac = 0x0a0000000000ull + static_cast<Mac>(i);
    r.rssi_dbm = static_cast<int>(std::lround(-35.0 - 25.0 * std::log10(d)));
    s.readings.push_back(r);
  }
  return s;
}

// A map of `scene` surveyed by `model` at keyframes on a grid (yaw 0.2 x), every `point_stride`-th scan point in
// the map cloud, a fingerprint of radio() at each; the keyframe poses' yaws are off by `kf_yaw_error` [rad].
MapData survey_map(const test::Scene& scene, const LidarModel& model, std::size_t point_stride,
                   double kf_yaw_error = 0.0) {
  MapData map;
  map.lidar_model = model;
  map.extractor_name = "fourier";
  const auto ex = make_extractor("fourier", model);
  for (double x = -10; x <= 13.5; x += 1.5) {
    for (double y : {-2.0, 2.0, 6.0}) {
      const double yaw = 0.2 * x;
      const Eigen::Isometry3d T = pose(x, y, yaw);
      const LidarScan s = test::cast_scan(scene, model, x, y, yaw);
      map.keyframe_poses.push_back(pose(x, y, yaw + kf_yaw_error));
      map.descriptors.push_back(ex->extract(s));
      for (std::size_t i = 0; i < s.points.size(); i += point_stride)
        map.map_cloud.push_back(T.cast<float>() * s.points[i]);
      Fingerprint f;
      f.position_map = T.translation();
      f.readings = radio(x, y).readings;
      map.fingerprints.push_back(f);
    }
  }
  return map;
}

struct World {
  test::Scene scene;
  LidarModel model = LidarModel::vlp16_hires();
  MapData map;
  World() {
    model.azimuth_bins = 900;
    map = survey_map(scene, model, 3);
  }
  /// Keyframe i and fingerprint i observed at stamp i [s] (a stamped map, for the self-query protocols).
  void stamp_in_survey_order() {
    for (std::size_t i = 0; i < map.keyframe_poses.size(); ++i) {
      map.keyframe_stamps.push_back(static_cast<double>(i));
      map.fingerprints[i].stamp = static_cast<double>(i);
    }
  }
};

TEST(Relocalizer, FindsKnownPosesOfARayCastScene) {
  const World w;
  RelocConfig cfg;
  cfg.registration.voxel_m = 0.3;
  const Relocalizer engine(w.map, cfg);
  int correct = 0, n = 0;
  // Query poses within 0.4 m of a keyframe, headings far from the keyframes' (the yaw prior must bridge them).
  for (const auto& [x, y, yaw] : std::vector<std::tuple<double, double, double>>{
           {-7.2, -1.7, 2.0}, {0.7, 2.3, -1.0}, {5.1, 5.8, 0.3}, {11.2, -1.8, -2.8}}) {
    const Eigen::Isometry3d T_true = pose(x, y, yaw);
    const QueryResult r = engine.query(test::cast_scan(w.scene, w.model, x, y, yaw, 0.2 * kPi / 180), radio(x, y));
    ++n;
    ASSERT_TRUE(r.has_pose);
    ASSERT_FALSE(r.lidar.empty());
    ASSERT_FALSE(r.wifi.empty());
    EXPECT_FALSE(r.noise.noisy) << r.noise.variance;
    EXPECT_FALSE(r.weak.weak) << r.weak.reason;
    const double cand_err = (r.selection.candidates.front().position_map - T_true.translation()).norm();
    correct += cand_err <= 3.0;
    // The yaw prior from w is within a few degrees of the truth relative to the anchor keyframe.
    const double yaw_anchor = std::atan2(w.map.keyframe_poses[r.anchor_keyframe].linear()(1, 0),
                                         w.map.keyframe_poses[r.anchor_keyframe].linear()(0, 0));
    double d = yaw_anchor + r.yaw_prior_rad - yaw;
    d = std::atan2(std::sin(d), std::cos(d));
    EXPECT_LT(std::abs(d) * 180 / kPi, 10.0);
    if (cand_err <= 3.0) {
      EXPECT_TRUE(r.registration.converged) << r.registration.reason;
      EXPECT_LT((r.registration.T_map_robot.translation() - T_true.translation()).norm(), 0.15);
    }
    EXPECT_GT(r.time_ms.total, 0.0);
  }
  EXPECT_EQ(correct, n);
}

TEST(Relocalizer, VerificationMovesTheCandidateToTheQueryBetweenKeyframes) {
  // Queries 0.6-0.75 m from every keyframe (keyframes every 1.5 m): the selection can only name a keyframe; the
  // verification's scan match places the query itself, on its 0.2 m grid.
  const World w;
  RelocConfig with, without;
  with.run_registration = without.run_registration = false;
  without.run_verification = false;
  const Relocalizer a(w.map, with), b(w.map, without);
  for (const auto& [x, y, yaw] :
       std::vector<std::tuple<double, double, double>>{{-6.25, -1.4, 1.2}, {1.25, 2.6, -0.4}, {8.75, 5.35, 2.9}}) {
    const LidarScan scan = test::cast_scan(w.scene, w.model, x, y, yaw, 0.2 * kPi / 180);
    const QueryResult ra = a.query(scan, radio(x, y)), rb = b.query(scan, radio(x, y));
    ASSERT_TRUE(ra.verification.attempted) << ra.verification.reason;
    EXPECT_FALSE(rb.verification.attempted);
    EXPECT_EQ(rb.verification.reason, "verification disabled");
    ASSERT_FALSE(ra.selection.candidates.empty());
    const Eigen::Vector3d truth(x, y, 0);
    EXPECT_LT((ra.selection.candidates.front().position_map - truth).norm(), 0.25) << x << " " << y;
    EXPECT_GT((rb.selection.candidates.front().position_map - truth).norm(), 0.5) << x << " " << y;
    EXPECT_GE(ra.selection.candidates.front().verify_score, 0.0);
    EXPECT_EQ(rb.selection.candidates.front().verify_score, -1.0);
    // Verified candidates come first, in decreasing score (weighted by their Wi-Fi support: verify_wifi_floor).
    for (std::size_t i = 1; i < ra.verification.entries.size(); ++i)
      EXPECT_GE(ra.verification.entries[i - 1].ordered_by, ra.verification.entries[i].ordered_by);
    // The pose without registration is the verified pose, heading included.
    const double yaw_est =
        std::atan2(ra.registration.T_map_robot.linear()(1, 0), ra.registration.T_map_robot.linear()(0, 0));
    EXPECT_LT(std::abs(std::remainder(yaw_est - yaw, 2 * kPi)) * 180 / kPi, 1.0);
  }
}

TEST(Relocalizer, SaysWhyItDoesNotVerifyWithoutAMapCloud) {
  World w;
  w.map.map_cloud.clear();  // a Wi-Fi + descriptors store without a point cloud layer
  RelocConfig cfg;
  cfg.run_registration = false;
  const Relocalizer engine(w.map, cfg);
  const QueryResult r = engine.query(test::cast_scan(w.scene, w.model, 1.25, 2.6, -0.4), radio(1.25, 2.6));
  ASSERT_TRUE(r.has_pose);
  EXPECT_FALSE(r.verification.attempted);
  EXPECT_EQ(r.verification.reason, "the map has no cloud");
  EXPECT_EQ(r.selection.candidates.front().verify_score, -1.0);
}

TEST(Relocalizer, DoesNotVerifyWithANoisyScan) {
  const World w;
  RelocConfig cfg;
  cfg.run_registration = false;
  const Relocalizer engine(w.map, cfg);
  const double x = 1.25, y = 2.6, yaw = -0.4;
  RangeImage img = engine.extractor().project(test::cast_scan(w.scene, w.model, x, y, yaw));
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, std::sqrt(0.015) * w.model.max_range_m);
  for (float& v : img.range)
    if (v >= 0) v = static_cast<float>(std::clamp(v + n(rng), w.model.min_range_m, w.model.max_range_m));
  const QueryResult r = engine.query(img, range_image_points(img, w.model), radio(x, y));
  ASSERT_TRUE(r.noise.noisy) << r.noise.variance;
  EXPECT_EQ(r.selection.branch, Branch::kWifiOnly);
  EXPECT_FALSE(r.verification.attempted);
  EXPECT_NE(r.verification.reason.find("noisy"), std::string::npos) << r.verification.reason;
}

// Where the radio alone answers a scan (noisy, so not verified; a radio neither weak nor scattered, so not
// profile-checked), the answer is the Wi-Fi position estimate, as a Wi-Fi-only query's is, refined by the scan: the
// most likely of the check's grid positions within 1 m of it (the reference: the profile check of those positions
// themselves, searched no further and with no prior). Without the refinement it is the estimate itself, and the
// registration's guess is there at its nearest keyframe's height; without either, the best match's fingerprint.
TEST(Relocalizer, AnswersANoisyScanWithTheWifiPositionEstimateWhereOnlyTheRadioPlacesIt) {
  const World w;
  RelocConfig cfg;
  cfg.run_registration = false;
  cfg.profile_check_spread_m = 0.0;            // only a weak radio is checked: this one is not
  const double x = 1.75, y = 4.0, yaw = -0.4;  // between the map's rows of places
  RangeImage img = make_extractor("fourier", w.model)->project(test::cast_scan(w.scene, w.model, x, y, yaw));
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, std::sqrt(0.015) * w.model.max_range_m);
  for (float& v : img.range)
    if (v >= 0) v = static_cast<float>(std::clamp(v + n(rng), w.model.min_range_m, w.model.max_range_m));
  const std::vector<Eigen::Vector3f> pts = range_image_points(img, w.model);

  // The defaults: the estimate, refined within 1 m.
  const QueryResult r = Relocalizer(w.map, cfg).query(img, pts, radio(x, y));
  ASSERT_TRUE(r.noise.noisy) << r.noise.variance;
  ASSERT_FALSE(r.weak.weak) << r.weak.reason;
  ASSERT_EQ(r.selection.branch, Branch::kWifiOnly);
  EXPECT_FALSE(r.verification.attempted);
  ASSERT_TRUE(r.wifi_position.valid);
  const Eigen::Vector3d est = r.wifi_position.position;
  ASSERT_TRUE(r.profile_check.attempted) << r.profile_check.reason;
  ASSERT_EQ(r.profile_check.entries.size(), 1u);
  EXPECT_EQ(r.profile_check.entries[0].seed_position, est);
  EXPECT_NE(r.selection.reason.find("refined by the profile check within 1 m"), std::string::npos)
      << r.selection.reason;
  ScanMatchConfig vc = cfg.verification;
  vc.fov_deg = std::clamp(std::min(vc.fov_deg, w.model.azimuth_fov_deg), 1.0, 360.0);
  const ScanMatcher matcher(w.map.map_cloud, vc);
  ProfileCheckConfig pc = cfg.profile_check;
  pc.range_m = w.model.max_range_m;
  pc.search_radius_m = 0.0;
  pc.rank_prior = 0.0;
  const std::vector<Eigen::Vector3d> grid = {est, est + Eigen::Vector3d(1, 0, 0), est - Eigen::Vector3d(1, 0, 0),
                                             est + Eigen::Vector3d(0, 1, 0), est - Eigen::Vector3d(0, 1, 0)};
  const ProfileCheckResult ref =
      profile_check(pts, r.profile_check.scan_sigma_m, w.model.min_range_m, w.model.max_range_m, grid, matcher, pc);
  ASSERT_TRUE(ref.attempted) << ref.reason;
  const FusedCandidate& a = r.selection.candidates.at(0);
  EXPECT_TRUE(a.position_map.isApprox(ref.entries[0].position, 1e-9)) << a.position_map.transpose();
  EXPECT_NEAR(r.profile_check.entries[0].yaw_rad, ref.entries[0].yaw_rad, 1e-9);
  EXPECT_LE((a.position_map - est).norm(), 1.0 + 1e-9);
  EXPECT_EQ(a.wifi_id, r.wifi[0].fingerprint);
  EXPECT_TRUE(r.T_map_robot_guess.translation().isApprox(a.position_map, 1e-9));

  // Not refined: the estimate itself, which lies between the map's places (no fingerprint there).
  cfg.radio_answer_refine = false;
  const QueryResult u = Relocalizer(w.map, cfg).query(img, pts, radio(x, y));
  EXPECT_FALSE(u.profile_check.attempted);
  ASSERT_GE(u.selection.candidates.size(), 2u);
  const FusedCandidate& b = u.selection.candidates[0];
  EXPECT_EQ(b.position_map, est);
  for (const Fingerprint& f : w.map.fingerprints) EXPECT_GT((f.position_map - b.position_map).norm(), 1e-3);
  EXPECT_EQ(u.selection.candidates[1].position_map, w.map.fingerprints[u.wifi[1].fingerprint].position_map);
  EXPECT_NE(u.selection.reason.find("Wi-Fi position estimate"), std::string::npos) << u.selection.reason;
  // The guess (the answer without registration): the estimate's x and y, its nearest keyframe's z.
  std::size_t kf = 0;
  for (std::size_t i = 0; i < w.map.keyframe_poses.size(); ++i)
    if ((w.map.keyframe_poses[i].translation() - b.position_map).squaredNorm() <
        (w.map.keyframe_poses[kf].translation() - b.position_map).squaredNorm())
      kf = i;
  EXPECT_EQ(u.anchor_keyframe, kf);
  EXPECT_DOUBLE_EQ(u.T_map_robot_guess.translation().x(), b.position_map.x());
  EXPECT_DOUBLE_EQ(u.T_map_robot_guess.translation().y(), b.position_map.y());
  EXPECT_DOUBLE_EQ(u.T_map_robot_guess.translation().z(), w.map.keyframe_poses[kf].translation().z());

  // Neither: the best match's fingerprint and its keyframe's pose.
  cfg.radio_answer_at_wifi_position = false;
  cfg.radio_answer_refine = true;  // acts on the estimate only
  const QueryResult c = Relocalizer(w.map, cfg).query(img, pts, radio(x, y));
  EXPECT_FALSE(c.profile_check.attempted);
  ASSERT_FALSE(c.selection.candidates.empty());
  EXPECT_EQ(c.selection.candidates[0].position_map, w.map.fingerprints[c.wifi[0].fingerprint].position_map);
  EXPECT_TRUE(c.T_map_robot_guess.translation().isApprox(w.map.keyframe_poses[c.anchor_keyframe].translation()));
  // A refinement reach that is not a distance is refused.
  cfg.radio_answer_at_wifi_position = true;
  cfg.radio_answer_refine_radius_m = -1.0;
  EXPECT_THROW(Relocalizer(w.map, cfg), UsageError);
}

// A noisy scan with a weak radio (two APs heard): both lists are flagged, and the profile check orders the radio's
// first candidates (and here the LiDAR's first 3) by the scan's wall distances; off, the ranked union's order stands.
// The range image of a scan from (x, y, yaw) with the noise protocol's Gaussian (variance 0.015 of the normalised
// range, clamped to the sensor's range; fixed seed).
RangeImage noisy_image(const World& w, double x, double y, double yaw) {
  RangeImage img = make_extractor("fourier", w.model)->project(test::cast_scan(w.scene, w.model, x, y, yaw));
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, std::sqrt(0.015) * w.model.max_range_m);
  for (float& v : img.range)
    if (v >= 0) v = static_cast<float>(std::clamp(v + n(rng), w.model.min_range_m, w.model.max_range_m));
  return img;
}

TEST(Relocalizer, ChecksTheProfileOfANoisyScanWhereTheRadioIsWeak) {
  const World w;
  RelocConfig cfg;
  cfg.run_registration = false;
  const double x = 1.25, y = 2.6, yaw = -0.4;
  const RangeImage img = noisy_image(w, x, y, yaw);
  WifiScan two = radio(x, y);
  two.readings.resize(2);
  // In this room the noisy scan's descriptor still ranks keyframes near the truth first, and the two APs heard
  // place it along a contour: the LiDAR's first 3 join the radio's first 10 (not the default: on the example
  // sites a noisy descriptor places few queries, evaluation.md).
  cfg.profile_check_lidar_k = 3;
  const Relocalizer engine(w.map, cfg);
  const QueryResult r = engine.query(img, range_image_points(img, w.model), two);
  ASSERT_TRUE(r.noise.noisy);
  ASSERT_TRUE(r.weak.weak);
  ASSERT_EQ(r.selection.branch, Branch::kUnionFallback);
  ASSERT_TRUE(r.profile_check.attempted) << r.profile_check.reason;
  // The candidates checked are the radio's first k (K_w) at their fingerprints' positions, then the LiDAR's first
  // profile_check_lidar_k (K_l) not within the search radius of one already listed; behind them K_f goes on
  // without them.
  std::vector<Eigen::Vector3d> expected;
  std::vector<std::pair<long, long>> ranks;  // (wifi_rank, lidar_rank)
  for (std::size_t j = 0; j < r.wifi.size() && j < cfg.profile_check.k; ++j) {
    expected.push_back(r.wifi[j].position_map);
    ranks.emplace_back(static_cast<long>(j), -1);
  }
  for (std::size_t j = 0; j < r.lidar.size() && j < cfg.profile_check_lidar_k; ++j) {
    bool near = false;
    for (const auto& p : expected)
      near = near || (p - r.lidar[j].position_map).head<2>().norm() <= cfg.profile_check.search_radius_m;
    if (near) continue;
    expected.push_back(r.lidar[j].position_map);
    ranks.emplace_back(-1, static_cast<long>(j));
  }
  ASSERT_GT(expected.size(), std::min(cfg.profile_check.k, r.wifi.size()));  // a LiDAR candidate joined
  ASSERT_EQ(r.profile_check.entries.size(), expected.size());
  for (const auto& e : r.profile_check.entries) EXPECT_EQ(e.seed_position, expected[e.input_rank]) << e.input_rank;
  const std::size_t n_checked = r.profile_check.entries.size();
  for (std::size_t i = 0; i < r.selection.candidates.size(); ++i) {
    const auto& c = r.selection.candidates[i];
    if (i < n_checked) {
      EXPECT_EQ(std::make_pair(c.wifi_rank, c.lidar_rank), ranks[r.profile_check.entries[i].input_rank]) << i;
      continue;
    }
    for (const auto& [wr, lr] : ranks)
      EXPECT_FALSE((wr >= 0 && c.wifi_rank == wr) || (lr >= 0 && c.lidar_rank == lr)) << i << " listed twice";
  }
  // The check starts from the noise test's level (read off the clamped image: about 0.78 of the true one here) and
  // refits it to the returns: within 5 % of the 12.2 m the scan was degraded with.
  EXPECT_NEAR(r.profile_check.scan_sigma_m, std::sqrt(r.noise.variance) * w.model.max_range_m, 1e-9);
  const double sigma_true = std::sqrt(0.015) * w.model.max_range_m;
  EXPECT_LT(r.profile_check.scan_sigma_m, 0.85 * sigma_true);
  EXPECT_NEAR(r.profile_check.sigma_m, sigma_true, 0.05 * sigma_true);
  const Eigen::Vector3d truth(x, y, 0);
  EXPECT_LT((r.selection.candidates.front().position_map - truth).head<2>().norm(), 1.5);
  EXPECT_EQ(r.selection.candidates.front().position_map, r.profile_check.entries.front().position);
  EXPECT_LT(std::abs(std::remainder(r.T_map_robot_guess.linear().eulerAngles(0, 1, 2).z() - yaw, 2 * kPi)),
            5.0 * kPi / 180);
  // The default, the radio's first k alone.
  {
    RelocConfig w_cfg = cfg;
    w_cfg.profile_check_lidar_k = 0;
    const QueryResult a = Relocalizer(w.map, w_cfg).query(img, range_image_points(img, w.model), two);
    ASSERT_TRUE(a.profile_check.attempted);
    ASSERT_EQ(a.profile_check.entries.size(), std::min(cfg.profile_check.k, a.wifi.size()));
    for (const auto& e : a.profile_check.entries) EXPECT_EQ(e.seed_position, a.wifi[e.input_rank].position_map);
  }
  // K_f's first k instead (profile_check_wifi_candidates off): the union's places are checked, the rest follow.
  {
    RelocConfig sel_cfg = cfg;
    sel_cfg.profile_check_wifi_candidates = false;
    const Relocalizer by_sel(w.map, sel_cfg);
    const QueryResult s = by_sel.query(img, range_image_points(img, w.model), two);
    const SelectionResult union_order = by_sel.reselect(s, true, true);
    ASSERT_TRUE(s.profile_check.attempted);
    ASSERT_EQ(s.profile_check.entries.size(), std::min(cfg.profile_check.k, union_order.candidates.size()));
    for (const auto& e : s.profile_check.entries)
      EXPECT_EQ(e.seed_position, union_order.candidates[e.input_rank].position_map) << e.input_rank;
    EXPECT_EQ(s.selection.candidates.size(), union_order.candidates.size());
  }
  // Off: the ranked union's own order, whose first candidate is elsewhere.
  cfg.run_profile_check = false;
  const QueryResult off = Relocalizer(w.map, cfg).query(img, range_image_points(img, w.model), two);
  EXPECT_FALSE(off.profile_check.attempted);
  EXPECT_NE(off.profile_check.reason.find("disabled"), std::string::npos);
  const SelectionResult plain = engine.reselect(r, true, true);
  ASSERT_FALSE(plain.candidates.empty());
  EXPECT_EQ(off.selection.candidates.front().position_map, plain.candidates.front().position_map);
  EXPECT_GT((plain.candidates.front().position_map - truth).head<2>().norm(), 3.0);
  // A radio that is not weak (nor scattered): its candidates are not checked; its answer, the Wi-Fi position
  // estimate, is only refined (one entry, seeded there).
  const QueryResult nw = engine.query(img, range_image_points(img, w.model), radio(x, y));
  ASSERT_EQ(nw.selection.branch, Branch::kWifiOnly);
  ASSERT_TRUE(nw.profile_check.attempted);
  ASSERT_EQ(nw.profile_check.entries.size(), 1u);
  EXPECT_EQ(nw.profile_check.entries[0].seed_position, nw.wifi_position.position);
  // query.json carries the check, and reads back to the same document.
  const std::string text = query_to_json(r);
  const QueryRecord q = read_query_json(text, "query.json");
  ASSERT_TRUE(q.profile_check);
  EXPECT_TRUE(q.profile_check->attempted);
  ASSERT_EQ(q.profile_check->entries.size(), r.profile_check.entries.size());
  EXPECT_EQ(q.profile_check->entries.front().input_rank, r.profile_check.entries.front().input_rank);
  EXPECT_NEAR(q.profile_check->entries.front().yaw_deg, rad_to_deg(r.profile_check.entries.front().yaw_rad), 1e-9);
  EXPECT_EQ(write_query_json(q), text);
  EXPECT_FALSE(read_query_json(query_to_json(off), "off.json").profile_check->attempted);
}

// Where the radio is not weak but scattered (its Wi-Fi candidates further apart than profile_check_spread_m), a noisy
// scan is checked too. Reference: the spread computed here from the query's K_w (the median distance of candidates
// 2..5 from the first); a threshold just below it checks, just above it or 0 does not.
TEST(Relocalizer, ChecksTheProfileOfANoisyScanWhereTheRadioIsScattered) {
  const World w;
  const double x = 1.25, y = 2.6, yaw = -0.4;
  const RangeImage img = noisy_image(w, x, y, yaw);
  RelocConfig cfg;
  cfg.run_registration = false;
  cfg.profile_check_spread_m = 0.0;
  cfg.radio_answer_refine = false;  // what checks the radio's candidates, not what refines its answer
  const QueryResult plain = Relocalizer(w.map, cfg).query(img, range_image_points(img, w.model), radio(x, y));
  ASSERT_TRUE(plain.noise.noisy);
  ASSERT_FALSE(plain.weak.weak);
  EXPECT_FALSE(plain.profile_check.attempted);
  ASSERT_GE(plain.wifi.size(), 5u);
  std::vector<double> d;
  for (std::size_t i = 1; i < 5; ++i) d.push_back((plain.wifi[i].position_map - plain.wifi[0].position_map).norm());
  std::sort(d.begin(), d.end());
  const double spread = 0.5 * (d[1] + d[2]);
  ASSERT_GT(spread, 0.1);
  for (const double t : {spread - 0.01, spread + 0.01}) {
    cfg.profile_check_spread_m = t;
    const Relocalizer engine(w.map, cfg);
    const QueryResult r = engine.query(img, range_image_points(img, w.model), radio(x, y));
    EXPECT_EQ(r.profile_check.attempted, t < spread) << t << " against " << spread;
    // The "no noise test" re-run keeps the scan (not noisy): never checked; reselect with the flags checks alike.
    EXPECT_FALSE(engine.reselect(r, img, radio(x, y), false, false).candidates.empty());
    if (t < spread) {
      EXPECT_EQ(r.selection.candidates.front().position_map, r.profile_check.entries.front().position);
      EXPECT_EQ(engine.reselect(r, img, radio(x, y), true, false).candidates.front().position_map,
                r.selection.candidates.front().position_map);
    }
  }
}

TEST(VerticalSurfacePoints, DropsTheFloorAndCeilingAndKeepsTheWalls) {
  // Reference: which surface of the analytic scene each back-projected pixel lies on.
  const World w;
  const auto ex = make_extractor("fourier", w.model);
  const RangeImage img = ex->project(test::cast_scan(w.scene, w.model, 1.3, 2.1, 0.4));
  const auto all = range_image_points(img, w.model);
  const auto kept = vertical_surface_points(img, w.model);
  auto on_flat = [&](const Eigen::Vector3f& p) {  // sensor at z = 0: floor -1.2, ceiling 2.8
    return std::abs(p.z() - w.scene.floor_z) < 0.005 || std::abs(p.z() - w.scene.ceil_z) < 0.005;
  };
  std::size_t flat_all = 0, flat_kept = 0;
  for (const auto& p : all) flat_all += on_flat(p);
  for (const auto& p : kept) flat_kept += on_flat(p);
  const std::size_t walls_all = all.size() - flat_all, walls_kept = kept.size() - flat_kept;
  ASSERT_GT(flat_all, 1000u);
  // Kept floor pixels are boundary ones: the lowest ring's, where the ring above already meets a wall.
  EXPECT_LT(static_cast<double>(flat_kept), 0.05 * flat_all) << flat_kept << " of " << flat_all;
  EXPECT_GT(static_cast<double>(walls_kept), 0.95 * walls_all) << walls_kept << " of " << walls_all;
  // A single-ring image has no ring neighbours: every pixel stays.
  const LidarModel planar = LidarModel::planar(180, 180, 80);
  const RangeImage one = make_extractor("fourier", planar)->project(test::cast_scan(w.scene, planar, 1.3, 2.1, 0.4));
  EXPECT_EQ(vertical_surface_points(one, planar).size(), range_image_points(one, planar).size());
}

TEST(Relocalizer, RejectsMisalignedMapData) {
  World w;
  w.map.descriptors.pop_back();
  EXPECT_THROW({ const Relocalizer e(w.map, RelocConfig{}); }, UsageError);
}

// The local radio term's scale, cap and tolerance are refused when they would make its factor NaN or its
// disagreement throw mid-query; with the term off they are not read.
TEST(Relocalizer, RejectsALocalRadioTermThatCannotBeComputed) {
  const World w;
  for (const auto& set : std::vector<std::function<void(RelocConfig&)>>{
           [](RelocConfig& c) { c.verify_local_radio_scale_db = 0.0; },
           [](RelocConfig& c) { c.verify_local_radio_cap_db = -1.0; },
           [](RelocConfig& c) { c.verify_local_radio_tolerance_db = -0.5; },
           [](RelocConfig& c) { c.verify_local_radio_scale_db = std::nan(""); }}) {
    RelocConfig cfg;
    set(cfg);
    EXPECT_THROW({ const Relocalizer e(w.map, cfg); }, UsageError);
    cfg.verify_local_radio_floor = 1.0;
    EXPECT_NO_THROW({ const Relocalizer e(w.map, cfg); });
  }
}

// Queries at the origin with LiDAR candidates at the distances `d` [m] (query i, rank j), correct within 3 m; the
// queries numbered in `off_map` have no map place near them.
EvalResult hand_made_evaluation(const std::vector<std::vector<double>>& d, int max_rank,
                                const std::vector<std::size_t>& off_map = {}) {
  EvalResult r;
  r.config.max_rank = max_rank;
  r.config.correct_radius_m = 3.0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    EvalQuery q;
    q.on_map = std::find(off_map.begin(), off_map.end(), i) == off_map.end();
    for (double e : d[i]) {
      LidarCandidate c;
      c.position_map = Eigen::Vector3d(e, 0, 0);
      q.result.lidar.push_back(c);
    }
    r.queries.push_back(q);
  }
  summarize(r);
  return r;
}

TEST(Eval, RecallAndRankErrorsMatchAHandComputation) {
  // Three queries at the origin. LiDAR candidates at distances: q0 {1, 10}, q1 {10, 2}, q2 {10, 20}.
  const EvalResult r = hand_made_evaluation({{1, 10}, {10, 2}, {10, 20}}, 3);
  const ModeStats& s = r.modes.at("lidar");
  ASSERT_EQ(s.recall_at.size(), 3u);
  EXPECT_DOUBLE_EQ(s.recall_at[0], 1.0 / 3);
  EXPECT_DOUBLE_EQ(s.recall_at[1], 2.0 / 3);
  EXPECT_DOUBLE_EQ(s.recall_at[2], 2.0 / 3);
  EXPECT_DOUBLE_EQ(s.rank_error[0].mean, 7.0);
  EXPECT_DOUBLE_EQ(s.rank_error[0].min, 1.0);
  EXPECT_DOUBLE_EQ(s.rank_error[0].max, 10.0);
  EXPECT_NEAR(s.rank_error[0].std, std::sqrt((36.0 + 9 + 9) / 3), 1e-12);
  EXPECT_DOUBLE_EQ(s.median_error_m, 10.0);
  EXPECT_DOUBLE_EQ(s.rank_error[1].mean, 32.0 / 3);
  EXPECT_EQ(s.rank_error[2].count, 0u);
  EXPECT_DOUBLE_EQ(r.modes.at("wifi").top1_recall, 0.0);
}

// Recall is over the queries that have a right answer: a query off the map (no map place within the radius) is left
// out of recall@N and counted as a miss in top1_recall_all; the errors are over every query. Hand-computed: LiDAR
// candidates at q0 {1, 10}, q1 {10, 2}, q2 {10, 20}, and q3 {1} off the map (right by chance, as a verified pose
// moved towards an unmapped place can be).
TEST(Eval, RecallLeavesOutTheQueriesOffTheMap) {
  const EvalResult r = hand_made_evaluation({{1, 10}, {10, 2}, {10, 20}, {1}}, 2, {3});
  const ModeStats& s = r.modes.at("lidar");
  EXPECT_EQ(r.off_map_queries, 1u);
  EXPECT_DOUBLE_EQ(s.recall_at[0], 1.0 / 3);
  EXPECT_DOUBLE_EQ(s.recall_at[1], 2.0 / 3);
  EXPECT_DOUBLE_EQ(s.top1_recall, 1.0 / 3);
  EXPECT_DOUBLE_EQ(s.top1_recall_all, 2.0 / 4);
  EXPECT_DOUBLE_EQ(s.mean_error_m, (1.0 + 10 + 10 + 1) / 4);  // the errors: every query
  EXPECT_EQ(s.rank_error[0].count, 4u);
  EXPECT_NE(eval_table_markdown(r).find("1 of them off the map"), std::string::npos) << eval_table_markdown(r);
}

// Whether a query is on the map is measured against the map the query is answered with: the nearest keyframe or
// fingerprint (before its map_before_stamp) to the ground truth, against the analytic distance on the survey grid.
TEST(Eval, AQueryFarFromEveryMapPlaceIsOffTheMap) {
  World w;
  w.stamp_in_survey_order();
  EvalConfig cfg;
  cfg.reloc.run_registration = false;
  const Relocalizer engine(w.map, cfg.reloc);
  std::vector<EvalInput> in;
  // The same scan, from (0, 1); its ground truth at (0, 1), at (0, 30) (24 m beyond the grid's last row), and at
  // (0, 1) against the map before stamp 3 (the grid's first column only: x = -10, y = -2, 2, 6).
  for (const auto& [y_gt, before] :
       std::vector<std::pair<double, double>>{{1.0, std::numeric_limits<double>::infinity()},
                                              {30.0, std::numeric_limits<double>::infinity()},
                                              {1.0, 3.0}}) {
    EvalInput e;
    e.index = in.size();
    e.scan = test::cast_scan(w.scene, w.model, 0.0, 1.0, 0.0);
    e.wifi = radio(0.0, 1.0);
    e.T_map_robot_gt = pose(0.0, y_gt, 0.0);
    e.map_before_stamp = before;
    in.push_back(e);
  }
  const EvalResult r = evaluate_queries(engine, in, cfg);
  ASSERT_EQ(r.queries.size(), 3u);
  EXPECT_NEAR(r.queries[0].nearest_place_m, std::hypot(0.5, 1.0), 1e-9);  // x = 0.5 on the 1.5 m grid, y = 2
  EXPECT_TRUE(r.queries[0].on_map);
  EXPECT_NEAR(r.queries[1].nearest_place_m, std::hypot(0.5, 24.0), 1e-9);
  EXPECT_FALSE(r.queries[1].on_map);
  EXPECT_NEAR(r.queries[2].nearest_place_m, std::hypot(10.0, 1.0), 1e-9);
  EXPECT_FALSE(r.queries[2].on_map);
  EXPECT_EQ(r.off_map_queries, 2u);
  const auto j = nlohmann::json::parse(eval_to_json(r));
  EXPECT_EQ(j["off_map_queries"], 2);
  EXPECT_EQ(j["queries"][1]["on_map"], false);
  EXPECT_NEAR(j["queries"][1]["nearest_place_m"].get<double>(), std::hypot(0.5, 24.0), 1e-9);
  // Recall over the one query on the map: the first query, whose scan is its own ground truth's.
  EXPECT_DOUBLE_EQ(r.modes.at("lidar").top1_recall, 1.0);
  EXPECT_DOUBLE_EQ(r.modes.at("lidar").top1_recall_all, 1.0 / 3);
}

TEST(Eval, EvaluatesPlainQueriesAndWritesTheDocuments) {
  const World w;
  EvalConfig cfg;
  cfg.reloc.run_registration = false;
  cfg.reloc.report_k = 25;
  const Relocalizer engine(w.map, cfg.reloc);
  std::vector<EvalInput> in;
  for (int i = 0; i < 4; ++i) {
    EvalInput e;
    e.index = static_cast<std::size_t>(i);
    const double x = -8.0 + 5.5 * i, y = 1.0, yaw = 0.7 * i;
    e.scan = test::cast_scan(w.scene, w.model, x, y, yaw);
    e.wifi = radio(x, y);
    e.T_map_robot_gt = pose(x, y, yaw);
    in.push_back(e);
  }
  cfg.noise_fraction = 0.5;
  cfg.lidar_noise_var = 0.015;
  const EvalResult r = evaluate_queries(engine, in, cfg);
  EXPECT_EQ(r.num_queries, 4u);
  int degraded = 0;
  for (const auto& q : r.queries) {
    degraded += q.degraded;
    if (q.degraded) {
      EXPECT_TRUE(q.result.noise.noisy) << q.result.noise.variance;  // 0.015 on the normalised image is flagged
      EXPECT_EQ(q.result.selection.branch, Branch::kWifiOnly);
    } else {
      EXPECT_FALSE(q.result.noise.noisy) << q.result.noise.variance;
    }
  }
  EXPECT_GT(degraded, 0);
  EXPECT_EQ(r.modes.at("fused").recall_at.size(), 25u);
  // Same inputs + seed -> the same degraded set and identical JSON except the timing fields.
  const EvalResult r2 = evaluate_queries(engine, in, cfg);
  for (std::size_t i = 0; i < r.queries.size(); ++i) EXPECT_EQ(r.queries[i].degraded, r2.queries[i].degraded);
  auto strip = [](nlohmann::json j) {
    j.erase("timing_ms");
    for (auto& q : j["queries"]) {
      q.erase("time_ms");
      q.erase("stage_time_ms");
    }
    return j;
  };
  EXPECT_EQ(strip(nlohmann::json::parse(eval_to_json(r))), strip(nlohmann::json::parse(eval_to_json(r2))));
  const auto j = nlohmann::json::parse(eval_to_json(r));
  for (const char* k :
       {"store", "queries_dir", "num_queries", "config", "modes", "registration", "timing_ms", "queries"})
    EXPECT_TRUE(j.contains(k)) << k;
  for (const char* m : {"lidar", "wifi", "fused"}) {
    EXPECT_EQ(j["modes"][m]["recall_at"].size(), 25u);
    EXPECT_EQ(j["modes"][m]["rank_error"][0]["rank"], 1);
  }
  EXPECT_EQ(j["queries"][0]["fused"].count("branch"), 1u);
  EXPECT_EQ(j["queries"][0]["registration"]["T_map_robot"].size(), 16u);
  const std::string out = std::string(RADIOMAP_BINARY_DIR) + "/test-engine-eval-out";
  std::filesystem::remove_all(out);
  write_eval_outputs(r, out);
  for (const char* f : {"eval.json", "eval.csv", "table.md"}) EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f;
  std::filesystem::remove_all(out);
}

// The map as it was before a stamp (the self-query protocols): the LiDAR candidates are exactly the nearest among
// the keyframes recorded before it (the reference: an exhaustive search over those keyframes alone), the Wi-Fi
// candidates only fingerprints recorded before it; a map cloud without stamps is not verified against.
TEST(Relocalizer, AnswersFromTheMapAsItWasBeforeAStamp) {
  World w;
  w.stamp_in_survey_order();
  RelocConfig cfg;
  cfg.report_k = 8;
  cfg.run_registration = false;
  const Relocalizer engine(w.map, cfg);
  const LidarScan s = test::cast_scan(w.scene, w.model, 7.0, 2.5, 1.0);
  QueryOptions opt;
  opt.map_before_stamp = 20.0;  // keyframes 0..19
  const QueryResult r = engine.query(s, radio(7.0, 2.5), opt);
  // The reference: the tree's order over those 20 alone, its head (the default two-stage fourier: its first 80,
  // here all 20) re-ranked by compare().
  std::vector<DescriptorVector> allowed;
  for (std::size_t i = 0; i < 20; ++i) allowed.push_back(w.map.descriptors[i].q);
  const auto ex = make_extractor(w.map.extractor_name, w.model, w.map.extractor_params_json);
  ASSERT_GE(ex->rerank_candidates(), 20u);
  const auto tree = brute_force_knn(allowed, r.descriptor.q, 20);
  std::vector<std::pair<double, std::size_t>> ref;
  for (const auto& t : tree) ref.push_back({ex->compare(w.map.descriptors[t.index], r.descriptor).distance, t.index});
  std::stable_sort(ref.begin(), ref.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  ref.resize(8);
  ASSERT_EQ(r.lidar.size(), ref.size());
  for (std::size_t k = 0; k < ref.size(); ++k) EXPECT_EQ(r.lidar[k].keyframe, ref[k].second) << k;
  ASSERT_FALSE(r.wifi.empty());
  for (const auto& c : r.wifi) EXPECT_LT(c.fingerprint, 20u);
  for (const auto& c : r.selection.candidates)  // keyframes 0..19 lie at x <= -1 m
    EXPECT_LE(c.position_map.x(), w.map.keyframe_poses[19].translation().x() + 1e-9);
  EXPECT_NE(r.verification.reason.find("no stamps"), std::string::npos) << r.verification.reason;
  // Without a bound: the whole map (keyframes past 19 exist near the query, x = 6.5 .. 8).
  const QueryResult all = engine.query(s, radio(7.0, 2.5));
  bool later = false;
  for (const auto& c : all.lidar) later = later || c.keyframe >= 20;
  EXPECT_TRUE(later);
}

// The Wi-Fi support against its formula evaluated by hand: candidates at distances 0, 2 and 4 m (weights 1, 1/2, 1/3).
TEST(WifiSupport, IsTheRankWeightedKernelOfTheCandidates) {
  std::vector<WifiCandidate> w(3);
  w[0].position_map = {10, 0, 0};
  w[1].position_map = {10, 2, 5};  // 5 m higher: the horizontal distance counts
  w[2].position_map = {6, 0, 0};
  const Eigen::Vector3d p(10, 0, 0);
  const double s = 2.0;
  const double e1 = std::exp(-4.0 / 8.0), e2 = std::exp(-16.0 / 8.0);
  EXPECT_NEAR(wifi_support(p, w, 3, s), (1.0 + 0.5 * e1 + e2 / 3.0) / (1.0 + 0.5 + 1.0 / 3.0), 1e-12);
  EXPECT_NEAR(wifi_support(p, w, 2, s), (1.0 + 0.5 * e1) / 1.5, 1e-12);  // only the first k
  EXPECT_NEAR(wifi_support(Eigen::Vector3d(500, 0, 0), w, 3, s), 0.0, 1e-12);
  EXPECT_EQ(wifi_support(p, {}, 3, s), 0.0);
  EXPECT_THROW(wifi_support(p, w, 3, 0.0), UsageError);
}

// A Wi-Fi scan from 11 m away leads the selection to the wrong end of the room; the extra LiDAR seeds
// (verify_extra_k) get the query's own place scan-matched, and it wins. Without them the answer stays wrong.
TEST(Relocalizer, ExtraSeedsVerifyAPlaceTheSelectionLeftOut) {
  const World w;
  RelocConfig base;
  base.run_registration = false;
  base.use_weak_test = false;
  base.verify_extra_k = 0;
  base.verify_wifi_floor = 1.0;  // by scan-match score alone: the extra seeds alone make the difference
  base.verify_k = 1;             // one seed, searched 1.5 m around: the selection's first place decides without extras
  base.verification.search_radius_m = 1.5;
  RelocConfig extra = base;
  extra.verify_extra_k = 3;
  extra.verify_extra_sep_m = 1.0;
  const Relocalizer a(w.map, base), b(w.map, extra);
  int fixed = 0;
  for (const auto& [x, y, yaw] :
       std::vector<std::tuple<double, double, double>>{{-6.25, -1.4, 1.2}, {8.75, 5.35, 2.9}, {-0.25, -1.6, 0.3}}) {
    const LidarScan scan = test::cast_scan(w.scene, w.model, x, y, yaw, 0.2 * kPi / 180);
    const WifiScan wrong = radio(x > 0 ? x - 11.0 : x + 11.0, y);
    const QueryResult ra = a.query(scan, wrong), rb = b.query(scan, wrong);
    ASSERT_TRUE(rb.verification.attempted) << rb.verification.reason;
    const Eigen::Vector3d truth(x, y, 0);
    // The seeds without extras are the selection's first verify_k; with extras, more, each marked.
    std::size_t extras = 0;
    for (const auto& e : rb.verification.entries) extras += e.extra;
    for (const auto& e : ra.verification.entries) EXPECT_FALSE(e.extra);
    EXPECT_GT(extras, 0u);
    const double err_a = (ra.selection.candidates.front().position_map - truth).head<2>().norm();
    const double err_b = (rb.selection.candidates.front().position_map - truth).head<2>().norm();
    EXPECT_LT(err_b, 0.3) << x << " " << y;
    fixed += err_a > 3.0 && err_b < 0.3;
  }
  EXPECT_GE(fixed, 1);  // the misleading Wi-Fi misplaced at least one query without the extra seeds
}

// The displacement prior (verification.displacement_weight_per_m) acts where the selection's LiDAR and Wi-Fi
// candidates agreed (the fused branch) and, unless verify_displacement_prior_fused_only is off, nowhere else: a
// query without Wi-Fi (the lidar_only branch) is verified as with no prior, to the bit. The reference: the same
// engine without the prior; a strong prior (1 per m) holds each seed's pose nearer the seed than without it.
TEST(Relocalizer, TheDisplacementPriorActsInTheFusedBranchOnly) {
  const World w;
  RelocConfig none;
  none.run_registration = false;
  none.verification.displacement_weight_per_m = 0.0;
  RelocConfig strong = none;
  strong.verification.displacement_weight_per_m = 1.0;
  RelocConfig everywhere = strong;
  everywhere.verify_displacement_prior_fused_only = false;
  const Relocalizer a(w.map, none), b(w.map, strong), c(w.map, everywhere);
  auto moved = [](const QueryResult& r) {  // [m] the verified poses' total distance from their seeds
    double sum = 0.0;
    for (const auto& e : r.verification.entries)
      sum += (e.match.T_map_robot.translation() - e.seed_position).head<2>().norm();
    return sum;
  };
  const LidarScan s = test::cast_scan(w.scene, w.model, 2.5, 5.0, 0.4);
  const QueryResult la = a.query(s, WifiScan{}), lb = b.query(s, WifiScan{}), lc = c.query(s, WifiScan{});
  ASSERT_EQ(lb.selection.branch, Branch::kLidarOnly);
  ASSERT_TRUE(la.verification.attempted && lb.verification.attempted && lc.verification.attempted);
  ASSERT_EQ(la.verification.entries.size(), lb.verification.entries.size());
  for (std::size_t i = 0; i < la.verification.entries.size(); ++i) {
    EXPECT_EQ(lb.verification.entries[i].match.score, la.verification.entries[i].match.score) << i;
    EXPECT_TRUE(
        lb.verification.entries[i].match.T_map_robot.isApprox(la.verification.entries[i].match.T_map_robot, 0.0));
  }
  EXPECT_GT(moved(la), 0.5);        // the seeds do move without the prior...
  EXPECT_LT(moved(lc), moved(la));  // ...and less with it, where it applies
  const QueryResult fa = a.query(s, radio(2.5, 5.0)), fb = b.query(s, radio(2.5, 5.0));
  ASSERT_EQ(fb.selection.branch, Branch::kFused);
  ASSERT_TRUE(fa.verification.attempted && fb.verification.attempted);
  EXPECT_GT(moved(fa), 0.5);
  EXPECT_LT(moved(fb), moved(fa));
}

// registration_threads: the runner-up of an ambiguous verification registered on a second thread beside the winner
// gives what registering them one after the other gives (the reference: 1 thread), query for query. Every
// verification with two entries is made ambiguous (margin 1), so the runner-up is registered wherever the winner
// converged.
TEST(Relocalizer, RegisteringTheRunnerUpOnASecondThreadGivesTheAnswersOfOne) {
  const World w;
  RelocConfig one;
  one.ambiguity_margin = 1.0;
  one.registration_threads = 1;
  RelocConfig two = one;
  two.registration_threads = 2;
  const Relocalizer a(w.map, one), b(w.map, two);
  int runner_ups = 0;
  for (const auto& [x, y, yaw] : std::vector<std::tuple<double, double, double>>{
           {2.5, 5.0, 0.4}, {-6.25, -1.4, 1.2}, {8.75, 5.35, 2.9}, {-0.25, -1.6, 0.3}, {4.0, -2.0, -1.0}}) {
    const LidarScan s = test::cast_scan(w.scene, w.model, x, y, yaw);
    const QueryResult ra = a.query(s, radio(x, y)), rb = b.query(s, radio(x, y));
    EXPECT_EQ(rb.registration.converged, ra.registration.converged) << x << " " << y;
    EXPECT_EQ(rb.registration.reason, ra.registration.reason);
    EXPECT_TRUE(rb.registration.T_map_robot.isApprox(ra.registration.T_map_robot, 0.0));
    EXPECT_EQ(rb.runner_up_registration.attempted, ra.runner_up_registration.attempted);
    EXPECT_EQ(rb.runner_up_registration.fitness_m2, ra.runner_up_registration.fitness_m2);
    EXPECT_TRUE(rb.runner_up_registration.T_map_robot.isApprox(ra.runner_up_registration.T_map_robot, 0.0));
    runner_ups += ra.runner_up_registration.attempted;
  }
  EXPECT_GE(runner_ups, 2);  // not a trivial comparison: runner-ups were registered
}

// verify_k_no_radio: a query without Wi-Fi (K_f = K_l) verifies that many candidates, one with Wi-Fi verify_k.
TEST(Relocalizer, VerifiesMoreCandidatesWhenOnlyTheLidarListIsLeft) {
  const World w;
  RelocConfig cfg;
  cfg.run_registration = false;
  cfg.verify_k = 2;
  cfg.verify_k_lidar_only = 4;  // a weak radio's lidar_only branch (not this query: it has none)
  cfg.verify_k_no_radio = 6;
  cfg.verify_extra_k = 0;
  cfg.verify_cover_no_radio_m = 0.0;       // no covering seeds: only K_f's
  cfg.verification.search_radius_m = 0.5;  // windows that do not overlap: no verified candidate is merged away
  const Relocalizer engine(w.map, cfg);
  const LidarScan s = test::cast_scan(w.scene, w.model, 2.5, 5.0, 0.4);
  const QueryResult l = engine.query(s, WifiScan{});
  ASSERT_EQ(l.selection.branch, Branch::kLidarOnly);
  ASSERT_GE(l.selection.candidates.size(), 6u);
  std::size_t max_rank = 0;
  for (const auto& e : l.verification.entries) max_rank = std::max(max_rank, e.selection_rank);
  EXPECT_EQ(max_rank, 5u);  // seeds 0..5 were matched (one may have merged into a better one)
  EXPECT_GE(l.verification.entries.size(), 5u);
  const QueryResult f = engine.query(s, radio(2.5, 5.0));
  ASSERT_EQ(f.selection.branch, Branch::kFused);
  EXPECT_LE(f.verification.entries.size(), 2u);
  for (const auto& e : f.verification.entries) EXPECT_LT(e.selection_rank, 2u);
  // A weak radio (two APs heard: fewer than min_aps) leaves K_l alone too, with Wi-Fi candidates: verify_k_lidar_only.
  WifiScan two = radio(2.5, 5.0);
  two.readings.resize(2);
  const QueryResult weak = engine.query(s, two);
  ASSERT_EQ(weak.selection.branch, Branch::kLidarOnly) << weak.selection.reason;
  ASSERT_FALSE(weak.wifi.empty());
  max_rank = 0;
  for (const auto& e : weak.verification.entries) max_rank = std::max(max_rank, e.selection_rank);
  EXPECT_EQ(max_rank, 3u);
  // verify_k_no_radio = 0 falls back on verify_k_lidar_only.
  cfg.verify_k_no_radio = 0;
  const QueryResult l0 = Relocalizer(w.map, cfg).query(s, WifiScan{});
  max_rank = 0;
  for (const auto& e : l0.verification.entries) max_rank = std::max(max_rank, e.selection_rank);
  EXPECT_EQ(max_rank, 3u);
}

// covering_keyframes() against a brute-force greedy pass in stamp order: the same keyframes; every pair taken at
// least the spacing apart; every keyframe within the spacing of one taken with a stamp no later than its own (so the
// part of the map before any stamp is covered by its own covering keyframes).
TEST(Relocalizer, CoveringKeyframesCoverEveryKeyframeAndTheMapBeforeEachStamp) {
  std::mt19937 rng(7);
  std::normal_distribution<double> step(0.0, 0.8);
  std::uniform_real_distribution<double> t(0.0, 100.0);
  std::vector<Eigen::Isometry3d> poses;
  std::vector<double> stamps;
  double x = 0, y = 0;
  for (int i = 0; i < 600; ++i) {
    x += step(rng);
    y += step(rng);
    poses.push_back(pose(x, y, 0.0));
    stamps.push_back(std::floor(t(rng)));  // equal stamps too: index order among them
  }
  const double spacing = 2.0;
  const std::vector<std::size_t> got = covering_keyframes(poses, stamps, spacing);
  std::vector<std::size_t> order(poses.size()), want;
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return stamps[a] < stamps[b]; });
  auto dist = [&](std::size_t a, std::size_t b) {
    return (poses[a].translation() - poses[b].translation()).head<2>().norm();
  };
  for (std::size_t i : order) {
    bool covered = false;
    for (std::size_t j : want) covered = covered || dist(i, j) < spacing;
    if (!covered) want.push_back(i);
  }
  EXPECT_EQ(got, want);
  EXPECT_GT(got.size(), 10u);
  EXPECT_LT(got.size(), poses.size() / 2);
  for (std::size_t a = 0; a < got.size(); ++a)
    for (std::size_t b = a + 1; b < got.size(); ++b) EXPECT_GE(dist(got[a], got[b]), spacing);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    bool covered = false;
    for (std::size_t j : got) covered = covered || (dist(i, j) <= spacing && stamps[j] <= stamps[i]);
    EXPECT_TRUE(covered) << i;
  }
  // Unstamped: index order.
  const std::vector<std::size_t> by_index = covering_keyframes(poses, {}, spacing);
  EXPECT_EQ(by_index.front(), 0u);
  EXPECT_THROW(covering_keyframes(poses, stamps, 0.0), UsageError);
  EXPECT_THROW(covering_keyframes(poses, {1.0}, spacing), UsageError);
}

// verify_cover_no_radio_m: a query without Wi-Fi whose descriptor cannot find its place (the keyframes within 2.5 m
// of the truth given far-off q vectors, so that K_l's one verified seed, searched 1.5 m around, is elsewhere) is
// found by the covering seeds; the reference is the true pose. Without them it is not; with Wi-Fi there are none.
TEST(Relocalizer, CoveringSeedsFindARadioFreeQueryThatItsDescriptorMissed) {
  const World w;
  RelocConfig off;
  off.run_registration = false;
  off.verify_k_no_radio = 1;
  off.verify_extra_k = 0;
  off.verification.search_radius_m = 1.5;
  off.verify_cover_no_radio_m = 0.0;
  RelocConfig on = off;
  on.verify_cover_no_radio_m = 1.0;  // every keyframe of the 1.5 m grid covers
  RelocConfig capped = on;
  capped.verify_cover_max_seeds = 3;
  auto covers = [](const QueryResult& r) {
    std::size_t n = 0;
    for (const auto& e : r.verification.entries) n += e.cover && e.extra;
    return n;
  };
  for (const auto& [x, y, yaw] :
       std::vector<std::tuple<double, double, double>>{{-6.25, -1.6, 1.2}, {3.8, 5.7, 2.9}, {9.5, 2.3, 0.3}}) {
    MapData map = w.map;
    for (std::size_t i = 0; i < map.keyframe_poses.size(); ++i)
      if ((map.keyframe_poses[i].translation() - Eigen::Vector3d(x, y, 0)).head<2>().norm() < 2.5)
        map.descriptors[i].q.setConstant(1e3f);
    const Relocalizer a(map, off), b(map, on), c(map, capped);
    const LidarScan scan = test::cast_scan(w.scene, w.model, x, y, yaw, 0.2 * kPi / 180);
    const QueryResult ra = a.query(scan, WifiScan{}), rb = b.query(scan, WifiScan{}), rc = c.query(scan, WifiScan{});
    ASSERT_EQ(rb.selection.branch, Branch::kLidarOnly);
    ASSERT_TRUE(ra.verification.attempted && rb.verification.attempted) << rb.verification.reason;
    const Eigen::Vector3d truth(x, y, 0);
    EXPECT_GT((ra.selection.candidates.front().position_map - truth).head<2>().norm(), 1.0) << x << " " << y;
    EXPECT_LT((rb.selection.candidates.front().position_map - truth).head<2>().norm(), 0.3) << x << " " << y;
    EXPECT_EQ(covers(ra), 0u);
    EXPECT_GT(covers(rb), 3u);
    EXPECT_LE(covers(rc), 3u);
    EXPECT_GE(covers(rc), 1u);
    // A query with Wi-Fi gets no covering seed.
    EXPECT_EQ(covers(b.query(scan, radio(x, y))), 0u);
  }
  // The defaults: covering seeds for a single-ring scanner's radio-free query, none for a multi-ring scanner's.
  const LidarModel planar = LidarModel::planar(360, 360, 40);
  MapData pm = survey_map(w.scene, planar, 1);
  pm.fingerprints.clear();
  RelocConfig d;
  d.run_registration = false;
  EXPECT_GT(covers(Relocalizer(pm, d).query(test::cast_scan(w.scene, planar, 2.6, 3.3, -2.0), WifiScan{})), 0u);
  EXPECT_EQ(covers(Relocalizer(w.map, d).query(test::cast_scan(w.scene, w.model, 2.6, 3.3, -2.0), WifiScan{})), 0u);
  RelocConfig bad = on;
  bad.verify_cover_no_radio_m = -1.0;
  EXPECT_THROW(Relocalizer(w.map, bad), UsageError);
  bad = on;
  bad.planar_cover_no_radio_m = std::nan("");
  EXPECT_THROW(Relocalizer(w.map, bad), UsageError);
}

// verify_wifi_floor: the verified order is by score x (floor + (1 - floor) support / best support), the support
// recomputed here from the query's own Wi-Fi candidates; floor 1 orders by score alone. Where the radio is weak
// (two APs heard: the lidar_only branch), the support weighs verify_wifi_weak_weight of that: F = 1 - (1 - floor) w.
TEST(Relocalizer, WifiFloorOrdersTheVerifiedCandidatesBySupportWeightedScore) {
  const World w;
  for (const bool weak : {false, true}) {
    for (const double floor : {0.0, 0.5, 1.0}) {
      RelocConfig cfg;
      cfg.run_registration = false;
      cfg.verify_extra_k = 3;
      cfg.verify_wifi_floor = floor;
      cfg.verify_wifi_weak_weight = 0.3;
      cfg.verify_local_radio_floor = 1.0;  // the support alone (the local radio's factor: its own test)
      const Relocalizer engine(w.map, cfg);
      const double x = 1.25, y = 2.6;
      WifiScan scan = radio(x + 3.0, y);
      if (weak) scan.readings.resize(2);  // fewer than min_aps
      const QueryResult r = engine.query(test::cast_scan(w.scene, w.model, x, y, -0.4), scan);
      ASSERT_EQ(r.selection.branch, weak ? Branch::kLidarOnly : Branch::kFused) << r.selection.reason;
      ASSERT_TRUE(r.verification.attempted) << r.verification.reason;
      ASSERT_GE(r.verification.entries.size(), 2u);
      std::vector<PlaceCandidate> pc;
      for (const auto& c : r.wifi) pc.push_back({c.fingerprint, c.position_map, c.score});
      const double sigma = std::max(cfg.selection.agree_radius_min_m,
                                    cfg.verify_wifi_sigma_factor * wifi_spread_m(pc, cfg.selection.agree_spread_k));
      const double s_max = r.verification.wifi_support_max;  // over every seed, the merged duplicates too
      ASSERT_GT(s_max, 0.0);
      for (const auto& e : r.verification.entries) {
        const double s = wifi_support(e.match.T_map_robot.translation(), r.wifi, cfg.selection.wifi_k, sigma);
        EXPECT_NEAR(e.wifi_support, s, 1e-12);
        EXPECT_LE(s, s_max + 1e-12);
      }
      const double f = weak ? 1.0 - (1.0 - floor) * 0.3 : floor;
      EXPECT_NEAR(r.verification.wifi_floor, f, 1e-12);
      for (std::size_t i = 0; i < r.verification.entries.size(); ++i) {
        const auto& e = r.verification.entries[i];
        const double want = f < 1 ? e.match.score * (f + (1 - f) * e.wifi_support / s_max) : e.match.score;
        EXPECT_NEAR(e.ordered_by, want, 1e-12) << floor << " weak " << weak;
        if (i > 0) {
          EXPECT_GE(r.verification.entries[i - 1].ordered_by, e.ordered_by) << floor << " weak " << weak;
        }
      }
    }
  }
}

// local_radio_disagreement_db against values computed by hand: a scan of two APs, three fingerprints.
TEST(LocalRadio, IsTheMeanCappedDisagreementOfTheNearbyFingerprints) {
  const auto reading = [](Mac mac, int rssi) {
    ApReading a;
    a.mac = mac;
    a.rssi_dbm = rssi;
    return a;
  };
  WifiScan scan;
  scan.readings = {reading(1, -60), reading(2, -70)};
  std::vector<Fingerprint> f(3);
  f[0].position_map = {0, 0, 0};
  f[0].stamp = 1;
  f[0].readings = {reading(1, -62)};
  f[1].position_map = {1, 0, 4};  // 4 m higher: the horizontal distance counts
  f[1].stamp = 5;
  f[1].readings = {reading(1, -50), reading(2, -80)};
  f[2].position_map = {10, 0, 0};
  f[2].stamp = 2;
  f[2].readings = {reading(2, -70)};
  const Eigen::Vector3d p(0, 0, 0);
  // AP 1: min(2, 10) = 2 dB; AP 2: 10 dB (f[2] is 10 m away) -> 6 dB.
  EXPECT_NEAR(*local_radio_disagreement_db(scan, f, p, 2.0, 25.0), 6.0, 1e-12);
  EXPECT_NEAR(*local_radio_disagreement_db(scan, f, p, 2.0, 5.0), 3.5, 1e-12);  // each AP at most the cap
  // Before stamp 3, f[1] is not yet observed: AP 2 was heard by none of the fingerprints there -> the cap.
  EXPECT_NEAR(*local_radio_disagreement_db(scan, f, p, 2.0, 25.0, 3.0), (2.0 + 25.0) / 2.0, 1e-12);
  // Within 11 m, f[2] reads AP 2 exactly.
  EXPECT_NEAR(*local_radio_disagreement_db(scan, f, p, 11.0, 25.0), 1.0, 1e-12);
  EXPECT_FALSE(local_radio_disagreement_db(scan, f, Eigen::Vector3d(5, 0, 0), 2.0, 25.0));  // no fingerprint near
  EXPECT_FALSE(local_radio_disagreement_db(WifiScan{}, f, p, 2.0, 25.0));                   // nothing heard
  EXPECT_THROW(local_radio_disagreement_db(scan, f, p, 0.0, 25.0), UsageError);
  EXPECT_THROW(local_radio_disagreement_db(scan, f, p, 2.0, 0.0), UsageError);
}

// FingerprintGrid::within against the brute-force distance test, on random fingerprints (negative coordinates, one
// without a position and cell boundaries included) and radii smaller than, equal to and larger than a cell; the local
// radio through the grid equals the pass over every fingerprint.
TEST(LocalRadio, TheGridFindsExactlyTheFingerprintsWithinTheRadius) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-40.0, 40.0), rssi(-95.0, -35.0);
  std::uniform_int_distribution<int> ap(0, 7);
  std::vector<Fingerprint> f(600);
  for (auto& x : f) {
    x.position_map = {u(rng), u(rng), u(rng) / 10.0};
    x.stamp = u(rng);
    for (int k = 0; k < 3; ++k) {
      ApReading a;
      a.mac = static_cast<Mac>(ap(rng));
      a.rssi_dbm = static_cast<int>(rssi(rng));
      x.readings.push_back(a);
    }
  }
  f[0].position_map = {6.0, -3.0, 0.0};  // on cell corners
  f[1].position_map = {9.0, 3.0, 0.0};
  f[2].position_map = Eigen::Vector3d::Constant(std::nan(""));  // near nothing, either way
  WifiScan scan;
  for (int k = 0; k < 4; ++k) {
    ApReading a;
    a.mac = static_cast<Mac>(2 * k);
    a.rssi_dbm = -40 - 10 * k;
    scan.readings.push_back(a);
  }
  const FingerprintGrid grid(f, 3.0);
  std::size_t found = 0;
  for (int t = 0; t < 300; ++t) {
    const Eigen::Vector3d p = t == 0 ? Eigen::Vector3d(6.0, 0.0, 0.0) : Eigen::Vector3d(u(rng), u(rng), 0.0);
    for (const double r : {1.0, 3.0, 3.0001, 7.5}) {
      std::vector<std::size_t> want;
      for (std::size_t i = 0; i < f.size(); ++i)
        if ((f[i].position_map - p).head<2>().squaredNorm() <= r * r) want.push_back(i);
      EXPECT_EQ(grid.within(p, r), want) << p.transpose() << " r " << r;
      found += want.size();
      const double before = u(rng);
      const auto a = local_radio_disagreement_db(scan, f, p, r, 25.0, before);
      const auto b = local_radio_disagreement_db(scan, f, p, r, 25.0, before, &grid);
      ASSERT_EQ(a.has_value(), b.has_value());
      if (a) {
        EXPECT_EQ(*a, *b);
      }
    }
  }
  EXPECT_GT(found, 1000u);  // the neighbourhoods were not all empty
  EXPECT_THROW(FingerprintGrid(f, 0.0), UsageError);
}

// verify_local_radio_*: each verified entry's disagreement is local_radio_disagreement_db() of its matched place,
// its factor floor + (1 - floor) exp(-max(0, D - D_min - tolerance) / scale), and the order is by score x the
// support's term x that factor (tolerance 0 and the default 3 dB). The query's scan is the radio 3 m east of it, so the
// map's fingerprints at the places matched disagree by different amounts. floor 1 (or radius 0) turns it off: every
// factor 1, no disagreement recorded.
TEST(Relocalizer, LocalRadioFactorOrdersTheVerifiedCandidates) {
  const World w;
  for (const double floor : {0.0, 0.5, 1.0}) {
    for (const double radius : {3.0, 0.0}) {
      for (const double tolerance : {0.0, 3.0}) {
        RelocConfig cfg;
        cfg.run_registration = false;
        cfg.verify_extra_k = 3;
        cfg.verify_local_radio_tolerance_db = tolerance;
        cfg.verify_local_radio_floor = floor;
        cfg.verify_local_radio_radius_m = radius;
        const Relocalizer engine(w.map, cfg);
        const double x = 1.25, y = 2.6;
        const WifiScan scan = radio(x + 3.0, y);
        const QueryResult r = engine.query(test::cast_scan(w.scene, w.model, x, y, -0.4), scan);
        ASSERT_TRUE(r.verification.attempted) << r.verification.reason;
        ASSERT_GE(r.verification.entries.size(), 2u);
        const bool on = floor < 1.0 && radius > 0;
        ASSERT_EQ(r.verification.local_radio_db_min.has_value(), on);
        const double f = r.verification.wifi_floor, s_max = r.verification.wifi_support_max;
        bool some_below_one = false;
        for (std::size_t i = 0; i < r.verification.entries.size(); ++i) {
          const auto& e = r.verification.entries[i];
          double factor = 1.0;
          if (on) {
            const auto d = local_radio_disagreement_db(scan, w.map.fingerprints, e.match.T_map_robot.translation(),
                                                       radius, cfg.verify_local_radio_cap_db);
            ASSERT_EQ(e.local_radio_db.has_value(), d.has_value());
            if (d) {
              EXPECT_NEAR(*e.local_radio_db, *d, 1e-12);
              EXPECT_GE(*d, *r.verification.local_radio_db_min);
              const double over = std::max(0.0, *d - *r.verification.local_radio_db_min - tolerance);
              factor = floor + (1 - floor) * std::exp(-over / cfg.verify_local_radio_scale_db);
            }
          } else {
            EXPECT_FALSE(e.local_radio_db.has_value());
          }
          EXPECT_NEAR(e.local_radio_factor, factor, 1e-12);
          some_below_one = some_below_one || factor < 1.0 - 1e-9;
          const double support = f < 1 && s_max > 0 ? f + (1 - f) * e.wifi_support / s_max : 1.0;
          EXPECT_NEAR(e.ordered_by, e.match.score * support * factor, 1e-12) << floor << " " << radius;
          if (i > 0) {
            EXPECT_GE(r.verification.entries[i - 1].ordered_by, e.ordered_by);
          }
        }
        // The places matched read the radio differently (0.5 dB apart here): with the term on and no tolerance,
        // some factor is below 1; within the 3 dB tolerance, none is.
        EXPECT_EQ(some_below_one, on && tolerance == 0.0) << floor << " " << radius << " " << tolerance;
      }
    }
  }
}

// A single-ring scanner's verification searches every heading (planar_yaw_window_deg = 180): the map's keyframes
// say they faced 90 deg off what they did, so the heading prior (a keyframe's yaw + the descriptors' yaw between
// it and the query) is 90 deg wrong while the map cloud is right. Every heading finds the true pose of each query;
// the window of the prior (4 deg, and its opposite) alone cannot, and the 3-D scanners' weighted other headings
// (on by default) find it too.
TEST(Relocalizer, ASingleRingScannersVerificationSearchesEveryHeading) {
  const test::Scene scene;
  const LidarModel planar = LidarModel::planar(360, 360, 40);
  MapData map = survey_map(scene, planar, 1, kPi / 2);  // the keyframes' headings 90 deg wrong
  map.fingerprints.clear();                             // LiDAR only
  const std::vector<std::tuple<double, double, double>> queries = {
      {-7.1, -1.8, 0.9}, {2.6, 3.3, -2.0}, {8.1, 5.9, 2.7}};
  for (const auto& [window, others] : std::vector<std::pair<double, double>>{{180.0, 0.0}, {4.0, 0.0}, {4.0, 0.9}}) {
    RelocConfig cfg;
    cfg.run_registration = false;
    cfg.planar_yaw_window_deg = window;
    cfg.verification.other_headings_weight = others;
    cfg.planar_cover_no_radio_m = 0.0;  // K_l's seeds alone: many covering seeds' heading priors would try more yaws
    const Relocalizer engine(map, cfg);
    for (const auto& [x, y, yaw] : queries) {
      const QueryResult r = engine.query(test::cast_scan(scene, planar, x, y, yaw, 0.3 * kPi / 180), WifiScan{});
      ASSERT_TRUE(r.verification.attempted) << r.verification.reason;
      const SeedMatch& m = r.verification.entries.front().match;
      const double pos_err = (m.T_map_robot.translation() - Eigen::Vector3d(x, y, 0)).head<2>().norm();
      const double yaw_m = std::atan2(m.T_map_robot.linear()(1, 0), m.T_map_robot.linear()(0, 0));
      const double yaw_err = std::abs(std::atan2(std::sin(yaw_m - yaw), std::cos(yaw_m - yaw)));
      if (window == 180.0 || others > 0) {
        EXPECT_LT(pos_err, 0.3) << x << " " << y;
        EXPECT_LT(yaw_err, 1.5 * kPi / 180) << x << " " << y;
      } else {
        EXPECT_GT(yaw_err, 20.0 * kPi / 180) << x << " " << y;  // the right heading was never tried
      }
    }
  }
}

// A LiDAR-only query (no Wi-Fi reading) is K_f = K_l and verified; a Wi-Fi-only query is K_f = K_w, with no pose.
TEST(Relocalizer, AnswersLidarOnlyAndWifiOnlyQueries) {
  const World w;
  RelocConfig cfg;
  cfg.run_registration = false;
  const Relocalizer engine(w.map, cfg);
  const LidarScan s = test::cast_scan(w.scene, w.model, 2.5, 5.0, 0.4);
  const QueryResult l = engine.query(s, WifiScan{});
  EXPECT_EQ(l.selection.branch, Branch::kLidarOnly);
  EXPECT_TRUE(l.wifi.empty());
  EXPECT_GT(l.verification.entries.size(), 0u) << l.verification.reason;
  ASSERT_FALSE(l.selection.candidates.empty());
  EXPECT_LT((l.selection.candidates[0].position_map - Eigen::Vector3d(2.5, 5.0, 0)).head<2>().norm(), 1.0);
  const QueryResult f = engine.query_wifi(radio(2.5, 5.0));
  EXPECT_FALSE(f.has_lidar);
  EXPECT_FALSE(f.has_pose);
  EXPECT_TRUE(f.lidar.empty());
  EXPECT_EQ(f.selection.branch, Branch::kWifiOnly);
  ASSERT_FALSE(f.selection.candidates.empty());
  for (std::size_t k = 0; k < std::min<std::size_t>(f.selection.candidates.size(), f.wifi.size()); ++k)
    EXPECT_EQ(f.selection.candidates[k].wifi_id, f.wifi[k].fingerprint) << k;
  // The answer is the Wi-Fi position estimate; the other candidates stay at their fingerprints.
  ASSERT_TRUE(f.wifi_position.valid);
  EXPECT_EQ(f.selection.candidates[0].position_map, f.wifi_position.position);
  ASSERT_GE(f.selection.candidates.size(), 2u);
  EXPECT_EQ(f.selection.candidates[1].position_map, w.map.fingerprints[f.wifi[1].fingerprint].position_map);
}

// A two-stage extractor: K_l's head is the tree's 10 nearest by q (brute force over every keyframe's q) ordered
// by compare() (Scan Context's column-shift distance, tested against the paper's formula in test_descriptors;
// fourier's sector-profile distance, against its definition there).
TEST(Relocalizer, ReRanksTheTreeCandidatesByTheSecondStage) {
  for (const auto& [name, params] :
       std::vector<std::pair<std::string, std::string>>{{"scancontext", ""}, {"fourier", R"({"candidates": 10})"}}) {
    SCOPED_TRACE(name);
    World w;
    const auto ex = make_extractor(name, w.model, params);
    ASSERT_EQ(ex->rerank_candidates(), 10u);
    w.map.extractor_name = name;
    w.map.extractor_params_json = ex->params_json();
    for (std::size_t i = 0; i < w.map.keyframe_poses.size(); ++i) {
      const Eigen::Isometry3d& T = w.map.keyframe_poses[i];
      const double yaw = std::atan2(T.linear()(1, 0), T.linear()(0, 0));
      w.map.descriptors[i] =
          ex->extract(test::cast_scan(w.scene, w.model, T.translation().x(), T.translation().y(), yaw));
    }
    RelocConfig cfg;
    cfg.run_registration = false;
    cfg.run_verification = false;
    const Relocalizer engine(w.map, cfg);
    int reordered = 0;
    for (const auto& [x, y, yaw] : std::vector<std::tuple<double, double, double>>{
             {-7.2, -1.7, 2.0}, {0.7, 2.3, -1.0}, {5.1, 5.8, 0.3}, {11.2, -1.8, -2.8}}) {
      const LidarScan s = test::cast_scan(w.scene, w.model, x, y, yaw, 0.2 * kPi / 180);
      const Descriptor dq = ex->extract(s);
      std::vector<std::pair<float, std::size_t>> tree;
      for (std::size_t i = 0; i < w.map.descriptors.size(); ++i)
        tree.push_back({(w.map.descriptors[i].q - dq.q).norm(), i});
      std::sort(tree.begin(), tree.end());
      std::vector<std::pair<double, std::size_t>> want;
      for (std::size_t i = 0; i < 10; ++i)
        want.push_back({ex->compare(w.map.descriptors[tree[i].second], dq).distance, tree[i].second});
      std::stable_sort(want.begin(), want.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
      const QueryResult r = engine.query(s, radio(x, y));
      ASSERT_GE(r.lidar.size(), 10u);
      for (std::size_t i = 0; i < 10; ++i) {
        EXPECT_EQ(r.lidar[i].keyframe, want[i].second) << "rank " << i;
        EXPECT_NEAR(r.lidar[i].distance, want[i].first, 1e-9) << "rank " << i;
        reordered += want[i].second != tree[i].second;
      }
      EXPECT_EQ(r.lidar[10].keyframe, tree[10].second);  // beyond the re-ranked head: the tree's order
    }
    EXPECT_GT(reordered, 0);  // the second stage changed something (else this test could not tell)
  }
}

// --horizontal: a candidate 1 m off horizontally and 5 m off vertically is correct only on the horizontal distance.
TEST(Eval, HorizontalErrorsIgnoreTheAltitude) {
  for (const bool horizontal : {false, true}) {
    EvalResult r;
    r.kind = RunKind::kLidar;
    r.config.max_rank = 1;
    r.config.horizontal = horizontal;
    EvalQuery q;
    LidarCandidate c;
    c.position_map = Eigen::Vector3d(1, 0, 5);
    q.result.lidar.push_back(c);
    r.queries.push_back(q);
    summarize(r);
    EXPECT_EQ(r.modes.count("wifi"), 0u);  // a LiDAR-only run has no Wi-Fi row
    EXPECT_DOUBLE_EQ(r.modes.at("lidar").rank_error[0].mean, horizontal ? 1.0 : std::sqrt(26.0));
    EXPECT_DOUBLE_EQ(r.modes.at("lidar").top1_recall, horizontal ? 1.0 : 0.0);
  }
}

// A LiDAR-only evaluation: no Wi-Fi row, the engine's row from the verified LiDAR candidates.
TEST(Eval, EvaluatesALidarOnlyRun) {
  const World w;
  EvalConfig cfg;
  cfg.reloc.run_registration = false;
  const Relocalizer engine(w.map, cfg.reloc);
  std::vector<EvalInput> in;
  // Within 0.4 m of a keyframe, headings far from the keyframes' (as in FindsKnownPosesOfARayCastScene).
  for (const auto& [x, y, yaw] : std::vector<std::tuple<double, double, double>>{
           {-7.2, -1.7, 2.0}, {0.7, 2.3, -1.0}, {5.1, 5.8, 0.3}, {11.2, -1.8, -2.8}}) {
    EvalInput e;
    e.index = in.size();
    e.scan = test::cast_scan(w.scene, w.model, x, y, yaw, 0.2 * kPi / 180);
    e.T_map_robot_gt = pose(x, y, yaw);
    in.push_back(e);
  }
  const EvalResult r = evaluate_queries(engine, in, cfg, {}, RunKind::kLidar);
  EXPECT_EQ(r.modes.count("wifi"), 0u);
  EXPECT_DOUBLE_EQ(r.modes.at("fused").top1_recall, 1.0);
  const auto j = nlohmann::json::parse(eval_to_json(r));
  EXPECT_EQ(j["config"]["queries_kind"], "lidar");
  EXPECT_FALSE(j["modes"].contains("wifi"));
  EXPECT_NE(eval_table_markdown(r).find("lidar-only run"), std::string::npos);
}

// eval.json through the one writer and the one reader: the document read back holds the evaluation it was written
// from (compared with the engine's results, field by field), and writing it again gives the same text.
TEST(EvalJson, WriteThenReadGivesTheEvaluationBack) {
  const World w;
  EvalConfig cfg;
  cfg.reloc.report_k = 25;
  cfg.noise_fraction = 0.5;
  cfg.lidar_noise_var = 0.015;
  const Relocalizer engine(w.map, cfg.reloc);
  std::vector<EvalInput> in;
  for (int i = 0; i < 3; ++i) {
    EvalInput e;
    e.index = static_cast<std::size_t>(2 * i);
    e.stamp = 100.0 + i;
    e.scan_file = "run1/lidar/" + std::to_string(i) + ".pcd";
    const double x = -8.0 + 6.5 * i, y = 1.0, yaw = 0.6 * i;
    e.scan = test::cast_scan(w.scene, w.model, x, y, yaw);
    e.wifi = radio(x, y);
    e.T_map_robot_gt = pose(x, y, yaw);
    in.push_back(e);
  }
  EvalResult r = evaluate_queries(engine, in, cfg);
  r.store = "corridors.store";
  r.queries_dir = "survey/run1";
  // A query with no answer at all: null position, null error, no pose.
  EvalQuery none;
  none.index = 99;
  none.scan_file = "run1/lidar/99.pcd";
  r.queries.push_back(none);
  summarize(r);

  const std::string text = eval_to_json(r);
  const EvalDocument d = read_eval_json(text, "eval.json");
  EXPECT_EQ(write_eval_json(d), text);  // the document holds every field of the file

  EXPECT_EQ(d.store, r.store);
  EXPECT_EQ(d.queries_dir, r.queries_dir);
  EXPECT_EQ(d.num_queries, r.queries.size());
  ASSERT_TRUE(d.config);
  EXPECT_EQ(d.config->correct_radius_m, cfg.correct_radius_m);
  EXPECT_EQ(d.config->noise_fraction, 0.5);
  EXPECT_EQ(d.config->seed, cfg.seed);
  EXPECT_EQ(d.config->wifi_scorer, cfg.reloc.wifi.scorer);
  EXPECT_EQ(d.config->verify_k, cfg.reloc.verify_k);
  ASSERT_TRUE(d.config->verification);
  EXPECT_EQ(d.config->verification->yaw_step_deg, cfg.reloc.verification.yaw_step_deg);
  ASSERT_TRUE(d.modes);
  ASSERT_EQ(d.modes->size(), r.modes.size());
  for (const auto& [name, s] : r.modes) {
    const ModeRecord& m = d.modes->at(name);
    EXPECT_EQ(*m.recall_at, s.recall_at) << name;
    ASSERT_EQ(m.rank_error->size(), s.rank_error.size());
    for (std::size_t k = 0; k < s.rank_error.size(); ++k) {
      EXPECT_EQ(*(*m.rank_error)[k].rank, s.rank_error[k].rank);
      EXPECT_EQ(*(*m.rank_error)[k].mean, s.rank_error[k].mean);
      EXPECT_EQ(*(*m.rank_error)[k].max, s.rank_error[k].max);
      EXPECT_EQ(*(*m.rank_error)[k].count, s.rank_error[k].count);
    }
    EXPECT_EQ(*m.top1_recall, s.top1_recall);
    EXPECT_EQ(*m.median_error_m, s.median_error_m);
  }
  EXPECT_EQ(*d.registration->translation_error_m->median, r.translation_error_m.median);
  EXPECT_EQ(*d.registration->converged_fraction, r.converged_fraction);
  EXPECT_EQ(*d.timing_ms->max, r.timing_max_ms);
  EXPECT_EQ(d.timing_ms->stages->registration, r.stage_median_ms.registration);

  ASSERT_EQ(d.queries->size(), r.queries.size());
  for (std::size_t i = 0; i < r.queries.size(); ++i) {
    const EvalQuery& e = r.queries[i];
    const QueryRecord& q = (*d.queries)[i];
    EXPECT_EQ(q.index, e.index);
    EXPECT_EQ(q.stamp, e.stamp);
    EXPECT_EQ(q.scan_file, e.scan_file);
    EXPECT_EQ(*q.gt_position, e.T_map_robot_gt.translation());
    EXPECT_EQ(q.degraded, e.degraded);
    EXPECT_EQ(q.time_ms, e.result.time_ms.total);
    ASSERT_EQ(q.lidar_candidates.size(), e.result.lidar.size());
    for (std::size_t k = 0; k < e.result.lidar.size(); ++k) {
      EXPECT_EQ(q.lidar_candidates[k].keyframe, e.result.lidar[k].keyframe);
      EXPECT_EQ(q.lidar_candidates[k].position, e.result.lidar[k].position_map);
      EXPECT_EQ(q.lidar_candidates[k].score, -e.result.lidar[k].distance);
      EXPECT_EQ(*q.lidar_candidates[k].error_m,
                (e.result.lidar[k].position_map - e.T_map_robot_gt.translation()).norm());
    }
    ASSERT_EQ(q.wifi_candidates.size(), e.result.wifi.size());
    for (std::size_t k = 0; k < e.result.wifi.size(); ++k) {
      EXPECT_EQ(q.wifi_candidates[k].fingerprint, e.result.wifi[k].fingerprint);
      EXPECT_EQ(q.wifi_candidates[k].shared_aps, e.result.wifi[k].shared_aps);
    }
    ASSERT_TRUE(q.fused);
    EXPECT_EQ(q.fused->branch, branch_name(e.result.selection.branch));
    ASSERT_EQ(q.fused->candidates.size(), e.result.selection.candidates.size());
    EXPECT_EQ(q.verification.entries.size(), e.result.verification.entries.size());
    ASSERT_TRUE(q.registration);
    EXPECT_EQ(q.registration->converged, e.result.registration.converged);
    EXPECT_EQ(q.registration->iterations, e.result.registration.iterations);
    if (e.result.selection.candidates.empty()) {
      EXPECT_FALSE(q.fused->position);
      EXPECT_TRUE(std::isnan(*q.fused->error_m));  // null: not measured
      EXPECT_EQ(q.fused->correct, false);
    } else {
      EXPECT_EQ(*q.fused->position, e.result.selection.candidates[0].position_map);
      EXPECT_EQ(q.fused->correct, *q.fused->error_m <= cfg.correct_radius_m);
    }
    if (e.result.has_pose) {
      EXPECT_EQ(*q.registration->T_map_robot, e.result.registration.T_map_robot.matrix());
      EXPECT_EQ(*q.registration->yaw_error_deg, yaw_error_deg(e.T_map_robot_gt, e.result.registration.T_map_robot));
    } else {
      EXPECT_FALSE(q.registration->T_map_robot);
      EXPECT_FALSE(q.registration->translation_error_m);
    }
  }
  EXPECT_FALSE(r.queries.back().result.has_pose);

  // One query's answer (`radiomap query --json`): no ground-truth fields; the same round trip.
  const std::string one = query_to_json(r.queries[0].result);
  const QueryRecord q = read_query_json(one, "query.json");
  EXPECT_EQ(write_query_json(q), one);
  EXPECT_FALSE(q.index);
  EXPECT_FALSE(q.gt_position);
  EXPECT_FALSE(q.fused->correct);
  EXPECT_FALSE(q.lidar_candidates[0].error_m);
  EXPECT_EQ(q.lidar_candidates[0].keyframe, r.queries[0].result.lidar[0].keyframe);
}

std::string read_error(const std::string& text) {
  try {
    read_eval_json(text, "eval.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "<no InputError>";
}

TEST(EvalJson, TheReaderNamesWhatIsWrong) {
  EXPECT_EQ(read_error(R"({"queries": [{"fused": {"position": [1, "a", 0]}}]})"),
            "eval.json: field 'queries[0].fused.position[1]': expected a number, found a string");
  EXPECT_EQ(read_error(R"({"modes": {"fused": {"recall_at": [0.5, true]}}})"),
            "eval.json: field 'modes.fused.recall_at[1]': expected a number, found a boolean");
  EXPECT_EQ(read_error(R"({"queries": [{"index": -1}]})"),
            "eval.json: field 'queries[0].index': out of range (-1; expected 0 .. 18446744073709551615)");
  EXPECT_EQ(read_error(R"({"queries": [{"lidar_candidates": [{"keyframe": 1}]}]})"),
            "eval.json: field 'queries[0].lidar_candidates[0].position': missing");
  EXPECT_EQ(read_error(R"({"queries": {}})"), "eval.json: field 'queries': expected an array, found an object");
  EXPECT_EQ(read_error(R"({"queries": [{"registration": {"T_map_robot": [1, 2]}}]})"),
            "eval.json: field 'queries[0].registration.T_map_robot': expected 16 numbers (a 4 x 4 matrix, row-major)");
  EXPECT_EQ(read_error("[1]"), "eval.json: expected a JSON object (the eval.json document)");
  EXPECT_EQ(read_error("{").rfind("eval.json: not valid JSON", 0), 0u);
  // What a document lacks stays empty; null numbers are NaN (not measured); a consumer asks with require().
  const EvalDocument d =
      read_eval_json(std::string(R"({"modes": {"fused": {"top1_recall": null}}, "queries": [{}]})"), "e.json");
  EXPECT_TRUE(std::isnan(*d.modes->at("fused").top1_recall));
  EXPECT_FALSE(d.modes->at("fused").mean_error_m);
  EXPECT_FALSE((*d.queries)[0].fused);
  try {
    require((*d.queries)[0].time_ms, "e.json", "queries[0].time_ms");
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "e.json: field 'queries[0].time_ms': missing");
  }
}

}  // namespace
}  // namespace radiomap
