// The selection's scale (selection_scale.cpp): the agreement radius from the Wi-Fi spread, the weak test's AP count
// from the map, and the re-ranked K_l of a weak Wi-Fi query, against hand-computed values.
#include <gtest/gtest.h>

#include "radiomap/reloc/selection.hpp"

namespace radiomap::reloc {
namespace {

PlaceCandidate at(std::size_t id, double x, double y = 0) { return {id, Eigen::Vector3d(x, y, 0), 0.0}; }

Fingerprint fingerprint_hearing(std::vector<int> rssi) {
  Fingerprint f;
  for (std::size_t i = 0; i < rssi.size(); ++i) {
    ApReading a;
    a.mac = static_cast<Mac>(i + 1);
    a.rssi_dbm = rssi[i];
    f.readings.push_back(a);
  }
  return f;
}

TEST(SelectionScale, SpreadIsTheMedianDistanceFromTheFirstWifiCandidate) {
  // Distances from w0 = (10, 0): w1 (13, 4) 5 m, w2 2 m, w3 8 m, w4 30 m (w5 beyond k = 5).
  const std::vector<PlaceCandidate> w = {at(0, 10), at(1, 13, 4), at(2, 12), at(3, 18), at(4, 40), at(5, 500)};
  EXPECT_DOUBLE_EQ(wifi_spread_m(w, 5), 6.5);  // median of {2, 5, 8, 30}
  EXPECT_DOUBLE_EQ(wifi_spread_m(w, 4), 5.0);  // median of {2, 5, 8}
  EXPECT_DOUBLE_EQ(wifi_spread_m(w, 1), 0.0);
  EXPECT_DOUBLE_EQ(wifi_spread_m({at(0, 1)}, 5), 0.0);
  SelectionConfig cfg;                              // defaults: clamp(1.0 * spread, 1.5, 5)
  EXPECT_DOUBLE_EQ(agree_radius_for(w, cfg), 5.0);  // 6.5 -> ceiling
  cfg.agree_radius_max_m = 10.0;
  EXPECT_DOUBLE_EQ(agree_radius_for(w, cfg), 6.5);
  cfg.agree_spread_factor = 2.0;
  EXPECT_DOUBLE_EQ(agree_radius_for(w, cfg), 10.0);  // 13 -> ceiling
  cfg.agree_spread_factor = 0.1;
  EXPECT_DOUBLE_EQ(agree_radius_for(w, cfg), 1.5);  // 0.65 -> floor
  EXPECT_DOUBLE_EQ(agree_radius_for({}, cfg), 1.5);
  cfg.agree_radius_m = 3.0;  // a fixed radius wins
  EXPECT_DOUBLE_EQ(agree_radius_for(w, cfg), 3.0);
}

TEST(SelectionScale, TheRadiusFollowsTheWifiSpreadInTheIntersection) {
  // Wi-Fi candidates 4 m apart around x = 100 (spread 4 m): a LiDAR candidate 3.5 m from w0 agrees; with Wi-Fi
  // candidates 0.5 m apart (spread 0.5 -> the 1.5 m floor) it does not, and one 1 m away does.
  const std::vector<PlaceCandidate> l = {at(0, 0), at(1, 103.5), at(2, 101)};
  const std::vector<PlaceCandidate> wide = {at(10, 100), at(11, 96), at(12, 104)};
  const std::vector<PlaceCandidate> tight = {at(10, 100), at(11, 99.5), at(12, 100.5)};
  const SelectionConfig cfg;
  auto r = select_candidates(l, wide, false, false, cfg);
  ASSERT_EQ(r.branch, Branch::kFused);
  ASSERT_EQ(r.candidates.size(), 2u);  // l1 and l2, both with w0 (ranked by Wi-Fi rank, then LiDAR rank)
  EXPECT_EQ(r.candidates[0].lidar_id, 1u);
  EXPECT_EQ(r.candidates[1].lidar_id, 2u);
  EXPECT_NE(r.reason.find("within 4 m"), std::string::npos) << r.reason;
  r = select_candidates(l, tight, false, false, cfg);
  ASSERT_EQ(r.candidates.size(), 1u);
  EXPECT_EQ(r.candidates[0].lidar_id, 2u);
  EXPECT_NE(r.reason.find("within 1.5 m"), std::string::npos) << r.reason;
}

TEST(SelectionScale, AWeakWifiOrdersTheLidarCandidatesInsteadOfVanishing) {
  // K_l = l0..l4; the Wi-Fi (weak) candidates are around x = 50 (spread 2 m -> radius 2 m): l1 (51) and l3 (49)
  // agree, so K_f = l1, l3, then l0, l2, l4 in LiDAR order; all five stay.
  const std::vector<PlaceCandidate> l = {at(0, 0), at(1, 51), at(2, 200), at(3, 49), at(4, 300)};
  const std::vector<PlaceCandidate> w = {at(10, 50), at(11, 52), at(12, 48)};
  SelectionConfig cfg;
  auto r = select_candidates(l, w, false, true, cfg);
  EXPECT_EQ(r.branch, Branch::kLidarOnly);
  ASSERT_EQ(r.candidates.size(), 5u);
  const std::size_t want[] = {1, 3, 0, 2, 4};
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(r.candidates[i].lidar_id, want[i]) << i;
    EXPECT_EQ(r.candidates[i].wifi_rank, -1) << i;  // still LiDAR candidates
  }
  EXPECT_NE(r.reason.find("the 2 of the top-5"), std::string::npos) << r.reason;
  // Only the first lidar_k may move up: with lidar_k = 2, l3 stays in place.
  cfg.lidar_k = 2;
  r = select_candidates(l, w, false, true, cfg);
  EXPECT_EQ(r.candidates[0].lidar_id, 1u);
  EXPECT_EQ(r.candidates[1].lidar_id, 0u);
  EXPECT_EQ(r.candidates[2].lidar_id, 2u);
  EXPECT_EQ(r.candidates[3].lidar_id, 3u);
  // Off: K_l as ranked (the paper's rule).
  cfg.weak_wifi_reranks = false;
  r = select_candidates(l, w, false, true, cfg);
  for (std::size_t i = 0; i < 5; ++i) EXPECT_EQ(r.candidates[i].lidar_id, i);
}

TEST(SelectionScale, TheWeakTestAsksNoMoreAPsThanTheMapsOwnFingerprintsHear) {
  WifiWeakConfig cfg;  // min_aps 3 at or above -95 dBm
  // Readings at or above -95 dBm per fingerprint: 1, 1, 2, 1, 4 -> upper median 1.
  std::vector<Fingerprint> map = {fingerprint_hearing({-60}), fingerprint_hearing({-70, -99}),
                                  fingerprint_hearing({-50, -90}), fingerprint_hearing({-80}),
                                  fingerprint_hearing({-40, -50, -60, -70})};
  EXPECT_EQ(weak_test_for_map(cfg, map).min_aps, 1);
  // A survey that heard 2 APs (upper median of 2, 2, 1, 3): 2.
  map = {fingerprint_hearing({-60, -61}), fingerprint_hearing({-60, -61}), fingerprint_hearing({-60}),
         fingerprint_hearing({-60, -61, -62})};
  EXPECT_EQ(weak_test_for_map(cfg, map).min_aps, 2);
  // Never above the configured count, never below 1, the other clauses unchanged.
  map = {fingerprint_hearing({-60, -61, -62, -63, -64})};
  EXPECT_EQ(weak_test_for_map(cfg, map).min_aps, 3);
  map = {fingerprint_hearing({-99})};
  const WifiWeakConfig w = weak_test_for_map(cfg, map);
  EXPECT_EQ(w.min_aps, 1);
  EXPECT_EQ(w.min_strongest_dbm, cfg.min_strongest_dbm);
  EXPECT_EQ(w.min_shared, cfg.min_shared);
  EXPECT_EQ(weak_test_for_map(cfg, {}).min_aps, 3);
}

}  // namespace
}  // namespace radiomap::reloc
