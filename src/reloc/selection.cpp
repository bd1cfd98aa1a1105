// Method.md (C): Immerkaer noise estimate, Wi-Fi weak-signal test, the switching rule.
#include "radiomap/reloc/selection.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "radiomap/error.hpp"

namespace radiomap::reloc {

NoiseEstimate immerkaer_variance(const std::vector<float>& values, int rows, int cols) {
  if (rows < 0 || cols < 0 || values.size() != static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols))
    throw UsageError("immerkaer_variance: values.size() != rows * cols");
  NoiseEstimate est;
  if (cols < 3) return est;
  if (rows < 3) {
    // One or two rows (a planar scanner): the 1-D kernel [1, -2, 1] along each row, over the windows of three
    // valid pixels, with a robust scale: a one-row profile's structure (a wall seen at a grazing angle, a door's
    // edge, the far end of a corridor) gives a few large responses, which a mean square would read as noise, while
    // noise gives a response in every window. For white noise v = (I*k) ~ N(0, 6 sigma^2), so
    // sigma^2 = (1.4826 median |v|)^2 / 6.
    std::vector<double> a;
    a.reserve(static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols));
    for (int r = 0; r < rows; ++r) {
      const float* row = values.data() + static_cast<std::size_t>(r) * cols;
      for (int c = 1; c + 1 < cols; ++c) {
        if (row[c - 1] < 0.0f || row[c] < 0.0f || row[c + 1] < 0.0f) continue;
        a.push_back(std::abs(static_cast<double>(row[c - 1]) - 2.0 * row[c] + static_cast<double>(row[c + 1])));
      }
    }
    est.windows = a.size();
    est.one_row = true;
    if (a.empty()) return est;
    const auto mid = a.begin() + static_cast<std::ptrdiff_t>(a.size() / 2);
    std::nth_element(a.begin(), mid, a.end());
    double med = *mid;
    if (a.size() % 2 == 0) med = 0.5 * (med + *std::max_element(a.begin(), mid));
    const double s = 1.482602218505602 * med;
    est.variance = s * s / 6.0;
    return est;
  }
  double sum = 0.0;
  auto at = [&](int r, int c) { return static_cast<double>(values[static_cast<std::size_t>(r) * cols + c]); };
  for (int r = 1; r + 1 < rows; ++r) {
    for (int c = 1; c + 1 < cols; ++c) {
      bool ok = true;
      for (int dr = -1; dr <= 1 && ok; ++dr)
        for (int dc = -1; dc <= 1; ++dc)
          if (values[static_cast<std::size_t>(r + dr) * cols + (c + dc)] < 0.0f) {
            ok = false;
            break;
          }
      if (!ok) continue;
      // (I * N)(r, c) with N = [[1,-2,1],[-2,4,-2],[1,-2,1]]
      const double v = at(r - 1, c - 1) - 2 * at(r - 1, c) + at(r - 1, c + 1) - 2 * at(r, c - 1) + 4 * at(r, c) -
                       2 * at(r, c + 1) + at(r + 1, c - 1) - 2 * at(r + 1, c) + at(r + 1, c + 1);
      sum += v * v;
      ++est.windows;
    }
  }
  // E[(I*N)^2] = 36 sigma^2 for white noise (sum of the squared kernel weights).
  if (est.windows > 0) est.variance = sum / (36.0 * static_cast<double>(est.windows));
  return est;
}

LidarNoiseResult lidar_noise_test(const RangeImage& image, const LidarNoiseConfig& cfg) {
  if (!(cfg.max_range_m > 0)) throw UsageError("LidarNoiseConfig::max_range_m must be > 0");
  std::vector<float> norm(image.range.size());
  const float inv = static_cast<float>(1.0 / cfg.max_range_m);
  for (std::size_t i = 0; i < norm.size(); ++i)
    norm[i] = image.range[i] < 0.0f ? -1.0f : std::min(1.0f, image.range[i] * inv);
  const NoiseEstimate est = immerkaer_variance(norm, image.rows, image.cols);
  LidarNoiseResult r;
  r.variance = est.variance;
  r.windows = est.windows;
  r.noisy = est.windows == 0 || est.variance >= cfg.variance_threshold;
  return r;
}

WifiWeakResult wifi_weak_test(const WifiScan& query, const Fingerprint* best, const WifiWeakConfig& cfg) {
  WifiWeakResult r;
  for (const auto& a : query.readings) {
    if (a.rssi_dbm >= cfg.min_rssi_dbm) ++r.usable_aps;
    r.strongest_dbm = std::max(r.strongest_dbm, a.rssi_dbm);
  }
  if (best) {
    std::map<Mac, int> anchor;
    for (const auto& a : best->readings) anchor[a.mac] = a.rssi_dbm;
    double drop = 0.0;
    for (const auto& a : query.readings) {
      const auto it = anchor.find(a.mac);
      if (it == anchor.end()) continue;
      drop += it->second - a.rssi_dbm;
      ++r.shared_with_best;
    }
    if (r.shared_with_best > 0) r.mean_drop_db = drop / r.shared_with_best;
  }
  if (r.usable_aps < cfg.min_aps) {
    r.weak = true;
    r.reason = "only " + std::to_string(r.usable_aps) + " APs at or above " + std::to_string(cfg.min_rssi_dbm) +
               " dBm (need " + std::to_string(cfg.min_aps) + ")";
  } else if (r.strongest_dbm < cfg.min_strongest_dbm) {
    r.weak = true;
    r.reason =
        "strongest AP " + std::to_string(r.strongest_dbm) + " dBm < " + std::to_string(cfg.min_strongest_dbm) + " dBm";
  } else if (!best || r.shared_with_best < cfg.min_shared) {
    r.weak = true;
    r.reason = "shares " + std::to_string(r.shared_with_best) + " APs with the best fingerprint (need " +
               std::to_string(cfg.min_shared) + ")";
  } else if (r.mean_drop_db > cfg.max_drop_db) {
    r.weak = true;
    char buf[96];
    std::snprintf(buf, sizeof buf, "RSSI %.1f dB below the best fingerprint's on average (limit %.1f dB)",
                  r.mean_drop_db, cfg.max_drop_db);
    r.reason = buf;
  }
  return r;
}

const char* branch_name(Branch b) {
  switch (b) {
    case Branch::kFused:
      return "fused";
    case Branch::kLidarOnly:
      return "lidar_only";
    case Branch::kWifiOnly:
      return "wifi_only";
    default:
      return "union_fallback";
  }
}

namespace {

std::string fmt_m(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g m", v);
  return buf;
}

FusedCandidate from_lidar(const std::vector<PlaceCandidate>& l, std::size_t i) {
  FusedCandidate f;
  f.position_map = l[i].position_map;
  f.lidar_rank = static_cast<long>(i);
  f.lidar_id = l[i].id;
  return f;
}
FusedCandidate from_wifi(const std::vector<PlaceCandidate>& w, std::size_t i) {
  FusedCandidate f;
  f.position_map = w[i].position_map;
  f.wifi_rank = static_cast<long>(i);
  f.wifi_id = w[i].id;
  return f;
}

std::vector<FusedCandidate> ranked_union(const std::vector<PlaceCandidate>& l, const std::vector<PlaceCandidate>& w,
                                         double radius, bool wifi_first) {
  std::vector<FusedCandidate> out;
  auto agrees = [&](const Eigen::Vector3d& p, bool other_is_lidar) {
    for (const auto& f : out)
      if ((other_is_lidar ? f.lidar_rank >= 0 : f.wifi_rank >= 0) && (f.position_map - p).norm() <= radius) return true;
    return false;
  };
  const std::size_t n = std::max(l.size(), w.size());
  for (std::size_t i = 0; i < n; ++i) {
    for (int pass = 0; pass < 2; ++pass) {
      const bool lidar_turn = (pass == 0) != wifi_first;
      if (lidar_turn && i < l.size() && !agrees(l[i].position_map, false)) out.push_back(from_lidar(l, i));
      if (!lidar_turn && i < w.size() && !agrees(w[i].position_map, true)) out.push_back(from_wifi(w, i));
    }
  }
  return out;
}

}  // namespace

SelectionResult select_candidates(const std::vector<PlaceCandidate>& lidar, const std::vector<PlaceCandidate>& wifi,
                                  bool lidar_noisy, bool wifi_weak, const SelectionConfig& cfg) {
  SelectionResult r;
  auto all_of = [](const std::vector<PlaceCandidate>& v, bool is_lidar) {
    std::vector<FusedCandidate> out;
    for (std::size_t i = 0; i < v.size(); ++i) out.push_back(is_lidar ? from_lidar(v, i) : from_wifi(v, i));
    return out;
  };
  if (lidar.empty() && wifi.empty()) {
    r.branch = Branch::kUnionFallback;
    r.reason = "no LiDAR and no Wi-Fi candidate";
    return r;
  }
  if (wifi.empty()) {
    r.branch = Branch::kLidarOnly;
    r.reason = "no Wi-Fi candidate";
    r.candidates = all_of(lidar, true);
    return r;
  }
  if (lidar.empty()) {
    r.branch = Branch::kWifiOnly;
    r.reason = "no LiDAR candidate";
    r.candidates = all_of(wifi, false);
    return r;
  }
  if (lidar_noisy && wifi_weak) {
    r.branch = Branch::kUnionFallback;
    r.reason = "LiDAR noisy and Wi-Fi weak: ranked union of both";
    r.candidates = ranked_union(lidar, wifi, agree_radius_for(wifi, cfg), cfg.wifi_first);
    return r;
  }
  if (lidar_noisy) {
    r.branch = Branch::kWifiOnly;
    r.reason = "LiDAR range image noisy: Wi-Fi candidates only";
    r.candidates = all_of(wifi, false);
    return r;
  }
  const double radius = agree_radius_for(wifi, cfg);
  const std::size_t nl = std::min(cfg.lidar_k, lidar.size()), nw = std::min(cfg.wifi_k, wifi.size());
  auto near_wifi = [&](const PlaceCandidate& l) {
    for (std::size_t j = 0; j < nw; ++j)
      if ((l.position_map - wifi[j].position_map).norm() <= radius) return true;
    return false;
  };
  if (wifi_weak) {
    r.branch = Branch::kLidarOnly;
    r.reason = "Wi-Fi signal weak: LiDAR candidates only";
    if (!cfg.weak_wifi_reranks) {
      r.candidates = all_of(lidar, true);
      return r;
    }
    std::vector<std::size_t> order;
    for (std::size_t i = 0; i < nl; ++i)
      if (near_wifi(lidar[i])) order.push_back(i);
    const std::size_t agreeing = order.size();
    for (std::size_t i = 0; i < lidar.size(); ++i)
      if (i >= nl || !near_wifi(lidar[i])) order.push_back(i);
    for (std::size_t i : order) r.candidates.push_back(from_lidar(lidar, i));
    r.reason += ", the " + std::to_string(agreeing) + " of the top-" + std::to_string(nl) + " within " + fmt_m(radius) +
                " of a top-" + std::to_string(nw) + " Wi-Fi candidate first";
    return r;
  }
  // K_l intersect K_w by place.
  struct Hit {
    std::size_t l;
    std::size_t w;
  };
  std::vector<Hit> hits;
  for (std::size_t i = 0; i < nl; ++i)
    for (std::size_t j = 0; j < nw; ++j)
      if ((lidar[i].position_map - wifi[j].position_map).norm() <= radius) {
        hits.push_back({i, j});  // j is the best (lowest) Wi-Fi rank for this LiDAR candidate
        break;
      }
  if (hits.empty()) {
    r.branch = Branch::kUnionFallback;
    r.reason = "the top-" + std::to_string(nl) + " LiDAR and top-" + std::to_string(nw) +
               " Wi-Fi candidates share no place within " + fmt_m(radius) + ": ranked union";
    r.candidates = ranked_union(lidar, wifi, radius, cfg.wifi_first);
    return r;
  }
  if (cfg.wifi_first)
    std::stable_sort(hits.begin(), hits.end(), [](const Hit& a, const Hit& b) { return a.w < b.w; });
  else
    std::stable_sort(hits.begin(), hits.end(), [](const Hit& a, const Hit& b) { return a.l + a.w < b.l + b.w; });
  for (const Hit& h : hits) {
    FusedCandidate f = from_lidar(lidar, h.l);
    f.wifi_rank = static_cast<long>(h.w);
    f.wifi_id = wifi[h.w].id;
    r.candidates.push_back(f);
  }
  r.branch = Branch::kFused;
  r.reason = std::to_string(hits.size()) + " of the top-" + std::to_string(nl) + " LiDAR candidates agree with a top-" +
             std::to_string(nw) + " Wi-Fi candidate within " + fmt_m(radius);
  return r;
}

}  // namespace radiomap::reloc
