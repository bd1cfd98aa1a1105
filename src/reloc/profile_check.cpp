// The profile check (profile_check.hpp): near-horizontal returns binned by azimuth against the map slice's wall
// distances, under the censored Gaussian noise model.
#include "radiomap/reloc/profile_check.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include "cell_key.hpp"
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

ColumnHeights::ColumnHeights(const std::vector<Eigen::Vector3f>& points, const std::vector<double>& stamps,
                             double cell_m)
    : cell_m_(cell_m) {
  if (!(cell_m > 0) || !std::isfinite(cell_m)) throw UsageError("ColumnHeights: the cell must be positive and finite");
  if (!stamps.empty() && stamps.size() != points.size())
    throw UsageError("ColumnHeights: " + std::to_string(stamps.size()) + " stamps for " +
                     std::to_string(points.size()) + " points");
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3f& q = points[i];
    if (!q.allFinite()) continue;
    const double t = stamps.empty() ? -std::numeric_limits<double>::infinity() : stamps[i];
    const auto [it, added] = cells_.try_emplace(key_of(q.x(), q.y()), Column{q.z(), q.z(), t});
    if (added) continue;
    Column& c = it->second;
    c.min_z = std::min(c.min_z, q.z());
    c.max_z = std::max(c.max_z, q.z());
    c.first_stamp = std::min(c.first_stamp, t);
  }
}

std::int64_t ColumnHeights::key_of(double x, double y) const {
  return detail::cell_key(static_cast<std::int64_t>(std::floor(x / cell_m_)),
                          static_cast<std::int64_t>(std::floor(y / cell_m_)));
}

const ColumnHeights::Column* ColumnHeights::at(const Eigen::Vector3d& p, double before_stamp) const {
  if (!p.allFinite()) return nullptr;
  const auto it = cells_.find(key_of(p.x(), p.y()));
  if (it == cells_.end() || !(it->second.first_stamp < before_stamp)) return nullptr;
  return &it->second;
}

ProfileCheckResult profile_check(const std::vector<Eigen::Vector3f>& points_robot, double sigma_m, double min_range_m,
                                 double max_range_m, const std::vector<Eigen::Vector3d>& positions,
                                 const ScanMatcher& map, const ProfileCheckConfig& cfg, double before_stamp,
                                 const ColumnHeights* heights) {
  if (cfg.azimuths < 8 || !(cfg.max_elevation_deg > 0) || !(cfg.range_m > 0) || !(cfg.search_radius_m >= 0) ||
      !(cfg.search_step_m > 0) || !(max_range_m > min_range_m) || !(cfg.off_horizon_max_deg < 90))
    throw UsageError(
        "ProfileCheckConfig: azimuths >= 8; max_elevation_deg, range_m, search_step_m > 0; search_radius_m >= 0; "
        "off_horizon_max_deg < 90; max_range_m > min_range_m required");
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
  const auto uA = static_cast<std::size_t>(A);
  const double el_band = deg_to_rad(cfg.max_elevation_deg);
  const double el_max = heights ? std::max(el_band, deg_to_rad(cfg.off_horizon_max_deg)) : el_band;
  // The query's rings (elevation groups of 0.25 deg), each with its bins' counts and range sums.
  struct Ring {
    double el_sum = 0, el = 0, n = 0;
    bool band = false;  // within max_elevation_deg: read as the slice's walls
    std::vector<double> sum, cnt;
    std::vector<int> bins;
    std::vector<double> mean;
  };
  std::map<long, Ring> by_key;
  for (const auto& p : points_robot) {
    if (!p.allFinite()) continue;
    const double el = std::atan2(p.z(), std::hypot(p.x(), p.y()));
    if (std::abs(el) > el_max) continue;
    // The band's rings are one group (they all read the slice's wall at d); each ring off it is its own.
    const bool in_band = std::abs(el) <= el_band;
    Ring& g = by_key[in_band ? std::numeric_limits<long>::min() : std::lround(rad_to_deg(el) * 4.0)];
    g.band = in_band;
    if (g.sum.empty()) g.sum.assign(uA, 0.0), g.cnt.assign(uA, 0.0);
    int b = static_cast<int>(std::floor(std::atan2(p.y(), p.x()) / (2.0 * kPi) * A + 0.5));
    b = ((b % A) + A) % A;
    g.sum[static_cast<std::size_t>(b)] += p.norm();
    g.cnt[static_cast<std::size_t>(b)] += 1;
    g.el_sum += el;
    g.n += 1;
    ++res.returns;
  }
  std::vector<Ring> rings;
  std::vector<bool> any_bin(uA, false);
  for (auto& [key, g] : by_key) {
    g.el = g.band ? 0.0 : g.el_sum / g.n;  // the band reads d itself (within 5 deg, d / cos is 0.4 % more)
    g.mean.assign(uA, 0.0);
    for (int b = 0; b < A; ++b)
      if (g.cnt[static_cast<std::size_t>(b)] > 0) {
        g.bins.push_back(b);
        g.mean[static_cast<std::size_t>(b)] = g.sum[static_cast<std::size_t>(b)] / g.cnt[static_cast<std::size_t>(b)];
        any_bin[static_cast<std::size_t>(b)] = true;
      }
    rings.push_back(std::move(g));
  }
  res.rings = rings.size();
  res.bins = static_cast<std::size_t>(std::count(any_bin.begin(), any_bin.end(), true));
  if (rings.empty()) {
    res.reason = "no return within " + std::to_string(cfg.max_elevation_deg) + " deg of the horizon";
    return res;
  }
  res.attempted = true;

  // E[clamp(r + e)] tabulated every 5 mm up to the farthest range a ring can expect (linear in between).
  double cos_min = 1.0;
  for (const Ring& g : rings) cos_min = std::min(cos_min, std::cos(g.el));
  constexpr double kStep = 0.005;
  const double r_top = cfg.range_m / cos_min + kStep;
  std::vector<double> table(static_cast<std::size_t>(std::ceil(r_top / kStep)) + 2);
  for (std::size_t i = 0; i < table.size(); ++i)
    table[i] = censored_mean(static_cast<double>(i) * kStep, sigma_m, min_range_m, max_range_m);
  const auto expect = [&](double r) {
    const double u = std::clamp(r / kStep, 0.0, static_cast<double>(table.size() - 2));
    const auto i = static_cast<std::size_t>(u);
    const double f = u - static_cast<double>(i);
    return table[i] + f * (table[i + 1] - table[i]);
  };

  // The search grid's offsets, in row order.
  std::vector<Eigen::Vector3d> offsets;
  const double st = cfg.search_step_m, rho = cfg.search_radius_m;
  const int nr = static_cast<int>(std::floor(rho / st + 1e-9));
  for (int oy = -nr; oy <= nr; ++oy)
    for (int ox = -nr; ox <= nr; ++ox)
      if ((ox * ox + oy * oy) * st * st <= rho * rho + 1e-9) offsets.emplace_back(ox * st, oy * st, 0.0);

  std::vector<double> cost(positions.size(), std::numeric_limits<double>::infinity());
  std::vector<ProfileCheckResult::Entry> entries(positions.size());
  std::vector<std::vector<double>> expected(rings.size(), std::vector<double>(uA));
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
      const ColumnHeights::Column* col = heights ? heights->at(pos, before_stamp) : nullptr;
      for (std::size_t g = 0; g < rings.size(); ++g) {
        const Ring& ring = rings[g];
        // The horizontal distance at which this ring's beam meets the floor or the ceiling (none: infinity).
        double c = std::numeric_limits<double>::infinity();
        if (!ring.band && col) {
          if (ring.el < 0 && col->min_z < pos.z()) c = (pos.z() - col->min_z) / std::tan(-ring.el);
          if (ring.el > 0 && col->max_z > pos.z()) c = (col->max_z - pos.z()) / std::tan(ring.el);
        }
        const double inv_cos = 1.0 / std::cos(ring.el);
        for (int k = 0; k < A; ++k) {
          const float d = prof[static_cast<std::size_t>(k)];
          expected[g][static_cast<std::size_t>(k)] =
              expect(std::min(std::isnan(d) ? cfg.range_m : static_cast<double>(d), c) * inv_cos);
        }
      }
      for (int s = 0; s < A; ++s) {
        double cst = 0;
        for (std::size_t g = 0; g < rings.size(); ++g) {
          const Ring& ring = rings[g];
          const std::vector<double>& ex = expected[g];
          for (const int b : ring.bins) {
            const double d = ring.mean[static_cast<std::size_t>(b)] - ex[static_cast<std::size_t>((b + s) % A)];
            cst += ring.cnt[static_cast<std::size_t>(b)] * d * d;
          }
        }
        ++res.poses_scored;
        if (cst < cost[i]) {
          cost[i] = cst;
          e.position = pos;
          e.yaw_rad = 2.0 * kPi * (s <= A / 2 ? s : s - A) / A;
        }
      }
    }
  }
  const double best = *std::min_element(cost.begin(), cost.end());
  for (const Ring& g : rings) res.cells += g.bins.size();
  res.chi2_per_bin = best / (static_cast<double>(res.cells) * sigma_m * sigma_m);
  for (std::size_t i = 0; i < positions.size(); ++i)
    entries[i].log_likelihood = -0.5 * (cost[i] - best) / (sigma_m * sigma_m);
  std::stable_sort(entries.begin(), entries.end(),
                   [](const auto& a, const auto& b) { return a.log_likelihood > b.log_likelihood; });
  res.entries = std::move(entries);
  return res;
}

}  // namespace radiomap::reloc
