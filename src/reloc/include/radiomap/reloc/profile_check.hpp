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
/// - Query: the points (robot frame, z up) within max_elevation_deg of the horizon, binned by azimuth into
///   `azimuths` bins (bin b centred on 360 b / azimuths deg from +x towards +y); per bin the count n_b and the
///   mean range o_b (the 3-D range of each point).
/// - Noise model: a return reads clamp(r + e, min_range_m, max_range_m), e ~ N(0, sigma_m^2), r the true range; so
///   a wall at horizontal distance d is expected to read the censored mean E[clamp(d + e)] (closed form).
/// - Map: ScanMatcher::horizontal_profile() from a position (its slice: the map's vertical surfaces within the
///   matcher's band of the candidate's height), `azimuths` rays; a ray that hits nothing within range_m reads
///   range_m.
/// - Cost of a pose (position p, yaw = an integer bin shift s): sum over the bins with returns of
///   n_b (o_b - E[clamp(d_p(b + s))])^2; its log-likelihood -cost / (2 sigma_m^2), relative to the best pose of all
///   candidates (the best scores 0).
/// - Per candidate: every position of a search_step_m grid within search_radius_m of it (the candidate itself
///   included), every yaw; the candidate's best pose (ties: the first position in row order, then the lowest shift).
/// - Entries: the candidates in order of log-likelihood, best first (ties: input order), each with its best
///   position and yaw.
/// Deterministic; thread-safe.
#include <Eigen/Core>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

namespace radiomap::reloc {

class ScanMatcher;

struct ProfileCheckConfig {
  std::size_t k = 10;              ///< [-] candidates of K_f checked (its first k)
  double max_elevation_deg = 5.0;  ///< [deg] returns within this of the horizon are read (walls, not floors)
  int azimuths = 360;              ///< [-] azimuth bins of the query and rays of the map profile (yaw step)
  double range_m = 40.0;           ///< [m] the map profile's reach; a ray with no wall within it reads this
  double search_radius_m = 2.0;    ///< [m] positions searched around each candidate
  double search_step_m = 1.0;      ///< [m] their grid step
};

struct ProfileCheckResult {
  bool attempted = false;
  std::string reason;       ///< why not attempted; "" when attempted
  double sigma_m = 0;       ///< [m] the noise standard deviation of the model
  std::size_t returns = 0;  ///< query returns within the elevation band
  std::size_t bins = 0;     ///< azimuth bins with at least one of them
  std::size_t poses_scored = 0;
  /// [-] the best pose's cost over bins x sigma_m^2: about 1 where the slice model explains the scan, more where the
  /// site departs from it (glass, clutter off the slice); scales the log-likelihoods' trust
  double chi2_per_bin = 0;
  struct Entry {
    std::size_t input_rank = 0;                               ///< the candidate's index in the input positions
    Eigen::Vector3d seed_position = Eigen::Vector3d::Zero();  ///< [m] the candidate as given
    Eigen::Vector3d position = Eigen::Vector3d::Zero();       ///< [m] its best position (z kept)
    double yaw_rad = 0;                                       ///< [rad] its best heading, in (-pi, pi]
    double log_likelihood = 0;  ///< [-] relative to the best pose of all candidates (<= 0; the best is 0)
  };
  std::vector<Entry> entries;  ///< best first
};

/// The censored mean E[clamp(d + e, lo, hi)], e ~ N(0, sigma^2) (sigma > 0, lo < hi).
double censored_mean(double d, double sigma, double lo, double hi);

/// Checks `positions` (map frame; z = the sensor's height there) against the query points `points_robot` under the
/// noise model above. Not attempted (reason) when sigma_m <= 0, no position is given, or no point lies in the
/// elevation band. Throws UsageError for an invalid configuration.
ProfileCheckResult profile_check(const std::vector<Eigen::Vector3f>& points_robot, double sigma_m, double min_range_m,
                                 double max_range_m, const std::vector<Eigen::Vector3d>& positions,
                                 const ScanMatcher& map, const ProfileCheckConfig& cfg,
                                 double before_stamp = std::numeric_limits<double>::infinity());

}  // namespace radiomap::reloc
