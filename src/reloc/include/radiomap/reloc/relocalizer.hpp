#pragma once
/// @file relocalizer.hpp
/// The online relocalization of method.md (A-D) over plain map data: one LiDAR scan + one Wi-Fi scan ->
/// T_map_robot, with every modality's candidates, the branch taken and why, the registration and stage times.
///
///     descriptor   = extractor.extract(range image)                      (A 1-2)
///     K_l          = k-d tree top-k over the map's q                      (A 3)
///                    (two-stage extractors: the first ones re-ranked by DescriptorExtractor::compare())
///     K_w          = Wi-Fi index top-k                                    (B)
///     noisy, weak  = Immerkaer test on the image, weak-signal test        (C)
///     K_f          = switching rule / intersection by place              (C)
///     verification = the first verify_k of K_f (verify_k_lidar_only in the lidar_only branch, verify_k_no_radio
///                    when the query has no Wi-Fi at all) and the extra
///                    seeds (the first verify_extra_k of K_w and of K_l away from those) moved by correlative scan
///                    matching of the range image's vertical-surface points against the map around each
///                    (scan_match.hpp) and ordered by score x their Wi-Fi support (verify_wifi_floor;
///                    verify_wifi_weak_weight where the radio is weak) x the agreement of the map's own
///                    fingerprints there with the query's scan (verify_local_radio_*); skipped
///                    when the LiDAR is noisy
///     radio answer = a noisy scan that only the radio places (wifi_only, not checked): K_f[0] at the Wi-Fi
///                    position estimate, moved by the profile check within radio_answer_refine_radius_m
///     T_map_robot  = GICP(scan, map, from the verified pose of K_f[0])    (D)
///
/// A Relocalizer is immutable after construction; query() is thread-safe.
#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "radiomap/descriptor.hpp"
#include "radiomap/reloc/place_index.hpp"
#include "radiomap/reloc/profile_check.hpp"
#include "radiomap/reloc/registration.hpp"
#include "radiomap/reloc/scan_match.hpp"
#include "radiomap/reloc/selection.hpp"
#include "radiomap/reloc/wifi.hpp"
#include "radiomap/reloc/wifi_position.hpp"

namespace radiomap::reloc {

/// Everything the engine needs from a map, as plain data (a maps::Store is bound by map_data_from_store()).
struct MapData {
  LidarModel lidar_model;
  std::string extractor_name = "fourier";
  std::string extractor_params_json;              ///< "" = the extractor's defaults
  std::vector<Eigen::Isometry3d> keyframe_poses;  ///< T_map_robot of each keyframe
  std::vector<Descriptor> descriptors;            ///< aligned with keyframe_poses
  std::vector<Fingerprint> fingerprints;
  std::vector<Eigen::Vector3f> map_cloud;  ///< [m] map frame (registration target); may be empty
  /// Stamps, for queries against the map as it was before a time (QueryOptions::map_before_stamp, the self-query
  /// protocols): keyframe_stamps [s] aligned with keyframe_poses (a fingerprint's is its own stamp), and
  /// map_cloud_stamps [s] per map_cloud point, the earliest observation it stands for. Empty = not stamped.
  std::vector<double> keyframe_stamps;
  std::vector<double> map_cloud_stamps;
};

/// Per-query options.
struct QueryOptions {
  /// [s] relocalize against the map as it was before this stamp: only keyframes, fingerprints and map points
  /// observed before it are candidates, verified against or registered to (+inf: the whole map). A finite bound
  /// needs a stamped map (MapData); without map_cloud_stamps the verification and registration are skipped and
  /// say why.
  double map_before_stamp = std::numeric_limits<double>::infinity();
};

struct RelocConfig {
  std::size_t report_k = 25;         ///< [-] candidates kept per modality (for recall@N up to this N)
  SelectionConfig selection;         ///< K_l / K_w sizes taken into the intersection, agreement radius
  WifiConfig wifi;                   ///< scorer and its parameters
  WifiPositionConfig wifi_position;  ///< where Wi-Fi alone places the query (wifi_position.hpp)
  LidarNoiseConfig noise;            ///< max_range_m <= 0 means: the map's LiDAR model max range
  bool use_noise_test = true;        ///< false: the LiDAR candidates are never discarded
  WifiWeakConfig weak;
  bool use_weak_test = true;     ///< false: the Wi-Fi candidates are never discarded
  ScanMatchConfig verification;  ///< the correlative scan matcher of the verification step
  bool run_verification = true;  ///< false: K_f is the selection's, as in the paper (the "selection only" row)
  std::size_t verify_k = 5;      ///< [-] candidates of K_f verified (each one the centre of a search window)
  /// [-] verify_k of a query whose K_f is K_l alone (the lidar_only branch: Wi-Fi weak or absent), where no radio
  /// narrowed the candidates and the right place often ranks 5th-10th (0 = verify_k)
  std::size_t verify_k_lidar_only = 10;
  /// [-] verify_k of a lidar_only query that carries no Wi-Fi at all (a LiDAR-only run, a radio-free robot): no
  /// support orders its seeds and no Wi-Fi candidate adds any, the scan match alone tells the places apart, and
  /// deeper pays (the real 2-D logs: docs/evaluation.md); where the radio is present but weak, its support still
  /// orders the seeds and deeper lists only add look-alikes (0 = verify_k_lidar_only)
  std::size_t verify_k_no_radio = 20;
  /// [m] > 0: a query that carries no Wi-Fi at all is also verified around seeds that cover the map: one at each
  /// covering keyframe (covering_keyframes() at this spacing, observed before the query's stamp bound) farther than
  /// this from every seed already taken; every place within verification.search_radius_m - this of a keyframe then
  /// lies in some seed's window, and the scan match searches the whole map. For a multi-ring (3-D) scanner, where
  /// the descriptor's first verify_k_no_radio hold the right place (the mine without its radio: 2 queries gained, 2
  /// lost of 177, at 16x the query's time), 0 = off; a single-ring scanner's is planar_cover_no_radio_m.
  double verify_cover_no_radio_m = 0.0;
  /// [m] verify_cover_no_radio_m for a single-ring (2-D) scanner. A 2-D scan's descriptor misses the right place
  /// often (the intel log: no seed within 6 m of the truth in 178 of the 251 misses of K_l's first 20), and with no
  /// radio nothing else can bring it; the scan match, over every heading, tells it apart once it is searched
  /// (docs/evaluation.md, "Covering the map"). 0 = off.
  double planar_cover_no_radio_m = 3.0;
  /// [-] at most this many covering seeds per query: where more are left, those whose keyframes' descriptors are
  /// nearest the query's (0 = no limit). A 2-D map of a few hundred metres of paths needs 30-400 at 3 m (intel 40,
  /// freiburg-079 32, infinite-corridor 374), a kilometre of tunnels more, and each seed costs a search.
  std::size_t verify_cover_max_seeds = 400;
  /// the verification's displacement prior (verification.displacement_weight_per_m) only in the fused branch, where
  /// the selection put each seed where a LiDAR and a Wi-Fi candidate agree; false: in every branch. In the
  /// lidar_only branch (radio weak or absent) the seeds are K_l's places alone, which a descriptor puts metres from
  /// a look-alike place rather than at it: there the prior lost more queries than it gained (the warehouse 12 / 16,
  /// the real 2-D logs 1.1 points mean; docs/evaluation.md, "A displacement prior")
  bool verify_displacement_prior_fused_only = true;
  /// [-] also verified: the first verify_extra_k Wi-Fi candidates and the first verify_extra_k LiDAR candidates
  /// (taken w0, l0, w1, l1, ...), each unless within verify_extra_sep_m of a place already verified, so that a right
  /// place the selection left out or ranked beyond verify_k is still scan-matched (0 = K_f's first verify_k only)
  std::size_t verify_extra_k = 3;
  double verify_extra_sep_m = 3.0;  ///< [m] horizontal distance under which an extra seed adds nothing
  /// [-] in [0, 1]: the verified candidates are ordered by score x (floor + (1 - floor) s / s_max), s = the Wi-Fi
  /// support of the matched position (wifi_support() over the first selection.wifi_k Wi-Fi candidates, sigma =
  /// verify_wifi_sigma_factor x their spread, wifi_spread_m(), at least selection.agree_radius_min_m), s_max the best
  /// verified candidate's; 1 = by scan-match score alone. Look-alike places (rack aisles, doors every 6 m, a flat's
  /// rooms seen by a 2-D scanner) match almost equally well and the radio tells them apart; where the radio is
  /// sparse, its candidates spread wide and the support is flat.
  double verify_wifi_floor = 0.5;
  double verify_wifi_sigma_factor = 2.0;  ///< [-] the support kernel's width in Wi-Fi spreads
  /// [-] in [0, 1]: where the selection judged the radio weak (the lidar_only branch: too few APs heard, or too few
  /// shared with the best fingerprint), its support weighs this much of what it weighs otherwise: the order is by
  /// score x (F + (1 - F) s / s_max) with F = 1 - (1 - verify_wifi_floor) x this (0.75 with the defaults). One AP's
  /// candidates can sit on the right aisle or a tunnel 30 m away, and a full-weight support then outvotes a scan
  /// match that is clearly better (tunnels: 0.85 against 0.58); 1 = the radio weighs the same weak or not,
  /// 0 = a weak radio does not order the verified candidates.
  double verify_wifi_weak_weight = 0.5;
  /// [-] in [0, 1]: the map's own radio at each matched place. Each verified candidate's order value is also
  /// multiplied by floor + (1 - floor) exp(-max(0, D - D_min - tolerance) / scale) (verify_local_radio_tolerance_db,
  /// _scale_db), D its
  /// local_radio_disagreement_db() (the fingerprints within verify_local_radio_radius_m of the matched position,
  /// observed before the query's stamp bound) and D_min the lowest D over the matched seeds; a place with no
  /// fingerprint within the radius keeps 1 (the map has no radio there). The support above asks where the radio's
  /// own candidates lie; this asks whether the map heard, at the matched place itself, what the query hears. Rack
  /// aisles 5.6 m apart match within 1-3 % of each other and read their ceiling AP 38 dB apart, while a one-AP scan's
  /// candidates spread over every aisle that reads it alike. A floor near 1 only breaks near-ties: a clearly better
  /// scan match still wins where the radio is fickle (an AP missed by a scan, a mine drift whose readings change
  /// within metres). 1 (or radius 0) = off.
  double verify_local_radio_floor = 0.9;
  double verify_local_radio_radius_m = 3.0;   ///< [m] the fingerprints that are a matched place's own radio
  double verify_local_radio_scale_db = 12.0;  ///< [dB] the disagreement's scale (RSSI shadowing and noise)
  /// [dB] a disagreement within this of the best is no evidence (a scanner's reading-to-reading noise, 2-4 dB)
  double verify_local_radio_tolerance_db = 3.0;
  double verify_local_radio_cap_db = 25.0;  ///< [dB] one AP counts at most this (one the place never heard: this)
  /// [deg] the verification's yaw window (each side of the descriptor's heading) for a single-ring (2-D) scanner,
  /// in place of verification.yaw_window_deg; 180 = every heading (0 = verification's). A 2-D scan's descriptor
  /// compares one row of ranges, and its heading is no prior: of the verified seeds within 2 m of the truth, 40-63 %
  /// matched more than 15 deg off it on the real 2-D logs and 42 % on the simulated apartment's planar scanner
  /// (1-6 % on the 3-D sites), so the right place was matched at a wrong heading and lost. Every heading: intel
  /// 49.2 -> 65.3 %, freiburg-079 35.3 -> 48.5 %, infinite-corridor 29.6 -> 31.5 %, the apartment 98.9 -> 100 %
  /// (docs/evaluation.md, "Every heading for a 2-D scanner"). A 2-D slice has few points, so the circle's yaws cost
  /// a few times what the prior's 34 do.
  double planar_yaw_window_deg = 180.0;
  double planar_yaw_step_deg = 1.0;  ///< [deg] its step (0 = verification.yaw_step_deg)
  /// [-] the branch and bound's levels for the single-ring scanner's search (work, not answers: a circle of yaws
  /// is cheaper with one more level); 0 = verification.levels
  int planar_levels = 2;
  // verify_k_lidar_only, verify_extra_k, verify_wifi_floor and verify_wifi_sigma_factor were chosen together on
  // every example site x 3 seeds and the real 2-D logs (docs/evaluation.md, "The verification's seeds and order"),
  // verify_k_no_radio on the same after the matcher's speed-up ("The verification's depth, radius and range"),
  // verify_wifi_weak_weight on the same ("A weak radio's support"), verify_local_radio_* on the same ("The map's radio
  // at each matched place").
  /// Where the LiDAR is flagged noisy and the radio weak (the union_fallback branch of both flags), the profile check
  /// (profile_check.hpp) orders the radio's first profile_check.k candidates (profile_check_wifi_candidates) by the
  /// noisy scan's near-horizontal ranges against the map slice's wall distances, and moves each to its best position
  /// (its noise sigma: the noise test's variance x noise.max_range_m). Neither modality is trusted alone there; the
  /// radio's candidates spread over the places one AP cannot tell apart, and the check tells them apart by their walls.
  /// Measured on every example site x 3 seeds (docs/evaluation.md, "A noisy scan's range profile"); where the radio is
  /// neither weak nor scattered (profile_check_spread_m) it is not run: there its candidates are right more often than
  /// the check.
  bool run_profile_check = true;
  /// [m] the profile check also runs on a noisy scan whose radio is not weak but cannot place it: its Wi-Fi
  /// candidates spread (wifi_spread_m over selection.agree_spread_k) wider than this, so K_w holds places this far
  /// apart that the radio does not tell apart (0 = only where the radio is weak). The default is the agreement
  /// radius's ceiling (selection.agree_radius_max_m), the spread beyond which the selection too stops following the
  /// radio; chosen against 3, 7, 10 and 20 m on every example site x 3 seeds (docs/evaluation.md, "A scattered
  /// radio's noisy scans").
  double profile_check_spread_m = 5.0;
  /// The profile check re-orders the radio's first profile_check.k candidates (K_w), not K_f's (where the query
  /// has radio): on the noisy scans it runs on, the LiDAR's candidates are mostly the noise's, and K_f's union
  /// gives every other of its first places to them (docs/evaluation.md, "The profile check's candidates and reach").
  bool profile_check_wifi_candidates = true;
  /// [-] with profile_check_wifi_candidates, the LiDAR's first this many candidates (K_l) are checked too, each
  /// unless a radio candidate lies within profile_check.search_radius_m of it. 0 by default: 3 lost 0.5 points of
  /// the noise mean on the example sites (corridors -2.1), a noisy scan's descriptor placing few queries there
  std::size_t profile_check_lidar_k = 0;
  ProfileCheckConfig profile_check;
  /// Where the radio alone answers a query with a scan (the wifi_only branch: the LiDAR flagged noisy, so not
  /// verified, and not profile-checked), K_f[0] is placed at the Wi-Fi position estimate (wifi_position), as a
  /// Wi-Fi-only query's is (query_wifi()); its wifi_id stays the best match's, the other candidates stay at their
  /// fingerprints. false: at the best match's fingerprint. On the degraded queries of every example site x 3 seeds
  /// that the radio answered alone, the estimate was right in 9 more of 641 (docs/evaluation.md, "The radio's answer
  /// to a noisy scan").
  bool radio_answer_at_wifi_position = true;
  /// With radio_answer_at_wifi_position, that answer is then refined by the noisy scan itself: the profile check
  /// with the estimate its only candidate, over the positions of its grid (profile_check.search_step_m) within
  /// radio_answer_refine_radius_m of it, at every heading; the answer is its best pose (the registration's guess
  /// takes its heading too). A radio sure enough not to be checked is still often 3-5 m off (the misses of the
  /// degraded queries it answered: 46 of 67 within 5 m).
  bool radio_answer_refine = true;
  /// [m] >= 0: the refinement's reach. 1 m (the grid's 4 neighbours): under 12-15 m of noise per return the
  /// check's moves of 2 m took more right answers away than they brought where glass and open halls fit the slice
  /// worst (the atrium 9 / 3, the office 7 / 5); chosen among 1, 1.5, 2 and 3 m on every example site x 3 seeds
  /// ("The radio's answer to a noisy scan").
  double radio_answer_refine_radius_m = 1.0;
  RegistrationConfig registration;  ///< max_move_m / max_turn_deg apply only from a verified pose
  bool run_registration = true;     ///< false: the pose is the candidate keyframe's pose with the yaw prior
  /// [-] when the verification's winner scores less than this above its runner-up (scan-match scores; a winner
  /// the Wi-Fi order put first may score below it), the runner-up is registered too; if it registers as well
  /// (fitness no worse), the answer is ambiguous: "not converged" (0 = never)
  double ambiguity_margin = 0.05;
  /// [-] 2 or more registers an ambiguous verification's runner-up on a second thread beside the winner, so
  /// that the two registrations cost one's time (the answers do not depend on it; 0 or 1 = one after the other)
  std::size_t registration_threads = 2;
  RelocConfig() {
    noise.max_range_m = 0.0;
    // From a verified pose, GICP moving further than this is a slide along a corridor or a heading flip, not a
    // correction (measured on both simulated sites: correct results moved at most 2.1 m, turned at most 3.1 deg).
    registration.max_move_m = 3.0;
    registration.max_turn_deg = 5.0;
    // The verification sees the scan to 40 m, not the matcher's 25 m: a hall's far walls tell its look-alike rack
    // aisles apart (chosen on every example site x 3 seeds and the real 2-D logs: docs/evaluation.md).
    verification.max_range_m = 40.0;
    // Every other heading too, 2 deg apart, a pose there winning only by scoring 1 / 0.9 of the descriptor's
    // heading's best: of the verified seeds within 2 m of the truth, 23 % matched > 15 deg off the descriptor's
    // heading in the atrium (glass), 1-6 % on the other 3-D sites; a right place matched at a wrong heading was
    // lost (atrium 89.3 -> 99.0 %; chosen on every example site x 3 seeds with the weights 0.8, 0.9, 1:
    // docs/evaluation.md, "Every heading"). Two branch-and-bound levels: the circle's ~170 yaws cost least so
    // (work, not answers).
    verification.other_headings_weight = 0.9;
    verification.other_headings_step_deg = 2.0;
    verification.levels = 2;
    // A seed's scan match loses 0.015 per metre it moves: of two poses that match alike one door period or one rack
    // aisle apart, the one the selection put the seed nearer wins (a 6 m slide costs 0.09; the right pose of a seed
    // 2-3 m off still wins wherever the map is not periodic). Chosen on every example site x 3 seeds with 0.005,
    // 0.01, 0.015, 0.02 (0.02 loses the corridors' seed 1 a query), then checked on the held-out grid
    // (docs/evaluation.md, "A displacement prior").
    verification.displacement_weight_per_m = 0.015;
  }
};

struct LidarCandidate {
  std::size_t keyframe = 0;
  Eigen::Vector3d position_map = Eigen::Vector3d::Zero();
  /// descriptor distance ||q_map - q_query||; the reported score is -distance. A two-stage extractor's first
  /// rerank_candidates() (descriptor.hpp) carry compare()'s distance instead, and are ordered by it.
  double distance = 0.0;
};

struct WifiCandidate {
  std::size_t fingerprint = 0;
  Eigen::Vector3d position_map = Eigen::Vector3d::Zero();
  double score = 0.0;  ///< the scorer's value (higher = better)
  int shared_aps = 0;
};

/// Wall-clock time of each stage of one query [ms] (a "timing" field: not part of deterministic outputs).
struct StageTimes {
  double descriptor = 0, lidar_search = 0, wifi_search = 0, selection = 0, verification = 0, registration = 0,
         total = 0;
};

/// What the verification step did to K_f.
struct VerificationResult {
  bool attempted = false;  ///< false: disabled, the LiDAR is noisy, no candidate, or too few points (reason)
  std::string reason;      ///< why not attempted; "" when attempted
  std::size_t query_points = 0, poses_scored = 0;
  struct Entry {
    std::size_t selection_rank = 0;                           ///< 0-based rank of this candidate in the selection's K_f
    std::size_t anchor_keyframe = 0;                          ///< the keyframe whose w gave the heading prior
    Eigen::Vector3d seed_position = Eigen::Vector3d::Zero();  ///< [m] the candidate's position before matching
    SeedMatch match;                                          ///< the best pose in its window and its score
    bool extra = false;       ///< a seed beyond K_f's first verify_k (RelocConfig::verify_extra_k); selection_rank
                              ///< is then its place in the list of seeds
    bool cover = false;       ///< also extra: a seed that covers the map (RelocConfig::verify_cover_no_radio_m)
    double wifi_support = 0;  ///< [0, 1] wifi_support() of the matched position (0 without Wi-Fi candidates)
    /// [dB] local_radio_disagreement_db() of the matched position; none where the map has no fingerprint near it,
    /// the query no reading, or the term is off
    std::optional<double> local_radio_db;
    double local_radio_factor = 1;  ///< [-] the order's factor from local_radio_db (RelocConfig::verify_local_radio_*)
    double ordered_by =
        0;  ///< the value the verified order sorts by: the score x the support's and local radio's factors
  };
  std::vector<Entry> entries;   ///< in the verified order (best score first); duplicates merged away
  double wifi_support_max = 0;  ///< the highest wifi_support over every matched seed (duplicates included)
  /// [-] the floor F of the order actually applied (verify_wifi_floor, or raised by verify_wifi_weak_weight where the
  /// radio was judged weak); 1 when no support ordered the candidates
  double wifi_floor = 1;
  /// [dB] the lowest local_radio_db over every matched seed (duplicates included): D_min of the local radio's factor;
  /// none where no seed had one
  std::optional<double> local_radio_db_min;
};

struct QueryResult {
  bool has_lidar = true;  ///< false: a Wi-Fi-only query (no LiDAR stage ran)
  double map_before_stamp = std::numeric_limits<double>::infinity();  ///< [s] QueryOptions::map_before_stamp
  Descriptor descriptor;                                              ///< of the query scan
  std::vector<LidarCandidate> lidar;                                  ///< K_l (report_k)
  std::vector<WifiCandidate> wifi;  ///< K_w (report_k), each at its fingerprint's position
  /// Where Wi-Fi alone places the query (RelocConfig::wifi_position, by default a kernel-weighted mean of the best
  /// matches): the Wi-Fi row's rank-1 answer. The selection compares places, so it uses the candidates' own
  /// fingerprint positions, not this.
  WifiPositionEstimate wifi_position;
  LidarNoiseResult noise;
  WifiWeakResult weak;
  SelectionResult selection;        ///< branch, reason, K_f (after verification: re-ranked, verified positions)
  VerificationResult verification;  ///< the scan-matching step between selection and registration
  /// the profile check of a noisy scan whose radio is weak or scattered (RelocConfig::run_profile_check), or the
  /// refinement of the radio's answer to one that only the radio places (radio_answer_refine: one entry, seeded at
  /// the Wi-Fi position estimate); not attempted otherwise
  ProfileCheckResult profile_check;
  bool has_pose = false;            ///< false when there is no candidate at all
  std::size_t anchor_keyframe = 0;  ///< the keyframe whose pose seeded the registration
  double yaw_prior_rad = 0.0;       ///< yaw_between(anchor, query) from w
  /// The registration's initial guess: the verified pose of K_f[0] when it was verified, else anchor pose *
  /// R_z(yaw prior).
  Eigen::Isometry3d T_map_robot_guess = Eigen::Isometry3d::Identity();
  RegistrationResult registration;  ///< its T_map_robot is the answer when has_pose
  /// The verification's runner-up registered too when the winner's margin was below ambiguity_margin (else not
  /// attempted); when it registers as well, `registration` is reported not converged ("ambiguous").
  RegistrationResult runner_up_registration;
  StageTimes time_ms;
};

class Relocalizer {
 public:
  /// Creates the extractor named by the map, the k-d tree and the Wi-Fi index. Throws UsageError when the
  /// descriptors and keyframes are not aligned or the extractor cannot be created.
  Relocalizer(MapData map, const RelocConfig& cfg);
  ~Relocalizer();
  Relocalizer(Relocalizer&&) noexcept;
  Relocalizer& operator=(Relocalizer&&) noexcept;

  /// Relocalizes one LiDAR scan (sensor = robot frame) + one Wi-Fi scan. An empty Wi-Fi scan (no reading) makes
  /// a LiDAR-only query: K_f = K_l ("lidar_only", reason "no Wi-Fi candidate"), verified as any other.
  QueryResult query(const LidarScan& scan, const WifiScan& wifi, const QueryOptions& options = {}) const;
  /// The same from an already projected (possibly degraded) range image; `scan_points` are the points used for
  /// registration (robot frame).
  QueryResult query(const RangeImage& image, const std::vector<Eigen::Vector3f>& scan_points, const WifiScan& wifi,
                    const QueryOptions& options = {}) const;
  /// A Wi-Fi-only query (no LiDAR scan): K_f = K_w ("wifi_only", reason "no LiDAR scan ..."), neither verified nor
  /// registered (has_pose = false: the answer is a place, K_f[0]). K_f[0] is placed at the Wi-Fi position estimate
  /// (wifi_position, when valid; its wifi_id stays the best match's), the others at their fingerprints: with no
  /// scan to compare places against, the estimate is the better answer (docs/evaluation.md, the ILC floors).
  QueryResult query_wifi(const WifiScan& wifi, const QueryOptions& options = {}) const;
  /// Re-runs only the selection of `r` with other switches, without the verification (the paper's rule; the
  /// evaluation's "selection only" row).
  SelectionResult reselect(const QueryResult& r, bool lidar_noisy, bool wifi_weak) const;
  /// Re-runs the selection of `r` with other switches, and the verification on the query's range `image` unless
  /// `lidar_noisy`, then what query() does after it: the profile check where wanted, the radio's answer and its
  /// refinement; used by the evaluation for the "no noise test" row.
  SelectionResult reselect(const QueryResult& r, const RangeImage& image, const WifiScan& wifi, bool lidar_noisy,
                           bool wifi_weak) const;

  const MapData& map() const;
  const RelocConfig& config() const;
  const DescriptorExtractor& extractor() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The Wi-Fi support of a place p: sum_j w_j exp(-|p - f_j|^2 / (2 sigma^2)) / sum_j w_j over the first k Wi-Fi
/// candidates f_j (horizontal distance), w_j = 1 / (j + 1): 1 when all of them are at p, 0 far from all (or
/// without candidates). Independent of the scorer's scale. Throws UsageError for sigma_m <= 0.
double wifi_support(const Eigen::Vector3d& p, const std::vector<WifiCandidate>& wifi, std::size_t k, double sigma_m);

/// The map's fingerprints bucketed by a square grid of their horizontal positions: the neighbourhoods of
/// local_radio_disagreement_db() in time independent of the map's size (one pass over every fingerprint costs
/// 1.7 ms per query at 100 000 of them; BENCHMARKS.md). Holds indices only: the vector it was built from must
/// outlive it unchanged.
class FingerprintGrid {
 public:
  /// Throws UsageError for cell_m <= 0.
  FingerprintGrid(const std::vector<Fingerprint>& fingerprints, double cell_m);
  /// The indices of the fingerprints within radius_m of p (horizontal distance), increasing.
  std::vector<std::size_t> within(const Eigen::Vector3d& p, double radius_m) const;

 private:
  double cell_m_;
  std::vector<Eigen::Vector2d> xy_;
  std::unordered_map<std::int64_t, std::vector<std::size_t>> cells_;
  std::int64_t key(std::int64_t ix, std::int64_t iy) const;
};

/// [dB] How far the map's radio at p is from a scan: the mean, over the scan's readings, of the smallest |RSSI
/// difference| to the same MAC in a fingerprint within radius_m of p (horizontal) observed before `before`, each at
/// most cap_db (a MAC none of those fingerprints heard counts cap_db). 0 when the map heard every AP there as the
/// query does. None when no such fingerprint lies within radius_m or the scan has no reading. With `grid` (built
/// from `fingerprints`) only its neighbourhood is visited; the value is the same. Throws UsageError for
/// radius_m <= 0 or cap_db <= 0.
std::optional<double> local_radio_disagreement_db(const WifiScan& scan, const std::vector<Fingerprint>& fingerprints,
                                                  const Eigen::Vector3d& p, double radius_m, double cap_db,
                                                  double before = std::numeric_limits<double>::infinity(),
                                                  const FingerprintGrid* grid = nullptr);

/// The points of a range image on surfaces steeper than 30 deg: a pixel is dropped as floor or ceiling when it and
/// its neighbour in the ring above or below (same column) differ less in height than tan(30 deg) times their
/// horizontal ranges do. A single-ring image keeps every pixel. The verification's input.
std::vector<Eigen::Vector3f> vertical_surface_points(const RangeImage& image, const LidarModel& model);

/// Back-projects a range image to points (pixel centres; empty pixels skipped), the inverse of the projection.
std::vector<Eigen::Vector3f> range_image_points(const RangeImage& image, const LidarModel& model);

/// The keyframes that cover a map (RelocConfig::verify_cover_no_radio_m): taken in stamp order (index order where
/// `stamps` is empty; equal stamps: index order), each one horizontally farther than `spacing_m` from every one
/// taken before it. So every keyframe lies within spacing_m of a covering one observed no later than itself, and
/// those observed before any stamp cover every keyframe observed before it. Keyframes whose position is not finite
/// (or beyond 1e9 m) are left out. Throws UsageError for a spacing that is not > 0 and finite, or stamps that are
/// neither empty nor one per pose.
std::vector<std::size_t> covering_keyframes(const std::vector<Eigen::Isometry3d>& poses,
                                            const std::vector<double>& stamps, double spacing_m);

}  // namespace radiomap::reloc
