// Method.md (B): Wi-Fi fingerprint scorers, dense and through the inverted index MAC -> fingerprints.
#include "radiomap/reloc/wifi.hpp"

#include <algorithm>
#include <cmath>

#include "radiomap/error.hpp"

namespace radiomap::reloc {
namespace {

enum Kind { kPaper = 0, kWknn = 1, kSorensen = 2, kGaussian = 3 };

int kind_of(const std::string& name) {
  if (name == "paper") return kPaper;
  if (name == "wknn") return kWknn;
  if (name == "sorensen") return kSorensen;
  if (name == "gaussian") return kGaussian;
  throw UsageError("unknown Wi-Fi scorer '" + name + "' (known: gaussian, paper, sorensen, wknn)");
}

constexpr Mac kPadMac = ~Mac{0};  // the paper's pad entry: matches nothing (never a 48-bit MAC)

/// The paper's C_ij = log2(-S_t,i - S_k,j), argument clamped to >= 1.
inline double paper_c(double s_t, double s_k) { return std::log2(std::max(1.0, -s_t - s_k)); }

bool better(const WifiMatch& a, const WifiMatch& b) {
  return a.score > b.score || (a.score == b.score && a.fingerprint < b.fingerprint);
}

std::vector<WifiMatch> top_k(std::vector<WifiMatch> all, std::size_t k) {
  k = std::min(k, all.size());
  std::partial_sort(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(k), all.end(), better);
  all.resize(k);
  return all;
}

/// Per-thread scratch of the inverted-index query: reset through the touched list, so a query costs O(matches).
struct Scratch {
  std::vector<double> acc;
  std::vector<int> count;
  std::vector<std::uint32_t> touched;
};

}  // namespace

std::vector<std::string> wifi_scorer_names() { return {"gaussian", "paper", "sorensen", "wknn"}; }

std::vector<WifiIndex::Ap> WifiIndex::select(const std::vector<ApReading>& readings) const {
  std::vector<Ap> aps;
  aps.reserve(readings.size());
  for (const auto& r : readings)
    if (r.rssi_dbm >= cfg_.min_rssi_dbm)
      aps.push_back({grouping_.representative(r.mac), static_cast<double>(r.rssi_dbm)});
  // Virtual APs of one radio: one AP, its strongest reading.
  std::sort(aps.begin(), aps.end(),
            [](const Ap& a, const Ap& b) { return a.mac < b.mac || (a.mac == b.mac && a.rssi > b.rssi); });
  aps.erase(std::unique(aps.begin(), aps.end(), [](const Ap& a, const Ap& b) { return a.mac == b.mac; }), aps.end());
  if (kind_ == kPaper && static_cast<int>(aps.size()) > cfg_.paper_n) {
    // Strongest first (ties by MAC, deterministic); keep the N strongest, or the paper's literal rule.
    std::sort(aps.begin(), aps.end(),
              [](const Ap& a, const Ap& b) { return a.rssi > b.rssi || (a.rssi == b.rssi && a.mac < b.mac); });
    if (cfg_.paper_drop_strongest)
      aps.erase(aps.begin(), aps.end() - cfg_.paper_n);
    else
      aps.resize(static_cast<std::size_t>(cfg_.paper_n));
  }
  std::sort(aps.begin(), aps.end(), [](const Ap& a, const Ap& b) { return a.mac < b.mac; });
  return aps;
}

WifiIndex::WifiIndex(std::vector<Fingerprint> fingerprints, const WifiConfig& cfg)
    : cfg_(cfg), kind_(kind_of(cfg.scorer)), grouping_(fingerprints, cfg.grouping), fps_(std::move(fingerprints)) {
  if (cfg_.paper_n < 1) throw UsageError("WifiConfig::paper_n must be >= 1");
  if (!(cfg_.gaussian_sigma_db > 0)) throw UsageError("WifiConfig::gaussian_sigma_db must be > 0");
  if (!(cfg_.missing_dbm < 0)) throw UsageError("WifiConfig::missing_dbm must be < 0");
  fp_aps_.reserve(fps_.size());
  fp_total_.reserve(fps_.size());
  std::vector<std::pair<Mac, Posting>> all;
  for (std::size_t f = 0; f < fps_.size(); ++f) {
    fp_aps_.push_back(select(fps_[f].readings));
    double total = 0.0;
    for (const Ap& a : fp_aps_.back()) {
      const double m = cfg_.missing_dbm;
      if (kind_ == kWknn) total += (a.rssi - m) * (a.rssi - m);
      if (kind_ == kSorensen) total += std::pow(std::max(0.0, (a.rssi - m) / -m), cfg_.powed_exponent);
      all.push_back({a.mac, {f, a.rssi}});
    }
    if (kind_ == kGaussian) total = static_cast<double>(fp_aps_.back().size());
    fp_total_.push_back(total);
  }
  std::stable_sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [mac, posting] : all) {
    if (macs_.empty() || macs_.back() != mac) {
      macs_.push_back(mac);
      postings_.emplace_back();
    }
    postings_.back().push_back(posting);
  }
}

// The dense reference: literal formulas over the two AP lists (for "paper": the padded N x N arrays).
double WifiIndex::dense_score(const std::vector<Ap>& q, const std::vector<Ap>& f, int& shared) const {
  const double m = cfg_.missing_dbm;
  shared = 0;
  if (kind_ == kPaper) {
    const std::size_t n = static_cast<std::size_t>(cfg_.paper_n);
    std::vector<Ap> pq(q), pf(f);
    pq.resize(std::max(n, pq.size()), Ap{kPadMac, cfg_.paper_pad_dbm});
    pf.resize(std::max(n, pf.size()), Ap{kPadMac, cfg_.paper_pad_dbm});
    double h = 0.0;
    for (const Ap& a : pq)
      for (const Ap& b : pf)
        if (a.mac == b.mac && a.mac != kPadMac) {
          h += paper_c(a.rssi, b.rssi);
          ++shared;
        }
    return h;
  }
  // Merge over the union of the two (MAC-sorted) lists.
  std::size_t i = 0, j = 0;
  double sq = 0.0, num = 0.0, den = 0.0, kernel = 0.0;
  int uni = 0;
  auto powed = [&](double rssi) { return std::pow(std::max(0.0, (rssi - m) / -m), cfg_.powed_exponent); };
  while (i < q.size() || j < f.size()) {
    double a = m, b = m;
    if (j >= f.size() || (i < q.size() && q[i].mac < f[j].mac)) {
      a = q[i++].rssi;
    } else if (i >= q.size() || f[j].mac < q[i].mac) {
      b = f[j++].rssi;
    } else {
      a = q[i++].rssi;
      b = f[j++].rssi;
      ++shared;
      kernel += std::exp(-(a - b) * (a - b) / (2.0 * cfg_.gaussian_sigma_db * cfg_.gaussian_sigma_db));
    }
    ++uni;
    sq += (a - b) * (a - b);
    const double xa = (a == m) ? 0.0 : powed(a), xb = (b == m) ? 0.0 : powed(b);
    num += std::abs(xa - xb);
    den += xa + xb;
  }
  if (kind_ == kWknn) return -std::sqrt(sq);
  if (kind_ == kSorensen) return den > 0.0 ? -num / den : -1.0;
  return uni > 0 ? kernel / uni : 0.0;
}

std::vector<WifiMatch> WifiIndex::query_dense(const WifiScan& scan, std::size_t k) const {
  const std::vector<Ap> q = select(scan.readings);
  std::vector<WifiMatch> all;
  for (std::size_t f = 0; f < fps_.size(); ++f) {
    int shared = 0;
    const double s = dense_score(q, fp_aps_[f], shared);
    if (shared > 0) all.push_back({f, s, shared});
  }
  return top_k(std::move(all), k);
}

std::vector<WifiMatch> WifiIndex::query(const WifiScan& scan, std::size_t k) const {
  const std::vector<Ap> q = select(scan.readings);
  thread_local Scratch scratch;
  if (scratch.acc.size() < fps_.size()) {
    scratch.acc.assign(fps_.size(), 0.0);
    scratch.count.assign(fps_.size(), 0);
  }
  scratch.touched.clear();
  const double m = cfg_.missing_dbm;
  const double inv_2s2 = 1.0 / (2.0 * cfg_.gaussian_sigma_db * cfg_.gaussian_sigma_db);
  double q_total = 0.0;
  for (const Ap& a : q) {
    double xa = 0.0;
    if (kind_ == kWknn) q_total += (a.rssi - m) * (a.rssi - m);
    if (kind_ == kSorensen) {
      xa = std::pow(std::max(0.0, (a.rssi - m) / -m), cfg_.powed_exponent);
      q_total += xa;
    }
    const auto it = std::lower_bound(macs_.begin(), macs_.end(), a.mac);
    if (it == macs_.end() || *it != a.mac) continue;
    for (const Posting& p : postings_[static_cast<std::size_t>(it - macs_.begin())]) {
      double c = 0.0;
      const double b = p.rssi;
      switch (kind_) {
        case kPaper:
          c = paper_c(a.rssi, b);
          break;
        case kWknn:  // Euclidean over the union, only the shared terms differ from "all missing"
          c = (a.rssi - b) * (a.rssi - b) - (a.rssi - m) * (a.rssi - m) - (b - m) * (b - m);
          break;
        case kSorensen: {
          const double xb = std::pow(std::max(0.0, (b - m) / -m), cfg_.powed_exponent);
          c = std::abs(xa - xb) - xa - xb;
          break;
        }
        default:
          c = std::exp(-(a.rssi - b) * (a.rssi - b) * inv_2s2);
      }
      if (scratch.count[p.fingerprint] == 0) scratch.touched.push_back(static_cast<std::uint32_t>(p.fingerprint));
      scratch.acc[p.fingerprint] += c;
      ++scratch.count[p.fingerprint];
    }
  }
  std::vector<WifiMatch> all;
  all.reserve(scratch.touched.size());
  for (const std::uint32_t f : scratch.touched) {
    const double acc = scratch.acc[f];
    const int shared = scratch.count[f];
    double s = acc;
    if (kind_ == kWknn) s = -std::sqrt(std::max(0.0, q_total + fp_total_[f] + acc));
    if (kind_ == kSorensen) {
      const double den = q_total + fp_total_[f];
      s = den > 0.0 ? -(den + acc) / den : -1.0;
    }
    if (kind_ == kGaussian) s = acc / (static_cast<double>(q.size()) + fp_total_[f] - shared);
    all.push_back({f, s, shared});
    scratch.acc[f] = 0.0;
    scratch.count[f] = 0;
  }
  return top_k(std::move(all), k);
}

std::optional<Eigen::Vector3d> weighted_position(const std::vector<WifiMatch>& matches,
                                                 const std::vector<Fingerprint>& fingerprints, std::size_t k,
                                                 const std::string& scorer) {
  if (matches.empty()) return std::nullopt;
  const int kind = kind_of(scorer);
  k = std::max<std::size_t>(1, std::min(k, matches.size()));
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double wsum = 0.0;
  for (std::size_t i = 0; i < k; ++i) {
    const WifiMatch& mt = matches[i];
    if (mt.fingerprint >= fingerprints.size()) throw UsageError("weighted_position: fingerprint index out of range");
    const double d = (kind == kWknn || kind == kSorensen) ? -mt.score : 1.0 / std::max(1e-12, mt.score);
    const double w = 1.0 / (1e-6 + std::max(0.0, d));
    sum += w * fingerprints[mt.fingerprint].position_map;
    wsum += w;
  }
  return Eigen::Vector3d(sum / wsum);
}

}  // namespace radiomap::reloc
