// The profile check (profile_check.hpp): near-horizontal returns binned by azimuth against the map slice's wall
// distances, under the censored Gaussian noise model.
#include "radiomap/reloc/profile_check.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <type_traits>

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

std::string model_name(ProfileCheckConfig::Model model) {
  return model == ProfileCheckConfig::Model::kCensoredMean ? "mean" : "likelihood";
}

ProfileCheckConfig::Model model_from_name(const std::string& name) {
  if (name == "likelihood") return ProfileCheckConfig::Model::kCensoredLikelihood;
  if (name == "mean") return ProfileCheckConfig::Model::kCensoredMean;
  throw UsageError("profile check model '" + name + "': expected likelihood or mean");
}

double log_normal_cdf(double x) {
  // Below -30 the erfc underflows long before the log does: the asymptotic series (relative error < 1e-8 there).
  if (x < -30.0) {
    const double x2 = x * x;
    return -0.5 * x2 - std::log(-x) - 0.5 * std::log(2.0 * kPi) + std::log1p(-1.0 / x2 + 3.0 / (x2 * x2));
  }
  return std::log(0.5 * std::erfc(-x / std::sqrt(2.0)));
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
      !(cfg.search_step_m > 0) || !(max_range_m > min_range_m) || !(cfg.off_horizon_max_deg < 90) ||
      !(cfg.rank_prior >= 0) || !std::isfinite(cfg.rank_prior))
    throw UsageError(
        "ProfileCheckConfig: azimuths >= 8; max_elevation_deg, range_m, search_step_m > 0; search_radius_m >= 0; "
        "off_horizon_max_deg < 90; rank_prior >= 0 and finite; max_range_m > min_range_m required");
  ProfileCheckResult res;
  res.sigma_m = res.scan_sigma_m = sigma_m;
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
    // The censored likelihood's statistics per bin: returns read between the clamps (count, sum), at the near
    // clamp, at the far clamp.
    std::vector<double> inner_sum, inner_sq, inner_cnt, at_lo, at_hi;
    std::vector<int> bins;
    std::vector<double> mean, inner_mean;
  };
  // A return is clamped where it reads a clamp to within float rounding (a real return lands there with
  // probability zero).
  const double tol_lo = 1e-3 + 1e-4 * min_range_m, tol_hi = 1e-3 + 1e-4 * max_range_m;
  std::map<long, Ring> by_key;
  for (const auto& p : points_robot) {
    if (!p.allFinite()) continue;
    const double el = std::atan2(p.z(), std::hypot(p.x(), p.y()));
    if (std::abs(el) > el_max) continue;
    // The band's rings are one group (they all read the slice's wall at d); each ring off it is its own.
    const bool in_band = std::abs(el) <= el_band;
    Ring& g = by_key[in_band ? std::numeric_limits<long>::min() : std::lround(rad_to_deg(el) * 4.0)];
    g.band = in_band;
    if (g.sum.empty()) {
      for (auto* v : {&g.sum, &g.cnt, &g.inner_sum, &g.inner_sq, &g.inner_cnt, &g.at_lo, &g.at_hi}) v->assign(uA, 0.0);
    }
    int b = static_cast<int>(std::floor(std::atan2(p.y(), p.x()) / (2.0 * kPi) * A + 0.5));
    b = ((b % A) + A) % A;
    const auto ub = static_cast<std::size_t>(b);
    const double range = p.norm();
    g.sum[ub] += range;
    g.cnt[ub] += 1;
    if (range <= min_range_m + tol_lo) {
      g.at_lo[ub] += 1;
    } else if (range >= max_range_m - tol_hi) {
      g.at_hi[ub] += 1;
    } else {
      g.inner_sum[ub] += range;
      g.inner_sq[ub] += range * range;
      g.inner_cnt[ub] += 1;
    }
    g.el_sum += el;
    g.n += 1;
    ++res.returns;
  }
  std::vector<Ring> rings;
  std::vector<bool> any_bin(uA, false);
  for (auto& [key, g] : by_key) {
    g.el = g.band ? 0.0 : g.el_sum / g.n;  // the band reads d itself (within 5 deg, d / cos is 0.4 % more)
    g.mean.assign(uA, 0.0);
    g.inner_mean.assign(uA, 0.0);
    for (int b = 0; b < A; ++b) {
      const auto ub = static_cast<std::size_t>(b);
      if (g.cnt[ub] > 0) {
        g.bins.push_back(b);
        g.mean[ub] = g.sum[ub] / g.cnt[ub];
        if (g.inner_cnt[ub] > 0) g.inner_mean[ub] = g.inner_sum[ub] / g.inner_cnt[ub];
        any_bin[ub] = true;
        if (g.at_lo[ub] > 0 || g.at_hi[ub] > 0) ++res.clamped_cells;
      }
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

  double cos_min = 1.0;
  for (const Ring& g : rings) cos_min = std::min(cos_min, std::cos(g.el));
  const bool exact = cfg.model == ProfileCheckConfig::Model::kCensoredLikelihood;

  // Each group's cells as the cost's terms: w (o - v(k))^2 + n_lo L(k) + n_hi H(k), k the bin shifted by the yaw.
  // The censored likelihood: w, o the returns between the clamps (count, mean), v the true range, n_lo, n_hi the
  // returns at the clamps. The censored mean: w, o all returns (count, mean), v their expected mean, no clamp terms.
  // In group order, each cell's base index g * 2A + b into the per-ray terms below.
  struct Flat {
    std::size_t base;
    double w, o, n_lo, n_hi;
  };
  std::vector<Flat> flat;
  for (std::size_t g = 0; g < rings.size(); ++g)
    for (const int b : rings[g].bins) {
      const auto ub = static_cast<std::size_t>(b);
      const Ring& ring = rings[g];
      const std::size_t base = g * 2 * uA + ub;
      flat.push_back(exact ? Flat{base, ring.inner_cnt[ub], ring.inner_mean[ub], ring.at_lo[ub], ring.at_hi[ub]}
                           : Flat{base, ring.cnt[ub], ring.mean[ub], 0.0, 0.0});
    }
  res.cells = flat.size();

  // The search grid's offsets, in row order; every candidate's positions and their map profiles, cast once for
  // both passes below.
  std::vector<Eigen::Vector3d> offsets;
  const double st = cfg.search_step_m, rho = cfg.search_radius_m;
  const int nr = static_cast<int>(std::floor(rho / st + 1e-9));
  for (int oy = -nr; oy <= nr; ++oy)
    for (int ox = -nr; ox <= nr; ++ox)
      if ((ox * ox + oy * oy) * st * st <= rho * rho + 1e-9) offsets.emplace_back(ox * st, oy * st, 0.0);
  std::vector<std::vector<Eigen::Vector3d>> around(positions.size());
  std::vector<std::vector<std::vector<float>>> profiles(positions.size());
  for (std::size_t i = 0; i < positions.size(); ++i) {
    for (const Eigen::Vector3d& off : offsets) around[i].push_back(positions[i] + off);
    profiles[i] = map.horizontal_profiles(around[i], A, cfg.range_m, before_stamp);
  }

  // The true range r_g(k) each group expects per ray from `pos`, whose map profile is `prof`.
  std::vector<std::vector<double>> truth(rings.size(), std::vector<double>(uA));
  const auto true_ranges = [&](const Eigen::Vector3d& pos, const std::vector<float>& prof) {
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
        truth[g][static_cast<std::size_t>(k)] =
            std::min(std::isnan(d) ? cfg.range_m : static_cast<double>(d), c) * inv_cos;
      }
    }
  };

  // One pass at a noise level: every candidate's best pose and cost.
  struct Pass {
    std::vector<double> cost;
    std::vector<ProfileCheckResult::Entry> entries;
    std::vector<std::size_t> at;  // the best pose's index in around[i]
    std::vector<double> mean_tab;
  };
  constexpr double kStep = 0.005;
  const double r_top = cfg.range_m / cos_min + kStep;
  const std::size_t n_tab = static_cast<std::size_t>(std::ceil(r_top / kStep)) + 2;
  const auto lookup = [&](const std::vector<double>& tab, double r) {
    const double u = std::clamp(r / kStep, 0.0, static_cast<double>(n_tab - 2));
    const auto i = static_cast<std::size_t>(u);
    const double f = u - static_cast<double>(i);
    return tab[i] + f * (tab[i + 1] - tab[i]);
  };
  const auto score = [&](double sigma) {
    // Tabulated every 5 mm up to the farthest range a ring can expect (linear in between): the censored mean
    // E[clamp(r + e)], and the costs -2 sigma^2 log P(r + e <= lo) and -2 sigma^2 log P(r + e >= hi) of a return
    // read at a clamp.
    const double two_var = 2.0 * sigma * sigma;
    Pass ps;
    ps.mean_tab.resize(n_tab);
    std::vector<double> lo_tab(n_tab), hi_tab(n_tab);
    for (std::size_t i = 0; i < n_tab; ++i) {
      const double r = static_cast<double>(i) * kStep;
      ps.mean_tab[i] = censored_mean(r, sigma, min_range_m, max_range_m);
      lo_tab[i] = -two_var * log_normal_cdf((min_range_m - r) / sigma);
      hi_tab[i] = -two_var * log_normal_cdf((r - max_range_m) / sigma);
    }
    ps.cost.assign(positions.size(), std::numeric_limits<double>::infinity());
    ps.entries.resize(positions.size());
    ps.at.assign(positions.size(), 0);
    // Per group the cells' terms at every ray, twice over (index b + s for every shift s < A, no modulo).
    const std::size_t span = 2 * uA;
    std::vector<double> value(rings.size() * span), lo_cost(value.size()), hi_cost(value.size());
    // Every term is >= 0 (a squared deviation, -log of a probability), so a pose whose partial cost reaches the
    // candidate's best so far cannot beat it: it is left after the chunk of cells that reached it.
    constexpr std::size_t kChunk = 64;
    const auto pose_cost = [&](std::size_t s, double bound, auto exact_tag) {
      double cst = 0;
      std::size_t n = 0;
      for (const Flat& c : flat) {
        const std::size_t k = c.base + s;
        const double d = c.o - value[k];
        cst += c.w * d * d;
        if constexpr (decltype(exact_tag)::value) cst += c.n_lo * lo_cost[k] + c.n_hi * hi_cost[k];
        if (++n == kChunk) {
          if (cst >= bound) return cst;
          n = 0;
        }
      }
      return cst;
    };
    for (std::size_t i = 0; i < positions.size(); ++i) {
      ProfileCheckResult::Entry& e = ps.entries[i];
      e.input_rank = i;
      e.seed_position = e.position = positions[i];
      for (std::size_t j = 0; j < around[i].size(); ++j) {
        true_ranges(around[i][j], profiles[i][j]);
        for (std::size_t g = 0; g < rings.size(); ++g)
          for (std::size_t k = 0; k < uA; ++k) {
            const double r = truth[g][k];
            const std::size_t at = g * span + k;
            value[at] = value[at + uA] = exact ? r : lookup(ps.mean_tab, r);
            if (exact) {
              lo_cost[at] = lo_cost[at + uA] = lookup(lo_tab, r);
              hi_cost[at] = hi_cost[at + uA] = lookup(hi_tab, r);
            }
          }
        for (int s = 0; s < A; ++s) {
          const auto us = static_cast<std::size_t>(s);
          const double cst =
              exact ? pose_cost(us, ps.cost[i], std::true_type{}) : pose_cost(us, ps.cost[i], std::false_type{});
          ++res.poses_scored;
          if (cst < ps.cost[i]) {
            ps.cost[i] = cst;
            ps.at[i] = j;
            e.position = around[i][j];
            e.yaw_rad = 2.0 * kPi * (s <= A / 2 ? s : s - A) / A;
          }
        }
      }
    }
    return ps;
  };
  const auto best_of = [](const Pass& ps) {
    return static_cast<std::size_t>(std::min_element(ps.cost.begin(), ps.cost.end()) - ps.cost.begin());
  };
  const auto shift_of = [&](double yaw) {
    const int s = static_cast<int>(std::lround(yaw / (2.0 * kPi) * A));
    return static_cast<std::size_t>(((s % A) + A) % A);
  };

  Pass ps = score(sigma_m);
  if (cfg.fit_sigma) {
    // The noise level that makes the returns most likely at the best pose: the censored Gaussian's log-likelihood
    // of every return, maximised over log sigma by golden section within [sigma_m / 2, 4 sigma_m] (the Tobit
    // likelihood is unimodal in sigma at a fixed pose).
    const std::size_t bi = best_of(ps);
    true_ranges(around[bi][ps.at[bi]], profiles[bi][ps.at[bi]]);
    const std::size_t s = shift_of(ps.entries[bi].yaw_rad);
    const auto log_lik = [&](double sigma) {
      double ll = 0;
      for (std::size_t g = 0; g < rings.size(); ++g) {
        const Ring& ring = rings[g];
        for (const int b : ring.bins) {
          const auto ub = static_cast<std::size_t>(b);
          const double r = truth[g][(ub + s) % uA];
          const double m = ring.inner_cnt[ub];
          ll += -m * std::log(sigma) -
                (ring.inner_sq[ub] - 2.0 * r * ring.inner_sum[ub] + m * r * r) / (2.0 * sigma * sigma);
          if (ring.at_lo[ub] > 0) ll += ring.at_lo[ub] * log_normal_cdf((min_range_m - r) / sigma);
          if (ring.at_hi[ub] > 0) ll += ring.at_hi[ub] * log_normal_cdf((r - max_range_m) / sigma);
        }
      }
      return ll;
    };
    const double phi = (std::sqrt(5.0) - 1.0) / 2.0;
    double a = std::log(0.5 * sigma_m), b = std::log(4.0 * sigma_m);
    double x1 = b - phi * (b - a), x2 = a + phi * (b - a);
    double f1 = log_lik(std::exp(x1)), f2 = log_lik(std::exp(x2));
    for (int it = 0; it < 40; ++it) {
      if (f1 < f2) {
        a = x1, x1 = x2, f1 = f2;
        x2 = a + phi * (b - a);
        f2 = log_lik(std::exp(x2));
      } else {
        b = x2, x2 = x1, f2 = f1;
        x1 = b - phi * (b - a);
        f1 = log_lik(std::exp(x1));
      }
    }
    res.sigma_m = std::exp(0.5 * (a + b));
    ps = score(res.sigma_m);
  }
  const double sigma = res.sigma_m;
  std::vector<ProfileCheckResult::Entry> entries = std::move(ps.entries);
  const std::size_t best_i = best_of(ps);
  const double best = ps.cost[best_i];
  // chi2_per_bin: every return's mean per cell against its censored mean at the best pose, whichever model ranked.
  {
    true_ranges(around[best_i][ps.at[best_i]], profiles[best_i][ps.at[best_i]]);
    const std::size_t s = shift_of(entries[best_i].yaw_rad);
    double chi2 = 0;
    for (std::size_t g = 0; g < rings.size(); ++g)
      for (const int b : rings[g].bins) {
        const auto ub = static_cast<std::size_t>(b);
        const double d = rings[g].mean[ub] - lookup(ps.mean_tab, truth[g][(ub + s) % uA]);
        chi2 += rings[g].cnt[ub] * d * d;
      }
    res.chi2_per_bin = chi2 / (static_cast<double>(res.cells) * sigma * sigma);
  }
  for (std::size_t i = 0; i < positions.size(); ++i) {
    entries[i].log_likelihood = -(ps.cost[i] - best) / (2.0 * sigma * sigma);
    entries[i].log_prior = -cfg.rank_prior * std::log1p(static_cast<double>(i));
  }
  std::stable_sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) {
    return a.log_likelihood + a.log_prior > b.log_likelihood + b.log_prior;
  });
  res.entries = std::move(entries);
  return res;
}

}  // namespace radiomap::reloc
