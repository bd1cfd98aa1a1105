// The profile check (profile_check.hpp): near-horizontal returns binned by azimuth against the map slice's wall
// distances, under the censored Gaussian noise model.
#include "radiomap/reloc/profile_check.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "radiomap/angles.hpp"
#include "radiomap/error.hpp"
#include "radiomap/reloc/scan_match.hpp"

namespace radiomap::reloc {

double censored_mean(double d, double sigma, double lo, double hi) {
  const auto Phi = [](double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); };
  const auto phi = [](double x) { return std::exp(-0.5 * x * x) / std::sqrt(2.0 * kPi); };
  const double a = (lo - d) / sigma, b = (hi - d) / sigma;
  // lo P(X <= lo) + E[X; lo < X < hi] + hi P(X >= hi)
  return lo * Phi(a) + d * (Phi(b) - Phi(a)) + sigma * (phi(a) - phi(b)) + hi * (1.0 - Phi(b));
}

ProfileCheckResult profile_check(const std::vector<Eigen::Vector3f>& points_robot, double sigma_m, double min_range_m,
                                 double max_range_m, const std::vector<Eigen::Vector3d>& positions,
                                 const ScanMatcher& map, const ProfileCheckConfig& cfg, double before_stamp) {
  if (cfg.azimuths < 8 || !(cfg.max_elevation_deg > 0) || !(cfg.range_m > 0) || !(cfg.search_radius_m >= 0) ||
      !(cfg.search_step_m > 0) || !(max_range_m > min_range_m))
    throw UsageError(
        "ProfileCheckConfig: azimuths >= 8; max_elevation_deg, range_m, search_step_m > 0; search_radius_m >= 0; "
        "max_range_m > min_range_m required");
  ProfileCheckResult res;
  res.sigma_m = sigma_m;
  if (!(sigma_m > 0)) {
    res.reason = "no noise level";
    return res;
  }
  if (positions.empty()) {
    res.reason = "no candidate";
    return res;
  }
  const int A = cfg.azimuths;
  const double el_max = deg_to_rad(cfg.max_elevation_deg);
  std::vector<double> sum(static_cast<std::size_t>(A), 0.0), cnt(static_cast<std::size_t>(A), 0.0);
  for (const auto& p : points_robot) {
    if (!p.allFinite()) continue;
    if (std::abs(std::atan2(p.z(), std::hypot(p.x(), p.y()))) > el_max) continue;
    int b = static_cast<int>(std::floor(std::atan2(p.y(), p.x()) / (2.0 * kPi) * A + 0.5));
    b = ((b % A) + A) % A;
    sum[static_cast<std::size_t>(b)] += p.norm();
    cnt[static_cast<std::size_t>(b)] += 1;
    ++res.returns;
  }
  std::vector<int> bins;  // the bins with returns, and their means
  std::vector<double> mean(static_cast<std::size_t>(A), 0.0);
  for (int b = 0; b < A; ++b)
    if (cnt[static_cast<std::size_t>(b)] > 0) {
      bins.push_back(b);
      mean[static_cast<std::size_t>(b)] = sum[static_cast<std::size_t>(b)] / cnt[static_cast<std::size_t>(b)];
    }
  res.bins = bins.size();
  if (bins.empty()) {
    res.reason = "no return within " + std::to_string(cfg.max_elevation_deg) + " deg of the horizon";
    return res;
  }
  res.attempted = true;

  // The search grid's offsets, in row order.
  std::vector<Eigen::Vector3d> offsets;
  const double st = cfg.search_step_m, rho = cfg.search_radius_m;
  const int nr = static_cast<int>(std::floor(rho / st + 1e-9));
  for (int oy = -nr; oy <= nr; ++oy)
    for (int ox = -nr; ox <= nr; ++ox)
      if ((ox * ox + oy * oy) * st * st <= rho * rho + 1e-9) offsets.emplace_back(ox * st, oy * st, 0.0);

  std::vector<double> cost(positions.size(), std::numeric_limits<double>::infinity());
  std::vector<ProfileCheckResult::Entry> entries(positions.size());
  std::vector<double> expected(static_cast<std::size_t>(A));
  for (std::size_t i = 0; i < positions.size(); ++i) {
    ProfileCheckResult::Entry& e = entries[i];
    e.input_rank = i;
    e.seed_position = e.position = positions[i];
    std::vector<Eigen::Vector3d> around;
    for (const Eigen::Vector3d& off : offsets) around.push_back(positions[i] + off);
    const std::vector<std::vector<float>> profiles = map.horizontal_profiles(around, A, cfg.range_m, before_stamp);
    for (std::size_t j = 0; j < around.size(); ++j) {
      const Eigen::Vector3d& pos = around[j];
      const std::vector<float>& prof = profiles[j];
      for (int k = 0; k < A; ++k)
        expected[static_cast<std::size_t>(k)] = censored_mean(
            std::isnan(prof[static_cast<std::size_t>(k)]) ? cfg.range_m : prof[static_cast<std::size_t>(k)], sigma_m,
            min_range_m, max_range_m);
      for (int s = 0; s < A; ++s) {
        double c = 0;
        for (const int b : bins) {
          const double d = mean[static_cast<std::size_t>(b)] - expected[static_cast<std::size_t>((b + s) % A)];
          c += cnt[static_cast<std::size_t>(b)] * d * d;
        }
        ++res.poses_scored;
        if (c < cost[i]) {
          cost[i] = c;
          e.position = pos;
          e.yaw_rad = 2.0 * kPi * (s <= A / 2 ? s : s - A) / A;
        }
      }
    }
  }
  const double best = *std::min_element(cost.begin(), cost.end());
  res.chi2_per_bin = best / (static_cast<double>(bins.size()) * sigma_m * sigma_m);
  for (std::size_t i = 0; i < positions.size(); ++i)
    entries[i].log_likelihood = -0.5 * (cost[i] - best) / (sigma_m * sigma_m);
  std::stable_sort(entries.begin(), entries.end(),
                   [](const auto& a, const auto& b) { return a.log_likelihood > b.log_likelihood; });
  res.entries = std::move(entries);
  return res;
}

}  // namespace radiomap::reloc
