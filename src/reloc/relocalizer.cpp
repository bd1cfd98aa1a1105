// The online relocalization pipeline of method.md (A-D) over plain map data.
#include "radiomap/reloc/relocalizer.hpp"

#include "radiomap/angles.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <limits>
#include <numeric>
#include <system_error>
#include <thread>
#include <tuple>
#include <unordered_map>

#include "cell_key.hpp"
#include "radiomap/error.hpp"
#include "radiomap/reloc/extractors.hpp"
#include "radiomap/voxel.hpp"

namespace radiomap::reloc {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

constexpr double kInf = std::numeric_limits<double>::infinity();

/// The registration target of a stamped map: per leaf_m voxel its earliest point (by stamp, then index), in
/// increasing stamp order, so that the map as it was before a stamp is a prefix.
void stamped_downsample(const std::vector<Eigen::Vector3f>& pts, const std::vector<double>& stamps, double leaf_m,
                        std::vector<Eigen::Vector3f>& out, std::vector<double>& out_stamps) {
  struct Entry {
    std::int64_t x, y, z;
    double stamp;
    std::size_t index;
  };
  std::vector<Entry> e;
  e.reserve(pts.size());
  const double inv = 1.0 / leaf_m;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!pts[i].allFinite()) continue;
    e.push_back({static_cast<std::int64_t>(std::floor(pts[i].x() * inv)),
                 static_cast<std::int64_t>(std::floor(pts[i].y() * inv)),
                 static_cast<std::int64_t>(std::floor(pts[i].z() * inv)), stamps[i], i});
  }
  std::sort(e.begin(), e.end(), [](const Entry& a, const Entry& b) {
    return std::tie(a.x, a.y, a.z, a.stamp, a.index) < std::tie(b.x, b.y, b.z, b.stamp, b.index);
  });
  std::vector<std::pair<double, std::size_t>> kept;
  for (std::size_t i = 0; i < e.size(); ++i)
    if (i == 0 || e[i].x != e[i - 1].x || e[i].y != e[i - 1].y || e[i].z != e[i - 1].z)
      kept.push_back({e[i].stamp, e[i].index});
  std::sort(kept.begin(), kept.end());
  out.clear();
  out_stamps.clear();
  for (const auto& [t, i] : kept) {
    out.push_back(pts[i]);
    out_stamps.push_back(t);
  }
}

std::vector<DescriptorVector> q_vectors(const std::vector<Descriptor>& d) {
  std::vector<DescriptorVector> q;
  q.reserve(d.size());
  for (const auto& x : d) q.push_back(x.q);
  return q;
}

/// Whether the verification weighs the map's radio at each matched place (RelocConfig::verify_local_radio_*).
bool local_radio_on(const RelocConfig& c) {
  return c.verify_local_radio_floor < 1.0 && c.verify_local_radio_radius_m > 0;
}

}  // namespace

struct Relocalizer::Impl {
  MapData map;
  RelocConfig cfg;
  std::unique_ptr<DescriptorExtractor> extractor;
  std::unique_ptr<PlaceIndex> places;
  std::unique_ptr<WifiIndex> wifi;
  std::unique_ptr<ScanMatcher> matcher;    ///< null when the map has no cloud or verification is off
  std::unique_ptr<ColumnHeights> heights;  ///< the profile check's floor and ceiling (null: it reads the band only)
  RegistrationTarget target;               ///< the GICP target, built once (empty when the map has no cloud or is
                                           ///< stamped: then built per query from the map before its stamp)
  std::vector<double> reg_stamps;          ///< stamped maps: the registration target's stamps (increasing)
  WifiWeakConfig weak_for_map;             ///< cfg.weak as this map's fingerprints allow (weak_test_for_map)
  std::unique_ptr<FingerprintGrid> fingerprint_grid;  ///< the local radio's neighbourhoods (null when it is off)
  /// [m] the covering seeds' spacing: RelocConfig::verify_cover_no_radio_m, planar_cover_no_radio_m for a
  /// single-ring scanner (0 = none)
  double cover_spacing_m = 0.0;
  std::vector<std::size_t> cover_keyframes;  ///< covering_keyframes() at that spacing (empty when it is 0)

  bool keyframe_allowed(std::size_t i, double before) const {
    return !(before < kInf) || map.keyframe_stamps[i] < before;
  }

  /// The k nearest keyframes by q among those observed before `before` (exact: the unfiltered search is widened
  /// until k pass or every keyframe was seen).
  std::vector<PlaceMatch> lidar_knn(const DescriptorVector& q, std::size_t k, double before) const {
    if (!(before < kInf)) return places->knn(q, k);
    for (std::size_t kk = std::max<std::size_t>(k, 1);; kk *= 4) {
      const std::vector<PlaceMatch> m = places->knn(q, kk);
      std::vector<PlaceMatch> out;
      for (const PlaceMatch& x : m)
        if (keyframe_allowed(x.index, before) && out.size() < k) out.push_back(x);
      if (out.size() == k || m.size() < kk) return out;
    }
  }

  /// The same for the fingerprints (a fingerprint's stamp is its own).
  std::vector<WifiMatch> wifi_knn(const WifiScan& scan, std::size_t k, double before) const {
    if (!(before < kInf)) return wifi->query(scan, k);
    for (std::size_t kk = std::max<std::size_t>(k, 1);; kk *= 4) {
      const std::vector<WifiMatch> m = wifi->query(scan, kk);
      std::vector<WifiMatch> out;
      for (const WifiMatch& x : m)
        if (map.fingerprints[x.fingerprint].stamp < before && out.size() < k) out.push_back(x);
      if (out.size() == k || m.size() < kk) return out;
    }
  }

  /// Stage (B), shared by query() and query_wifi(): the Wi-Fi top-k through the inverted index (r.wifi, the first
  /// cfg.report_k) and the position estimate from as many matches as cfg.wifi_position needs.
  void wifi_stage(const WifiScan& scan, double before, QueryResult& r) const {
    const std::vector<WifiMatch> wm_all =
        wifi_knn(scan, std::max(cfg.report_k, wifi_position_matches_needed(cfg.wifi_position)), before);
    for (std::size_t i = 0; i < wm_all.size() && i < cfg.report_k; ++i) {
      const WifiMatch& wm = wm_all[i];
      r.wifi.push_back({wm.fingerprint, map.fingerprints[wm.fingerprint].position_map, wm.score, wm.shared_aps});
    }
    r.wifi_position = estimate_wifi_position(wm_all, map.fingerprints, cfg.wifi.scorer, cfg.wifi_position);
  }

  /// The weak-Wi-Fi test of the scan against its best fingerprint (after wifi_stage).
  WifiWeakResult weak_test(const WifiScan& scan, const QueryResult& r) const {
    return wifi_weak_test(scan, r.wifi.empty() ? nullptr : &map.fingerprints[r.wifi.front().fingerprint], weak_for_map);
  }

  std::size_t nearest_keyframe(const Eigen::Vector3d& p, double before) const {
    std::size_t best = 0;
    double bd = 1e300;
    for (std::size_t i = 0; i < map.keyframe_poses.size(); ++i) {
      if (!keyframe_allowed(i, before)) continue;
      const double d = (map.keyframe_poses[i].translation() - p).squaredNorm();
      if (d < bd) {
        bd = d;
        best = i;
      }
    }
    return best;
  }

  /// A query's Wi-Fi candidates as the selection's places.
  static std::vector<PlaceCandidate> wifi_places(const QueryResult& r) {
    std::vector<PlaceCandidate> w;
    for (const auto& c : r.wifi) w.push_back({c.fingerprint, c.position_map, c.score});
    return w;
  }
  /// [m] how far apart the places are that the query's radio does not tell apart (wifi_spread_m).
  double wifi_spread(const QueryResult& r) const { return wifi_spread_m(wifi_places(r), cfg.selection.agree_spread_k); }

  SelectionResult select(const QueryResult& r, bool noisy, bool weak) const {
    std::vector<PlaceCandidate> l;
    for (const auto& c : r.lidar) l.push_back({c.keyframe, c.position_map, -c.distance});
    return select_candidates(l, wifi_places(r), noisy, weak, cfg.selection);
  }

  /// The keyframe whose w gives a candidate's heading prior: its own for a LiDAR candidate, else the nearest.
  std::size_t anchor_of(const FusedCandidate& c, double before) const {
    return c.lidar_rank >= 0 ? c.lidar_id : nearest_keyframe(c.position_map, before);
  }

  /// Whether a seed of `pool` lies horizontally within sqrt(r2) of p (the extra and the covering seeds' spacing).
  static bool near_a_seed(const std::vector<FusedCandidate>& pool, const Eigen::Vector3d& p, double r2) {
    for (const FusedCandidate& c : pool)
      if ((c.position_map - p).head<2>().squaredNorm() < r2) return true;
    return false;
  }

  /// A radio-free query's covering seeds (RelocConfig::verify_cover_no_radio_m, planar_cover_no_radio_m): the covering
  /// keyframes observed before `before` and farther than the spacing from every seed of `pool`, nearest the query's
  /// descriptor first (ties: covering order), at most verify_cover_max_seeds of them.
  std::vector<std::size_t> cover_seeds(const std::vector<FusedCandidate>& pool, const Descriptor& q,
                                       double before) const {
    const double s2 = cover_spacing_m * cover_spacing_m;
    std::vector<std::pair<float, std::size_t>> left;
    for (std::size_t k : cover_keyframes) {
      if (!keyframe_allowed(k, before)) continue;
      if (!near_a_seed(pool, map.keyframe_poses[k].translation(), s2))
        left.emplace_back((map.descriptors[k].q - q.q).squaredNorm(), k);
    }
    std::stable_sort(left.begin(), left.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    if (cfg.verify_cover_max_seeds > 0 && left.size() > cfg.verify_cover_max_seeds)
      left.resize(cfg.verify_cover_max_seeds);
    std::vector<std::size_t> out;
    for (const auto& x : left) out.push_back(x.second);
    return out;
  }

  /// RelocConfig::radio_answer_at_wifi_position: a wifi_only K_f that no scan placed (neither verified nor
  /// profile-checked) gets K_f[0] at the Wi-Fi position estimate. Returns whether it moved it.
  bool place_radio_answer(SelectionResult& sel, const QueryResult& r, bool scan_placed) const {
    if (!cfg.radio_answer_at_wifi_position || sel.branch != Branch::kWifiOnly || scan_placed ||
        sel.candidates.empty() || !r.wifi_position.valid)
      return false;
    sel.candidates.front().position_map = r.wifi_position.position;
    sel.reason += "; the answer at the Wi-Fi position estimate";
    return true;
  }

  /// RelocConfig::radio_answer_refine: the profile check of K_f[0] alone (the radio's answer at the estimate), within
  /// radio_answer_refine_radius_m of it; K_f[0] moves to its best position.
  ProfileCheckResult refine_radio_answer(SelectionResult& sel, const QueryResult& r, const RangeImage& image) const {
    ProfileCheckResult pc = check_profile(sel, r, image, /*first_only=*/true);
    if (pc.attempted) {
      char buf[96];
      std::snprintf(buf, sizeof buf, ", refined by the profile check within %g m", cfg.radio_answer_refine_radius_m);
      sel.reason += buf;
    }
    return pc;
  }

  /// What follows the selection, on `sel` (which may be r.selection): the verification, the profile check where it
  /// is wanted, and the radio's answer where neither placed it (place_radio_answer(), refine_radio_answer()).
  struct AfterSelection {
    VerificationResult verification;
    ProfileCheckResult profile_check;  ///< the check of the candidates, or the refinement of the radio's answer
    bool at_estimate = false;          ///< K_f[0] is the radio's answer at the Wi-Fi position estimate
  };
  AfterSelection place(SelectionResult& sel, const QueryResult& r, const RangeImage& image, const WifiScan& wifi,
                       bool noisy, bool weak) const {
    AfterSelection a;
    a.verification = verify(sel, r, image, wifi, noisy);
    if (wants_profile_check(r, noisy, weak)) a.profile_check = check_profile(sel, r, image);
    a.at_estimate = place_radio_answer(
        sel, r, (a.verification.attempted && !a.verification.entries.empty()) || a.profile_check.attempted);
    if (a.at_estimate && noisy && cfg.radio_answer_refine) a.profile_check = refine_radio_answer(sel, r, image);
    return a;
  }

  /// Whether a query's scan is checked by its range profile: a noisy scan whose radio is weak or scattered
  /// (RelocConfig::profile_check_spread_m).
  bool wants_profile_check(const QueryResult& r, bool noisy, bool weak) const {
    if (!noisy) return false;
    if (weak) return true;
    return cfg.profile_check_spread_m > 0 && !r.wifi.empty() && wifi_spread(r) > cfg.profile_check_spread_m;
  }

  /// The profile check of a noisy scan (RelocConfig::run_profile_check): the radio's first profile_check.k (or K_f's)
  /// re-ordered by it, each moved to its best position; the rest of K_f keeps its order behind them. `first_only`:
  /// K_f[0] alone, searched within radio_answer_refine_radius_m (refine_radio_answer()).
  ProfileCheckResult check_profile(SelectionResult& sel, const QueryResult& r, const RangeImage& image,
                                   bool first_only = false) const {
    ProfileCheckResult pc;
    if (!cfg.run_profile_check) {
      pc.reason = "profile check disabled";
      return pc;
    }
    if (!matcher) {
      pc.reason = "the map has no cloud";
      return pc;
    }
    if (r.map_before_stamp < kInf && map.map_cloud_stamps.empty()) {
      pc.reason = "the map cloud has no stamps: it cannot be checked as it was before the query";
      return pc;
    }
    // The candidates checked: the radio's first k (K_w), or K_f's where the query has no radio or
    // profile_check_wifi_candidates is off. A noisy scan's own LiDAR candidates are mostly the noise's, and in the
    // union K_f they take every other place of the first k.
    std::vector<FusedCandidate> pool;
    const bool from_wifi = !first_only && cfg.profile_check_wifi_candidates && !r.wifi.empty();
    if (from_wifi) {
      for (std::size_t j = 0; j < r.wifi.size() && j < cfg.profile_check.k; ++j) {
        FusedCandidate c;
        c.position_map = r.wifi[j].position_map;
        c.wifi_rank = static_cast<long>(j);
        c.wifi_id = r.wifi[j].fingerprint;
        pool.push_back(c);
      }
      // and the LiDAR's first profile_check_lidar_k, each unless a candidate already checks its place
      const double sep2 = std::pow(cfg.profile_check.search_radius_m, 2);
      for (std::size_t j = 0; j < r.lidar.size() && j < cfg.profile_check_lidar_k; ++j) {
        if (near_a_seed(pool, r.lidar[j].position_map, sep2)) continue;
        FusedCandidate c;
        c.position_map = r.lidar[j].position_map;
        c.lidar_rank = static_cast<long>(j);
        c.lidar_id = r.lidar[j].keyframe;
        pool.push_back(c);
      }
    } else {
      const std::size_t n = first_only ? 1 : cfg.profile_check.k;
      pool.assign(sel.candidates.begin(),
                  sel.candidates.begin() + static_cast<std::ptrdiff_t>(std::min(n, sel.candidates.size())));
    }
    std::vector<Eigen::Vector3d> positions;
    for (const auto& c : pool) positions.push_back(c.position_map);
    const double sigma = std::sqrt(std::max(r.noise.variance, 0.0)) * cfg.noise.max_range_m;
    ProfileCheckConfig pcc = cfg.profile_check;
    if (first_only) pcc.search_radius_m = cfg.radio_answer_refine_radius_m;
    pc = profile_check(range_image_points(image, map.lidar_model), sigma, map.lidar_model.min_range_m,
                       cfg.noise.max_range_m, positions, *matcher, pcc, r.map_before_stamp, heights.get());
    if (!pc.attempted) return pc;
    std::vector<FusedCandidate> out;
    for (const auto& e : pc.entries) {
      FusedCandidate c = pool[e.input_rank];
      c.position_map = e.position;
      out.push_back(c);
    }
    // Behind them, the rest of K_f in its order (without the radio's candidates just checked).
    const auto checked = [&](const FusedCandidate& c) {
      if (!from_wifi) return false;
      for (const FusedCandidate& p : pool)
        if ((p.wifi_rank >= 0 && p.wifi_rank == c.wifi_rank) || (p.lidar_rank >= 0 && p.lidar_rank == c.lidar_rank))
          return true;
      return false;
    };
    for (std::size_t i = from_wifi ? 0 : pool.size(); i < sel.candidates.size(); ++i)
      if (!checked(sel.candidates[i])) out.push_back(sel.candidates[i]);
    sel.candidates = std::move(out);
    return pc;
  }

  /// The verification step: scan-matches the query around each of the first verify_k candidates of `sel` (and the
  /// extra seeds of verify_extra_k), then orders those by score (weighted by their Wi-Fi support unless
  /// verify_wifi_floor is 1, half as much where the radio is weak; ties: seed order), moves each to its matched
  /// position and drops one that lands within two field cells of a better one. The other candidates of `sel` keep their
  /// order behind them. `r` gives the query's descriptor, its K_l and K_w and its stamp bound (not its selection: `sel`
  /// may be r.selection).
  VerificationResult verify(SelectionResult& sel, const QueryResult& r, const RangeImage& image, const WifiScan& scan,
                            bool noisy) const {
    const double before = r.map_before_stamp;
    VerificationResult v;
    if (!cfg.run_verification) {
      v.reason = "verification disabled";
      return v;
    }
    if (!matcher) {
      v.reason = "the map has no cloud";
      return v;
    }
    if (noisy) {
      v.reason = "the LiDAR is flagged noisy: its scan does not verify the candidates";
      return v;
    }
    if (sel.candidates.empty() || map.keyframe_poses.empty()) {
      v.reason = "no candidate";
      return v;
    }
    if (before < kInf && map.map_cloud_stamps.empty()) {
      v.reason = "the map cloud has no stamps: it cannot be matched as it was before the query";
      return v;
    }
    std::size_t k = cfg.verify_k;
    if (sel.branch == Branch::kLidarOnly && cfg.verify_k_lidar_only > 0) k = cfg.verify_k_lidar_only;
    if (sel.branch == Branch::kLidarOnly && r.wifi.empty() && cfg.verify_k_no_radio > 0) k = cfg.verify_k_no_radio;
    const std::size_t n = std::min(k, sel.candidates.size());
    // The seeds: K_f's first n, then the extra ones (w0, l0, w1, l1, ...) away from every seed taken.
    std::vector<FusedCandidate> pool(sel.candidates.begin(), sel.candidates.begin() + static_cast<std::ptrdiff_t>(n));
    const double sep2 = cfg.verify_extra_sep_m * cfg.verify_extra_sep_m;
    // Adds a seed at p (rank j of one modality, its id) unless a seed is already within verify_extra_sep_m.
    const auto add_extra = [&](const Eigen::Vector3d& p, bool wifi, std::size_t j, std::size_t id) {
      if (near_a_seed(pool, p, sep2)) return;
      FusedCandidate c;
      c.position_map = p;
      (wifi ? c.wifi_rank : c.lidar_rank) = static_cast<long>(j);
      (wifi ? c.wifi_id : c.lidar_id) = id;
      pool.push_back(c);
    };
    for (std::size_t j = 0; j < cfg.verify_extra_k; ++j) {
      if (j < r.wifi.size()) add_extra(r.wifi[j].position_map, true, j, r.wifi[j].fingerprint);
      if (j < r.lidar.size()) add_extra(r.lidar[j].position_map, false, j, r.lidar[j].keyframe);
    }
    // A radio-free query: the seeds that cover the rest of the map, each anchored at its keyframe.
    const std::size_t n_listed = pool.size();
    std::vector<std::size_t> cover;
    if (sel.branch == Branch::kLidarOnly && r.wifi.empty() && !cover_keyframes.empty())
      cover = cover_seeds(pool, r.descriptor, before);
    for (std::size_t kf : cover) {
      FusedCandidate c;
      c.position_map = map.keyframe_poses[kf].translation();
      pool.push_back(c);
    }
    std::vector<ScanMatchSeed> seeds;
    std::vector<VerificationResult::Entry> entries;
    for (std::size_t i = 0; i < pool.size(); ++i) {
      const FusedCandidate& c = pool[i];
      VerificationResult::Entry e;
      e.selection_rank = i;
      e.extra = i >= n;
      e.cover = i >= n_listed;
      e.anchor_keyframe = e.cover ? cover[i - n_listed] : anchor_of(c, before);
      e.seed_position = c.position_map;
      const Eigen::Isometry3d& kf = map.keyframe_poses[e.anchor_keyframe];
      ScanMatchSeed s;
      s.T_map_robot = kf * Eigen::AngleAxisd(extractor->yaw_between(map.descriptors[e.anchor_keyframe], r.descriptor),
                                             Eigen::Vector3d::UnitZ());
      s.T_map_robot.translation() = Eigen::Vector3d(c.position_map.x(), c.position_map.y(), kf.translation().z());
      s.map_before_stamp = before;
      s.displacement_prior = sel.branch == Branch::kFused || !cfg.verify_displacement_prior_fused_only;
      seeds.push_back(s);
      entries.push_back(e);
    }
    const ScanMatchResult m = matcher->match(vertical_surface_points(image, map.lidar_model), seeds);
    v.query_points = m.query_points;
    v.poses_scored = m.poses_scored;
    if (!m.attempted) {
      v.reason = m.reason;
      return v;
    }
    v.attempted = true;
    // The Wi-Fi support of each matched place, relative to the best one's.
    // The kernel is as wide as the places the radio cannot tell apart: the Wi-Fi candidates' spread, with the
    // agreement radius's floor and no ceiling (sparse radio: a flat support that changes no order).
    const double sigma = std::max(cfg.selection.agree_radius_min_m, cfg.verify_wifi_sigma_factor * wifi_spread(r));
    double s_max = 0.0;
    for (std::size_t i = 0; i < entries.size(); ++i) {
      entries[i].match = m.seeds[i];
      if (!r.wifi.empty() && sigma > 0)
        entries[i].wifi_support =
            wifi_support(m.seeds[i].T_map_robot.translation(), r.wifi, cfg.selection.wifi_k, sigma);
      s_max = std::max(s_max, entries[i].wifi_support);
    }
    v.wifi_support_max = s_max;
    // The map's own radio at each matched place, against the query's scan.
    const double g = std::clamp(cfg.verify_local_radio_floor, 0.0, 1.0);
    if (fingerprint_grid && !scan.readings.empty()) {  // the grid exists exactly when the term is on
      std::optional<double> d_min;
      for (auto& e : entries) {
        e.local_radio_db = local_radio_disagreement_db(scan, map.fingerprints, e.match.T_map_robot.translation(),
                                                       cfg.verify_local_radio_radius_m, cfg.verify_local_radio_cap_db,
                                                       before, fingerprint_grid.get());
        if (e.local_radio_db && (!d_min || *e.local_radio_db < *d_min)) d_min = e.local_radio_db;
      }
      v.local_radio_db_min = d_min;
      for (auto& e : entries)
        if (e.local_radio_db)
          e.local_radio_factor =
              g +
              (1.0 - g) * std::exp(-std::max(0.0, *e.local_radio_db - *d_min - cfg.verify_local_radio_tolerance_db) /
                                   cfg.verify_local_radio_scale_db);
    }
    double floor = std::clamp(cfg.verify_wifi_floor, 0.0, 1.0);
    if (sel.branch == Branch::kLidarOnly)
      floor = 1.0 - (1.0 - floor) * std::clamp(cfg.verify_wifi_weak_weight, 0.0, 1.0);
    v.wifi_floor = s_max > 0 ? floor : 1.0;
    for (auto& e : entries)
      e.ordered_by = (floor < 1.0 && s_max > 0 ? e.match.score * (floor + (1.0 - floor) * e.wifi_support / s_max)
                                               : e.match.score) *
                     e.local_radio_factor;
    std::stable_sort(entries.begin(), entries.end(),
                     [](const auto& a, const auto& b) { return a.ordered_by > b.ordered_by; });
    const double merge2 = std::pow(2.0 * matcher->config().resolution_m, 2);
    std::vector<FusedCandidate> out;
    for (const auto& e : entries) {
      const Eigen::Vector3d p = e.match.T_map_robot.translation();
      bool dup = false;
      for (const auto& kept : v.entries)
        dup = dup || (kept.match.T_map_robot.translation() - p).head<2>().squaredNorm() <= merge2;
      if (dup) continue;
      FusedCandidate c = pool[e.selection_rank];
      c.position_map = p;
      c.verify_score = e.match.score;
      out.push_back(c);
      v.entries.push_back(e);
    }
    for (std::size_t i = n; i < sel.candidates.size(); ++i) out.push_back(sel.candidates[i]);
    sel.candidates = std::move(out);
    return v;
  }
};

Relocalizer::Relocalizer(MapData map, const RelocConfig& cfg) : impl_(std::make_unique<Impl>()) {
  if (map.descriptors.size() != map.keyframe_poses.size())
    throw UsageError("Relocalizer: " + std::to_string(map.descriptors.size()) + " descriptors for " +
                     std::to_string(map.keyframe_poses.size()) + " keyframes");
  if (!map.keyframe_stamps.empty() && map.keyframe_stamps.size() != map.keyframe_poses.size())
    throw UsageError("Relocalizer: " + std::to_string(map.keyframe_stamps.size()) + " keyframe stamps for " +
                     std::to_string(map.keyframe_poses.size()) + " keyframes");
  if (!map.map_cloud_stamps.empty() && map.map_cloud_stamps.size() != map.map_cloud.size())
    throw UsageError("Relocalizer: " + std::to_string(map.map_cloud_stamps.size()) + " map cloud stamps for " +
                     std::to_string(map.map_cloud.size()) + " points");
  if (local_radio_on(cfg) && (!(cfg.verify_local_radio_scale_db > 0) || !(cfg.verify_local_radio_cap_db > 0) ||
                              !(cfg.verify_local_radio_tolerance_db >= 0)))
    throw UsageError(
        "RelocConfig: verify_local_radio_scale_db and verify_local_radio_cap_db must be > 0, "
        "verify_local_radio_tolerance_db >= 0 (or the term off: verify_local_radio_floor 1 or radius 0)");
  for (const auto& [name, v] : {std::pair<const char*, double>{"verify_cover_no_radio_m", cfg.verify_cover_no_radio_m},
                                {"planar_cover_no_radio_m", cfg.planar_cover_no_radio_m}})
    if (!(v >= 0) || !std::isfinite(v))
      throw UsageError(std::string("RelocConfig: ") + name + " must be a finite number >= 0 (0 = off), not " +
                       std::to_string(v));
  if (cfg.radio_answer_refine &&
      (!(cfg.radio_answer_refine_radius_m >= 0) || !std::isfinite(cfg.radio_answer_refine_radius_m)))
    throw UsageError("RelocConfig: radio_answer_refine_radius_m must be a finite number >= 0, not " +
                     std::to_string(cfg.radio_answer_refine_radius_m));
  impl_->cfg = cfg;
  if (!(impl_->cfg.noise.max_range_m > 0)) impl_->cfg.noise.max_range_m = map.lidar_model.max_range_m;
  if (!(impl_->cfg.profile_check.range_m > 0)) impl_->cfg.profile_check.range_m = impl_->cfg.noise.max_range_m;
  impl_->extractor = make_extractor(map.extractor_name, map.lidar_model, map.extractor_params_json);
  impl_->places = std::make_unique<PlaceIndex>(q_vectors(map.descriptors));
  impl_->wifi = std::make_unique<WifiIndex>(map.fingerprints, cfg.wifi);
  estimate_wifi_position({}, {}, cfg.wifi.scorer, cfg.wifi_position);  // refuses an invalid configuration now
  impl_->weak_for_map = weak_test_for_map(impl_->cfg.weak, map.fingerprints);
  impl_->map = std::move(map);
  const bool planar = impl_->map.lidar_model.rings == 1;  // a 2-D scanner: the planar_* settings
  impl_->cover_spacing_m = planar ? impl_->cfg.planar_cover_no_radio_m : impl_->cfg.verify_cover_no_radio_m;
  if (impl_->cover_spacing_m > 0)
    impl_->cover_keyframes =
        covering_keyframes(impl_->map.keyframe_poses, impl_->map.keyframe_stamps, impl_->cover_spacing_m);
  if (local_radio_on(impl_->cfg))
    impl_->fingerprint_grid =
        std::make_unique<FingerprintGrid>(impl_->map.fingerprints, impl_->cfg.verify_local_radio_radius_m);
  if (impl_->cfg.run_verification && !impl_->map.map_cloud.empty()) {
    ScanMatchConfig vc = impl_->cfg.verification;  // the map score sees what the map's sensor sees
    vc.fov_deg = std::clamp(std::min(vc.fov_deg, impl_->map.lidar_model.azimuth_fov_deg), 1.0, 360.0);
    if (planar) {  // a 2-D scanner: its descriptor's heading is no prior
      if (impl_->cfg.planar_yaw_window_deg > 0) vc.yaw_window_deg = impl_->cfg.planar_yaw_window_deg;
      if (impl_->cfg.planar_yaw_step_deg > 0) vc.yaw_step_deg = impl_->cfg.planar_yaw_step_deg;
      if (impl_->cfg.planar_levels > 0) vc.levels = impl_->cfg.planar_levels;
    }
    impl_->matcher = std::make_unique<ScanMatcher>(impl_->map.map_cloud, vc, impl_->map.map_cloud_stamps);
    if (impl_->cfg.run_profile_check &&
        impl_->cfg.profile_check.off_horizon_max_deg > impl_->cfg.profile_check.max_elevation_deg)
      impl_->heights = std::make_unique<ColumnHeights>(impl_->map.map_cloud, impl_->map.map_cloud_stamps);
  }
  if (impl_->map.map_cloud_stamps.empty()) {
    // The registration target (downsampled map, k-d tree, covariances) is built once here, not on every query; the
    // map cloud itself is then dropped (the matcher keeps what it needs).
    if (impl_->cfg.run_registration && !impl_->map.map_cloud.empty()) {
      impl_->target = RegistrationTarget(impl_->map.map_cloud, impl_->cfg.registration);
      impl_->map.map_cloud = impl_->target.points();
    }
  } else {
    // A stamped map: its earliest point per voxel, in stamp order, so that the map before a stamp is a prefix (the
    // target is built per query from that prefix).
    std::vector<Eigen::Vector3f> pts;
    const double leaf = impl_->cfg.registration.map_voxel_m > 0 ? impl_->cfg.registration.map_voxel_m : 1e-3;
    stamped_downsample(impl_->map.map_cloud, impl_->map.map_cloud_stamps, leaf, pts, impl_->reg_stamps);
    impl_->map.map_cloud = std::move(pts);
    impl_->map.map_cloud_stamps = impl_->reg_stamps;
  }
}
Relocalizer::~Relocalizer() = default;
Relocalizer::Relocalizer(Relocalizer&&) noexcept = default;
Relocalizer& Relocalizer::operator=(Relocalizer&&) noexcept = default;

const MapData& Relocalizer::map() const { return impl_->map; }
const RelocConfig& Relocalizer::config() const { return impl_->cfg; }
const DescriptorExtractor& Relocalizer::extractor() const { return *impl_->extractor; }

QueryResult Relocalizer::query(const LidarScan& scan, const WifiScan& wifi, const QueryOptions& options) const {
  const auto t0 = Clock::now();
  const RangeImage image = impl_->extractor->project(scan);
  const double t_proj = ms_since(t0);
  QueryResult r = query(image, scan.points, wifi, options);
  r.time_ms.descriptor += t_proj;
  r.time_ms.total += t_proj;
  return r;
}

QueryResult Relocalizer::query(const RangeImage& image, const std::vector<Eigen::Vector3f>& scan_points,
                               const WifiScan& wifi, const QueryOptions& options) const {
  const Impl& m = *impl_;
  const RelocConfig& cfg = m.cfg;
  const double before = options.map_before_stamp;
  if (before < kInf && m.map.keyframe_stamps.empty() && !m.map.keyframe_poses.empty())
    throw UsageError("a query against the map before a stamp needs the keyframes' stamps (MapData::keyframe_stamps)");
  QueryResult r;
  r.map_before_stamp = before;
  const auto t_all = Clock::now();

  // (A) descriptor, k-d tree top-k.
  auto t0 = Clock::now();
  r.descriptor = m.extractor->extract(image);
  r.time_ms.descriptor = ms_since(t0);
  t0 = Clock::now();
  {
    // A two-stage extractor (fourier by default, Scan Context): the tree's first rerank_candidates() re-ranked by
    // compare()'s distance.
    const std::size_t rk = m.extractor->rerank_candidates();
    std::vector<PlaceMatch> pms = m.lidar_knn(r.descriptor.q, std::max(cfg.report_k, rk), before);
    std::vector<double> dist(pms.size());
    for (std::size_t i = 0; i < pms.size(); ++i)
      dist[i] = i < rk ? m.extractor->rerank_distance(m.map.descriptors[pms[i].index], r.descriptor)
                       : static_cast<double>(pms[i].distance);
    std::vector<std::size_t> order(pms.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    const std::size_t head = std::min(rk, order.size());
    std::stable_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(head),
                     [&](std::size_t a, std::size_t b) { return dist[a] < dist[b]; });
    for (std::size_t i = 0; i < order.size() && i < cfg.report_k; ++i) {
      const PlaceMatch& pm = pms[order[i]];
      r.lidar.push_back({pm.index, m.map.keyframe_poses[pm.index].translation(), dist[order[i]]});
    }
  }
  r.time_ms.lidar_search = ms_since(t0);

  // (B) Wi-Fi top-k through the inverted index.
  t0 = Clock::now();
  m.wifi_stage(wifi, before, r);
  r.time_ms.wifi_search = ms_since(t0);

  // (C) evaluation and selection.
  t0 = Clock::now();
  r.noise = lidar_noise_test(image, cfg.noise);
  r.weak = m.weak_test(wifi, r);
  const bool noisy = cfg.use_noise_test && r.noise.noisy;
  const bool weak = cfg.use_weak_test && r.weak.weak;
  r.selection = m.select(r, noisy, weak);
  r.time_ms.selection = ms_since(t0);

  // Verification of the first candidates by scan matching against the map.
  t0 = Clock::now();
  Impl::AfterSelection placed = m.place(r.selection, r, image, wifi, noisy, weak);
  r.verification = std::move(placed.verification);
  r.profile_check = std::move(placed.profile_check);
  const bool at_estimate = placed.at_estimate;
  r.time_ms.verification = ms_since(t0);

  // (D) yaw prior from w, GICP around the best candidate (from its verified pose when there is one).
  t0 = Clock::now();
  if (!r.selection.candidates.empty() && !m.map.keyframe_poses.empty()) {
    const FusedCandidate& best = r.selection.candidates.front();
    r.has_pose = true;
    const bool verified = r.verification.attempted && !r.verification.entries.empty();
    r.anchor_keyframe = verified ? r.verification.entries.front().anchor_keyframe : m.anchor_of(best, before);
    r.yaw_prior_rad = m.extractor->yaw_between(m.map.descriptors[r.anchor_keyframe], r.descriptor);
    if (verified) {
      r.T_map_robot_guess = r.verification.entries.front().match.T_map_robot;
    } else if (r.profile_check.attempted) {  // the check's pose: its position and heading
      r.T_map_robot_guess = Eigen::Isometry3d::Identity();
      r.T_map_robot_guess.translation() = r.profile_check.entries.front().position;
      r.T_map_robot_guess.linear() =
          Eigen::AngleAxisd(r.profile_check.entries.front().yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    } else {
      r.T_map_robot_guess =
          m.map.keyframe_poses[r.anchor_keyframe] * Eigen::AngleAxisd(r.yaw_prior_rad, Eigen::Vector3d::UnitZ());
      // The radio's estimate lies between map places: the guess is there, at its nearest keyframe's height.
      if (at_estimate) r.T_map_robot_guess.translation().head<2>() = best.position_map.head<2>();
    }
    // A stamped map: the target is the map before the query's stamp (all of it without a bound).
    RegistrationTarget prefix;
    const RegistrationTarget* target = &m.target;
    if (cfg.run_registration && !m.reg_stamps.empty()) {
      const auto n = static_cast<std::size_t>(std::lower_bound(m.reg_stamps.begin(), m.reg_stamps.end(), before) -
                                              m.reg_stamps.begin());
      if (n > 0)
        prefix =
            RegistrationTarget(std::vector<Eigen::Vector3f>(m.map.map_cloud.begin(),
                                                            m.map.map_cloud.begin() + static_cast<std::ptrdiff_t>(n)),
                               cfg.registration);
      target = &prefix;
    }
    if (cfg.run_registration && !m.map.map_cloud.empty() && (before < kInf) && m.reg_stamps.empty()) {
      r.registration.T_map_robot = r.T_map_robot_guess;
      r.registration.reason = "the map cloud has no stamps: it cannot be registered to as it was before the query";
    } else if (cfg.run_registration && target->size() > 0) {
      RegistrationConfig rc = cfg.registration;
      if (!verified) rc.max_move_m = rc.max_turn_deg = 0.0;  // an unverified guess may be metres off: not checked
      // An ambiguous verification: its runner-up registered as well as the winner means the answer is not known.
      // The runner-up is registered only when the winner converged; with registration_threads >= 2 it is registered
      // on a second thread beside the winner (and dropped if the winner did not converge): the same answers.
      const auto& ve = r.verification.entries;
      const bool ambiguous = verified && ve.size() >= 2 && cfg.ambiguity_margin > 0 &&
                             ve[0].match.score - ve[1].match.score < cfg.ambiguity_margin;
      RegistrationResult runner_up;
      const auto register_runner_up = [&] {
        runner_up = register_scan(scan_points, *target, ve[1].match.T_map_robot, rc);
      };
      std::exception_ptr runner_up_error;
      std::thread helper;
      if (ambiguous && cfg.registration_threads >= 2) {
        try {
          helper = std::thread([&] {
            try {
              register_runner_up();
            } catch (...) {
              runner_up_error = std::current_exception();
            }
          });
        } catch (const std::system_error&) {  // no thread to spare: registered after the winner below
        }
      }
      const bool in_parallel = helper.joinable();
      try {
        r.registration = register_scan(scan_points, *target, r.T_map_robot_guess, rc);
      } catch (...) {
        if (helper.joinable()) helper.join();
        throw;
      }
      if (helper.joinable()) helper.join();
      if (ambiguous && r.registration.converged) {
        if (!in_parallel)
          register_runner_up();
        else if (runner_up_error)
          std::rethrow_exception(runner_up_error);
        r.runner_up_registration = std::move(runner_up);
        const RegistrationResult& alt = r.runner_up_registration;
        if (alt.converged && alt.overlap >= r.registration.overlap && alt.fitness_m2 <= r.registration.fitness_m2) {
          char buf[256];
          std::snprintf(buf, sizeof buf,
                        "ambiguous: the verification's runner-up %.1f m away (score %.3f vs %.3f) registers as well or "
                        "better (overlap %.2f vs %.2f, fitness %.3f vs %.3f m^2)",
                        (alt.T_map_robot.translation() - r.registration.T_map_robot.translation()).norm(),
                        ve[1].match.score, ve[0].match.score, alt.overlap, r.registration.overlap, alt.fitness_m2,
                        r.registration.fitness_m2);
          r.registration.converged = false;
          r.registration.reason = buf;
        }
      }
    } else {
      r.registration.T_map_robot = r.T_map_robot_guess;
      r.registration.reason = cfg.run_registration ? "the map has no cloud" : "registration disabled";
    }
  }
  r.time_ms.registration = ms_since(t0);
  r.time_ms.total = ms_since(t_all);
  return r;
}

QueryResult Relocalizer::query_wifi(const WifiScan& wifi, const QueryOptions& options) const {
  const Impl& m = *impl_;
  const RelocConfig& cfg = m.cfg;
  QueryResult r;
  r.has_lidar = false;
  r.map_before_stamp = options.map_before_stamp;
  const auto t_all = Clock::now();
  auto t0 = Clock::now();
  m.wifi_stage(wifi, options.map_before_stamp, r);
  r.time_ms.wifi_search = ms_since(t0);
  t0 = Clock::now();
  r.weak = m.weak_test(wifi, r);
  r.selection = m.select(r, false, cfg.use_weak_test && r.weak.weak);
  if (!r.selection.candidates.empty()) {
    r.selection.reason = "no LiDAR scan: Wi-Fi candidates only";
    // Nothing compares the radio's places with a scan's here, so the answer is the Wi-Fi position estimate (the
    // Wi-Fi row's rank 1), not its best match's fingerprint; the other candidates stay at their fingerprints.
    if (r.wifi_position.valid) {
      r.selection.candidates.front().position_map = r.wifi_position.position;
      r.selection.reason = "no LiDAR scan: the Wi-Fi position estimate, then the Wi-Fi candidates";
    }
  }
  r.time_ms.selection = ms_since(t0);
  r.verification.reason = "no LiDAR scan";
  r.registration.reason = "no LiDAR scan: the answer is a place, not a pose";
  r.time_ms.total = ms_since(t_all);
  return r;
}

SelectionResult Relocalizer::reselect(const QueryResult& r, bool lidar_noisy, bool wifi_weak) const {
  return impl_->select(r, lidar_noisy, wifi_weak);
}

SelectionResult Relocalizer::reselect(const QueryResult& r, const RangeImage& image, const WifiScan& wifi,
                                      bool lidar_noisy, bool wifi_weak) const {
  SelectionResult s = impl_->select(r, lidar_noisy, wifi_weak);
  if (r.has_lidar) impl_->place(s, r, image, wifi, lidar_noisy, wifi_weak);
  return s;
}

double wifi_support(const Eigen::Vector3d& p, const std::vector<WifiCandidate>& wifi, std::size_t k, double sigma_m) {
  if (!(sigma_m > 0)) throw UsageError("wifi_support: sigma must be positive");
  double num = 0.0, den = 0.0;
  for (std::size_t j = 0; j < wifi.size() && j < k; ++j) {
    const double wj = 1.0 / static_cast<double>(j + 1);
    num += wj * std::exp(-(wifi[j].position_map - p).head<2>().squaredNorm() / (2.0 * sigma_m * sigma_m));
    den += wj;
  }
  return den > 0 ? num / den : 0.0;
}

FingerprintGrid::FingerprintGrid(const std::vector<Fingerprint>& fingerprints, double cell_m) : cell_m_(cell_m) {
  if (!(cell_m > 0)) throw UsageError("FingerprintGrid: the cell must be positive");
  xy_.reserve(fingerprints.size());
  for (std::size_t i = 0; i < fingerprints.size(); ++i) {
    const Eigen::Vector2d q = fingerprints[i].position_map.head<2>();
    xy_.push_back(q);
    if (!q.allFinite()) continue;  // within nothing, as the plain distance test finds it
    cells_[key(static_cast<std::int64_t>(std::floor(q.x() / cell_m_)),
               static_cast<std::int64_t>(std::floor(q.y() / cell_m_)))]
        .push_back(i);
  }
}

std::int64_t FingerprintGrid::key(std::int64_t ix, std::int64_t iy) const { return detail::cell_key(ix, iy); }

std::vector<std::size_t> FingerprintGrid::within(const Eigen::Vector3d& p, double radius_m) const {
  std::vector<std::size_t> out;
  if (!(radius_m >= 0) || !p.allFinite()) return out;
  const Eigen::Vector2d c = p.head<2>();
  const auto lo = [&](double v) { return static_cast<std::int64_t>(std::floor((v - radius_m) / cell_m_)); };
  const auto hi = [&](double v) { return static_cast<std::int64_t>(std::floor((v + radius_m) / cell_m_)); };
  for (std::int64_t ix = lo(c.x()); ix <= hi(c.x()); ++ix)
    for (std::int64_t iy = lo(c.y()); iy <= hi(c.y()); ++iy) {
      const auto it = cells_.find(key(ix, iy));
      if (it == cells_.end()) continue;
      for (const std::size_t i : it->second)
        if ((xy_[i] - c).squaredNorm() <= radius_m * radius_m) out.push_back(i);
    }
  std::sort(out.begin(), out.end());
  return out;
}

std::optional<double> local_radio_disagreement_db(const WifiScan& scan, const std::vector<Fingerprint>& fingerprints,
                                                  const Eigen::Vector3d& p, double radius_m, double cap_db,
                                                  double before, const FingerprintGrid* grid) {
  if (!(radius_m > 0) || !(cap_db > 0))
    throw UsageError("local_radio_disagreement_db: radius and cap must be positive");
  if (scan.readings.empty()) return std::nullopt;
  std::vector<double> best(scan.readings.size(), cap_db);
  bool any = false;
  const double r2 = radius_m * radius_m;
  const auto visit = [&](const Fingerprint& f) {
    if (!(f.stamp < before) || !((f.position_map - p).head<2>().squaredNorm() <= r2)) return;
    any = true;
    for (std::size_t i = 0; i < scan.readings.size(); ++i)
      for (const ApReading& a : f.readings)
        if (a.mac == scan.readings[i].mac)
          best[i] = std::min(best[i], static_cast<double>(std::abs(a.rssi_dbm - scan.readings[i].rssi_dbm)));
  };
  if (grid) {
    for (const std::size_t j : grid->within(p, radius_m)) visit(fingerprints[j]);
  } else {
    for (const Fingerprint& f : fingerprints) visit(f);
  }
  if (!any) return std::nullopt;
  double sum = 0.0;
  for (const double b : best) sum += b;
  return sum / static_cast<double>(best.size());
}

namespace {

/// Back-projects every pixel of `image` (pixel centres; empty pixels NaN), aligned with image.range.
std::vector<Eigen::Vector3f> pixel_points(const RangeImage& image, const LidarModel& model) {
  std::vector<Eigen::Vector3f> p(image.range.size(), Eigen::Vector3f::Constant(std::nanf("")));
  constexpr double kDeg = kPi / 180.0;
  for (int r = 0; r < image.rows; ++r) {
    const double el = model.ring_elevation_deg(model.rings - 1 - r) * kDeg;
    for (int c = 0; c < image.cols; ++c) {
      const float v = image.at(r, c);
      if (v < 0.0f) continue;
      const double az = (180.0 - 360.0 * (c + 0.5) / image.cols) * kDeg;
      p[static_cast<std::size_t>(r) * image.cols + c] =
          Eigen::Vector3f(static_cast<float>(v * std::cos(el) * std::cos(az)),
                          static_cast<float>(v * std::cos(el) * std::sin(az)), static_cast<float>(v * std::sin(el)));
    }
  }
  return p;
}

}  // namespace

std::vector<Eigen::Vector3f> vertical_surface_points(const RangeImage& image, const LidarModel& model) {
  const std::vector<Eigen::Vector3f> all = pixel_points(image, model);
  std::vector<Eigen::Vector3f> out;
  out.reserve(all.size());
  const float slope = 0.577f;  // tan(30 deg)
  for (int r = 0; r < image.rows; ++r)
    for (int c = 0; c < image.cols; ++c) {
      const Eigen::Vector3f& p = all[static_cast<std::size_t>(r) * image.cols + c];
      if (!p.allFinite()) continue;
      bool horizontal = false;
      for (const int rr : {r - 1, r + 1}) {
        if (rr < 0 || rr >= image.rows) continue;
        const Eigen::Vector3f& q = all[static_cast<std::size_t>(rr) * image.cols + c];
        if (!q.allFinite()) continue;
        const float drh = std::abs(std::hypot(p.x(), p.y()) - std::hypot(q.x(), q.y()));
        horizontal = horizontal || std::abs(p.z() - q.z()) < slope * drh;
      }
      if (!horizontal) out.push_back(p);
    }
  return out;
}

std::vector<Eigen::Vector3f> range_image_points(const RangeImage& image, const LidarModel& model) {
  std::vector<Eigen::Vector3f> pts;
  for (const auto& p : pixel_points(image, model))
    if (p.allFinite()) pts.push_back(p);
  return pts;
}

std::vector<std::size_t> covering_keyframes(const std::vector<Eigen::Isometry3d>& poses,
                                            const std::vector<double>& stamps, double spacing_m) {
  if (!(spacing_m > 0) || !std::isfinite(spacing_m))
    throw UsageError("covering_keyframes: the spacing must be > 0 and finite, not " + std::to_string(spacing_m));
  if (!stamps.empty() && stamps.size() != poses.size())
    throw UsageError("covering_keyframes: " + std::to_string(stamps.size()) + " stamps for " +
                     std::to_string(poses.size()) + " keyframes");
  std::vector<std::size_t> order(poses.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  if (!stamps.empty())
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return stamps[a] < stamps[b]; });
  // A grid of cells at least spacing_m wide: a keyframe within spacing_m of a taken one lies in its cell or a
  // neighbour (a key shared by two cells only adds distance checks).
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> grid;
  const auto key = [](std::int64_t cx, std::int64_t cy) {
    return static_cast<std::uint64_t>(cx) * 0x9E3779B97F4A7C15ull ^ static_cast<std::uint64_t>(cy);
  };
  const double cell = std::max(spacing_m, 1e-3), s2 = spacing_m * spacing_m;
  std::vector<std::size_t> out;
  for (std::size_t i : order) {
    const Eigen::Vector3d p = poses[i].translation();
    if (!p.allFinite() || std::abs(p.x()) > 1e9 || std::abs(p.y()) > 1e9) continue;
    const auto cx = static_cast<std::int64_t>(std::floor(p.x() / cell));
    const auto cy = static_cast<std::int64_t>(std::floor(p.y() / cell));
    bool covered = false;
    for (std::int64_t dx = -1; dx <= 1 && !covered; ++dx)
      for (std::int64_t dy = -1; dy <= 1 && !covered; ++dy) {
        const auto it = grid.find(key(cx + dx, cy + dy));
        if (it == grid.end()) continue;
        for (std::size_t j : it->second) covered = covered || (poses[j].translation() - p).head<2>().squaredNorm() < s2;
      }
    if (covered) continue;
    grid[key(cx, cy)].push_back(i);
    out.push_back(i);
  }
  return out;
}

}  // namespace radiomap::reloc
