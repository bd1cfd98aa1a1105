#pragma once
/// @file profile_check.hpp
/// The profile check: what a scan too noisy to verify still says about where it was taken.
///
/// Why: the noise test (selection.hpp) flags a scan whose range image is noisy, and a flagged scan neither selects
/// nor verifies: its descriptor and its surface points are noise. Where the radio is judged weak as well, the
/// selection is left with the ranked union of two lists it trusts neither of. Yet every return still measures the
/// distance to the first wall along its beam, only with a large error, and the mean of the many returns of one
/// azimuth measures it far better: the map's wall distances around a candidate, compared with those means at every
/// heading, tell places apart whose walls are metres apart (a junction from a straight tunnel, one aisle from the
/// next) even under the 12-15 m of noise of the evaluation's degradation protocol.
///
/// The contract:
/// - Query: the points (robot frame, z up) within max_elevation_deg of the horizon, and, with `heights`, those
///   within off_horizon_max_deg of it too, grouped by elevation (the band's returns one group, each ring off it one:
///   0.25 deg apart) and binned by azimuth into `azimuths` bins (bin b centred on 360 b / azimuths deg from +x towards
///   +y); per group g and bin the count n_gb and the mean range o_gb (the 3-D range of each point), and the group's
///   mean elevation theta_g.
/// - Noise model: a return reads clamp(r + e, min_range_m, max_range_m), e ~ N(0, sigma_m^2), r the true range
///   (a censored, "Tobit", Gaussian). A return read between the clamps has the density N(o; r, sigma_m^2); one read
///   at a clamp (to within float rounding) the probability P(r + e <= min_range_m), or P(r + e >= max_range_m).
/// - Map: ScanMatcher::horizontal_profile() from a position (its slice: the map's vertical surfaces within the
///   matcher's band of the candidate's height), `azimuths` rays, d_p(k) the wall's horizontal distance; a ray that
///   hits nothing within range_m reads range_m. The walls are taken as vertical: a beam of elevation theta meets
///   the wall at range d / cos(theta), unless it meets the floor or the ceiling first (`heights` at p: the beam
///   reaches the floor at horizontal distance (z_p - floor) / tan|theta|, the ceiling at (ceiling - z_p) / tan
///   theta; the band's group (theta 0), or a position whose column has no floor below / no ceiling above the
///   sensor, meets neither). Expected range r_g(k) = min(d_p(k), c_g) / cos(theta_g).
/// - Cost of a pose (position p, yaw = an integer bin shift s), with the default model (kCensoredLikelihood): minus
///   2 sigma^2 times the log-likelihood of every return, i.e. the sum over the groups and bins with returns of
///   m_gb (u_gb - r)^2 - 2 sigma_m^2 [l_gb log P(r + e <= min_range_m) + h_gb log P(r + e >= max_range_m)], r =
///   r_g(b + s), m_gb and u_gb the count and mean of the returns between the clamps, l_gb and h_gb the counts at the
///   near and the far clamp (up to a constant of the scan: the spread of the returns about their mean). A cell's
///   many clamped returns say as much as its others: under 12 m of noise a wall 3 m away sends a third of them to
///   the near clamp. With kCensoredMean (the check before 2026-12-25): n_gb (o_gb - E[clamp(r + e)])^2, n_gb, o_gb
///   the count and mean of all its returns, E[clamp] the censored mean (closed form, tabulated every 5 mm), which
///   weighs every cell alike whatever its clamping. The pose's log-likelihood: -cost / (2 sigma_m^2), relative to
///   the best pose of all candidates (the best scores 0).
/// - Per candidate: every position of a search_step_m grid within search_radius_m of it (the candidate itself
///   included), every yaw; the candidate's best pose (ties: the first position in row order, then the lowest shift).
/// - The noise level (fit_sigma, default): sigma_m as given scores a first pass; the sigma that maximises the
///   censored Gaussian's likelihood of the returns at its best pose scores the second, whose poses are the entries
///   (ProfileCheckResult::sigma_m; scan_sigma_m the one given). The map's rays are cast once for both.
/// - Prior: the candidates' input order is a ranking (the radio's, or the selection's), and the i-th (0-based) has
///   the prior probability (1 + i)^-rank_prior up to a constant: log prior -rank_prior log(1 + i).
/// - Entries: the candidates in order of log-posterior (log-likelihood + log prior), best first (ties: input
///   order), each with its best position and yaw. The noise level is refit at the most likely pose, whatever the
///   prior.
/// Deterministic; thread-safe.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <unordered_map>
#include <vector>

namespace radiomap::reloc {

class ScanMatcher;

/// The map's floor and ceiling over a horizontal grid: per cell of cell_m a side, the lowest and the highest map
/// point over it (a column of free space has the floor and the ceiling as its extremes), and the earliest stamp of
/// its points. Built once per map; the profile check reads the column under a candidate.
class ColumnHeights {
 public:
  ColumnHeights() = default;
  /// `stamps`: empty or one per point [s]. Throws UsageError for a non-positive cell or a stamp count that is
  /// neither 0 nor the points'. Non-finite points are skipped.
  ColumnHeights(const std::vector<Eigen::Vector3f>& points, const std::vector<double>& stamps, double cell_m = 1.0);
  struct Column {
    float min_z = 0;                                                ///< [m] the lowest map point over the cell
    float max_z = 0;                                                ///< [m] the highest
    double first_stamp = -std::numeric_limits<double>::infinity();  ///< [s] its earliest point's stamp
  };
  /// The column over (x, y) of p; null when no point lies over that cell, or its first point was observed at or
  /// after `before_stamp` (a map searched as it was before a time knows a column from its first observation on;
  /// its extremes are those of all its points: a floor and a ceiling do not move).
  const Column* at(const Eigen::Vector3d& p, double before_stamp = std::numeric_limits<double>::infinity()) const;
  std::size_t size() const { return cells_.size(); }
  double cell_m() const { return cell_m_; }

 private:
  std::int64_t key_of(double x, double y) const;  ///< the key of the cell holding (x, y)
  double cell_m_ = 1.0;
  std::unordered_map<std::int64_t, Column> cells_;
};

struct ProfileCheckConfig {
  /// How a pose's cost reads the returns (the contract above): the exact likelihood of the censored Gaussian, or
  /// the squared distance of each cell's mean from its censored mean
  enum class Model { kCensoredLikelihood, kCensoredMean };
  Model model = Model::kCensoredLikelihood;
  /// Refit the noise level: the sigma_m given (the noise test's, read off the clamped range image: under the
  /// protocol about 0.7 of the true one, the clamps hide the tails) is replaced by the one that makes the returns most
  /// likely under the censored Gaussian at the best pose it finds, and the candidates are scored again with it
  bool fit_sigma = true;
  std::size_t k = 10;              ///< [-] candidates of K_f checked (its first k)
  double max_elevation_deg = 5.0;  ///< [deg] returns within this of the horizon are read as the walls' (slice)
  /// [deg] with the map's ColumnHeights, the returns up to this far off the horizon are read too, each ring's
  /// expected range the wall's or the floor's / ceiling's, whichever its beam meets first (<= max_elevation_deg:
  /// none)
  double off_horizon_max_deg = 0.0;
  int azimuths = 360;  ///< [-] azimuth bins of the query and rays of the map profile (yaw step)
  /// [m] the map profile's reach; a ray with no wall within it reads this. 0 (the Relocalizer's default): the
  /// LiDAR's max range (LidarNoiseConfig::max_range_m), so that a drift's far end is not read at 40 m; profile_check()
  /// itself needs it > 0
  double range_m = 0.0;
  double search_radius_m = 2.0;  ///< [m] positions searched around each candidate
  double search_step_m = 1.0;    ///< [m] their grid step
  /// [-] >= 0: the exponent of the input order's prior, (1 + i)^-rank_prior for the i-th candidate (0 = the
  /// likelihood alone orders them). Its log, -rank_prior log(1 + i), is a few units where the likelihood's gaps run
  /// to hundreds: the scan decides, and the radio's order breaks its near-ties (the second candidate needs 3.5 more
  /// than the first, the tenth 12). Chosen among 0, 1, 2, 3, 4, 5, 6, 7, 8, 10, 20, 40 and 80 on every example
  /// site x 3 seeds under the noise protocol (4 and 5 best, 5 with the better worst site), then checked on the
  /// held-out grid (docs/evaluation.md, "The radio's answer to a noisy scan, and its order as the profile check's
  /// prior").
  double rank_prior = 5.0;
};

struct ProfileCheckResult {
  bool attempted = false;
  std::string reason;             ///< why not attempted; "" when attempted
  double sigma_m = 0;             ///< [m] the noise standard deviation of the model (refit with fit_sigma)
  double scan_sigma_m = 0;        ///< [m] the one given (the scan's noise estimate)
  std::size_t returns = 0;        ///< query returns read (within the elevation bands)
  std::size_t rings = 0;          ///< elevation groups they fall in (the band's one, and one per ring off it)
  std::size_t cells = 0;          ///< (group, bin) cells with returns: the terms of a pose's cost
  std::size_t bins = 0;           ///< azimuth bins with at least one of them
  std::size_t clamped_cells = 0;  ///< cells with a return read at a clamp (min_range_m or max_range_m)
  std::size_t poses_scored = 0;   ///< (position, yaw) poses costed, over both passes with fit_sigma
  /// [-] at the best pose, sum over the (ring, bin) cells with returns of n (o - E[clamp(r + e)])^2 (every return's
  /// mean against its censored mean, whichever the model), over cells x sigma_m^2: about 1 where the model explains
  /// the scan, more where the site departs from it (glass, clutter off the slice); scales the log-likelihoods' trust
  double chi2_per_bin = 0;
  struct Entry {
    std::size_t input_rank = 0;                               ///< the candidate's index in the input positions
    Eigen::Vector3d seed_position = Eigen::Vector3d::Zero();  ///< [m] the candidate as given
    Eigen::Vector3d position = Eigen::Vector3d::Zero();       ///< [m] its best position (z kept)
    double yaw_rad = 0;                                       ///< [rad] its best heading, in (-pi, pi]
    double log_likelihood = 0;  ///< [-] relative to the best pose of all candidates (<= 0; the best is 0)
    double log_prior = 0;       ///< [-] -rank_prior log(1 + input_rank); the order is by the two's sum
  };
  std::vector<Entry> entries;  ///< best first
};

/// The censored mean E[clamp(d + e, lo, hi)], e ~ N(0, sigma^2) (sigma > 0, lo < hi).
double censored_mean(double d, double sigma, double lo, double hi);

/// The model's name on the command line and in eval.json: "likelihood" (kCensoredLikelihood) or "mean".
std::string model_name(ProfileCheckConfig::Model model);
/// The model named `name`; throws UsageError naming it when it is neither.
ProfileCheckConfig::Model model_from_name(const std::string& name);

/// log Phi(x), Phi the standard normal CDF; finite for every finite x (an asymptotic series below -30).
double log_normal_cdf(double x);

/// Checks `positions` (map frame; z = the sensor's height there) against the query points `points_robot` under the
/// noise model above. `heights`: the map's floor and ceiling (null: only the returns within max_elevation_deg are
/// read). Not attempted (reason) when sigma_m <= 0, no position is given, or no point lies in the elevation band.
/// Throws UsageError for an invalid configuration.
ProfileCheckResult profile_check(const std::vector<Eigen::Vector3f>& points_robot, double sigma_m, double min_range_m,
                                 double max_range_m, const std::vector<Eigen::Vector3d>& positions,
                                 const ScanMatcher& map, const ProfileCheckConfig& cfg,
                                 double before_stamp = std::numeric_limits<double>::infinity(),
                                 const ColumnHeights* heights = nullptr);

}  // namespace radiomap::reloc
