// Radio rasters on the free-space grid: geodesic reach, IDW and GP interpolation, layers and coverage gaps.
#include "radiomap/radio/radio_map.hpp"
#include "radiomap/radio/requirements.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <map>
#include <memory>
#include <queue>
#include <thread>
#include <utility>

#include "radiomap/error.hpp"

namespace radiomap::radio {

void GridGeometry::validate(const std::string& what) const {
  if (!(resolution > 0.0) || !std::isfinite(resolution))
    throw UsageError(what + ": grid resolution must be > 0 (got " + std::to_string(resolution) + ")");
  if (width <= 0 || height <= 0)
    throw UsageError(what + ": grid size must be positive (got " + std::to_string(width) + "x" +
                     std::to_string(height) + ")");
}

std::size_t FreeSpaceGrid::free_count() const {
  return static_cast<std::size_t>(std::count(cells.begin(), cells.end(), CellState::Free));
}

FreeSpaceGrid FreeSpaceGrid::filled(const GridGeometry& geometry, CellState state) {
  geometry.validate("FreeSpaceGrid::filled");
  FreeSpaceGrid g;
  g.geometry = geometry;
  g.cells.assign(geometry.size(), state);
  g.source = "synthetic";
  return g;
}

void FreeSpaceGrid::fill_rect(double x0, double y0, double x1, double y1, CellState state) {
  for (int j = 0; j < geometry.height; ++j) {
    const double y = geometry.cell_y(j);
    if (y < y0 || y > y1) continue;
    for (int i = 0; i < geometry.width; ++i) {
      const double x = geometry.cell_x(i);
      if (x >= x0 && x <= x1) cells[geometry.index(i, j)] = state;
    }
  }
}

float Raster::sample(double x, double y) const {
  const int i = geometry.col_of(x), j = geometry.row_of(y);
  if (!geometry.contains(i, j)) return NAN;
  return at(i, j);
}

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// GP covariance: squared exponential tapered by Wendland's C2 function of support c (covariance tapering:
// the product of two positive-definite kernels is positive definite, and it reaches 0 smoothly at d = c, so the
// truncation to the geodesic reach does not break K).
//   k(d) = sf2 exp(-d^2 / (2 l^2)) (1 - d/c)^4 (4 d/c + 1)   for d < c, else 0
inline double gp_kernel(double d, double sf2, double two_l2, double c) {
  if (!(d < c)) return 0.0;
  const double r = d / c, t = 1.0 - r;
  return sf2 * std::exp(-d * d / two_l2) * (t * t) * (t * t) * (4.0 * r + 1.0);
}

struct Move {
  int dx, dy;
  float cost;  // [cells]
  // cells (relative) the segment crosses besides the two end cells; must all be free
  int n_req;
  int req[2][2];
};

// 16-connected neighbourhood: 4 axial, 4 diagonal, 8 knight moves. A move is allowed only when the cells its
// segment passes through are free, so no path cuts a wall's corner.
std::vector<Move> make_moves() {
  std::vector<Move> m;
  const float s2 = std::sqrt(2.0f), s5 = std::sqrt(5.0f);
  for (int sx : {-1, 1}) {
    m.push_back({sx, 0, 1.0f, 0, {{0, 0}, {0, 0}}});
    m.push_back({0, sx, 1.0f, 0, {{0, 0}, {0, 0}}});
  }
  for (int sx : {-1, 1})
    for (int sy : {-1, 1}) {
      m.push_back({sx, sy, s2, 2, {{sx, 0}, {0, sy}}});
      m.push_back({2 * sx, sy, s5, 2, {{sx, 0}, {sx, sy}}});
      m.push_back({sx, 2 * sy, s5, 2, {{0, sy}, {sx, sy}}});
    }
  return m;
}

const std::vector<Move>& moves() {
  static const std::vector<Move> m = make_moves();
  return m;
}

// The free cell nearest to p within snap_m, with the distance [m] from p to its centre; -1 when none.
long nearest_free_cell(const FreeSpaceGrid& grid, const Eigen::Vector2d& p, double snap_m, double& offset_m) {
  const auto& g = grid.geometry;
  const int ci = g.col_of(p.x()), cj = g.row_of(p.y());
  if (grid.is_free(ci, cj)) {
    offset_m = std::hypot(p.x() - g.cell_x(ci), p.y() - g.cell_y(cj));
    return static_cast<long>(g.index(ci, cj));
  }
  const int r = static_cast<int>(std::ceil(snap_m / g.resolution));
  long best = -1;
  double best_d = snap_m;
  for (int j = cj - r; j <= cj + r; ++j)
    for (int i = ci - r; i <= ci + r; ++i) {
      if (!grid.is_free(i, j)) continue;
      const double d = std::hypot(p.x() - g.cell_x(i), p.y() - g.cell_y(j));
      if (d <= best_d && (best < 0 || d < best_d)) {
        best_d = d;
        best = static_cast<long>(g.index(i, j));
      }
    }
  offset_m = best_d;
  return best;
}

// Dijkstra over free cells from several (cell, initial distance [m]) seeds, bounded by max_m.
// dist must be pre-filled with kInf; every cell it sets is appended to touched (when non-null).
void dijkstra(const FreeSpaceGrid& grid, const std::vector<std::pair<long, float>>& seeds, double max_m,
              std::vector<float>& dist, std::vector<std::uint32_t>* touched) {
  const auto& g = grid.geometry;
  const float res = static_cast<float>(g.resolution);
  using Item = std::pair<float, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  for (const auto& [cell, d0] : seeds) {
    if (cell < 0 || d0 > max_m) continue;
    if (d0 < dist[cell]) {
      if (dist[cell] == kInf && touched) touched->push_back(static_cast<std::uint32_t>(cell));
      dist[cell] = d0;
      open.push({d0, static_cast<std::uint32_t>(cell)});
    }
  }
  const auto& mv = moves();
  while (!open.empty()) {
    const auto [d, c] = open.top();
    open.pop();
    if (d > dist[c]) continue;
    const int i = static_cast<int>(c % g.width), j = static_cast<int>(c / g.width);
    for (const Move& m : mv) {
      const int ni = i + m.dx, nj = j + m.dy;
      if (!grid.is_free(ni, nj)) continue;
      bool ok = true;
      for (int r = 0; r < m.n_req && ok; ++r) ok = grid.is_free(i + m.req[r][0], j + m.req[r][1]);
      if (!ok) continue;
      const float nd = d + m.cost * res;
      if (nd > max_m) continue;
      const std::size_t n = g.index(ni, nj);
      if (nd < dist[n]) {
        if (dist[n] == kInf && touched) touched->push_back(static_cast<std::uint32_t>(n));
        dist[n] = nd;
        open.push({nd, static_cast<std::uint32_t>(n)});
      }
    }
  }
}

}  // namespace

std::vector<float> geodesic_distance(const FreeSpaceGrid& grid, const std::vector<Eigen::Vector2d>& seeds,
                                     double max_distance_m, double snap_m) {
  grid.geometry.validate("geodesic_distance");
  std::vector<float> dist(grid.geometry.size(), kInf);
  std::vector<std::pair<long, float>> s;
  for (const auto& p : seeds) {
    double off = 0;
    const long c = nearest_free_cell(grid, p, snap_m, off);
    if (c >= 0) s.push_back({c, static_cast<float>(off)});
  }
  dijkstra(grid, s, max_distance_m, dist, nullptr);
  return dist;
}

std::string to_string(InterpolationMethod m) { return m == InterpolationMethod::Idw ? "idw" : "gp"; }

InterpolationMethod interpolation_method_from_string(const std::string& s) {
  if (s == "idw") return InterpolationMethod::Idw;
  if (s == "gp" || s == "kriging") return InterpolationMethod::Gp;
  throw UsageError("interpolation method '" + s + "': expected idw or gp");
}

RadioSamples RadioSamples::from_fingerprints(const std::vector<Fingerprint>& fingerprints) {
  RadioSamples out;
  std::map<Mac, std::pair<std::string, int>> seen;  // SSID, channel
  for (const auto& fp : fingerprints)
    for (const auto& r : fp.readings) {
      auto& [s, ch] = seen[r.mac];
      if (s.empty()) s = r.ssid;
      if (ch == 0) ch = r.channel;
    }
  for (const auto& [mac, sc] : seen) {
    out.macs.push_back(mac);
    out.ssids.push_back(sc.first);
    out.channels.push_back(sc.second);
  }
  out.rssi.assign(out.macs.size(), std::vector<float>(fingerprints.size(), NAN));
  for (std::size_t k = 0; k < fingerprints.size(); ++k) {
    out.positions.emplace_back(fingerprints[k].position_map.x(), fingerprints[k].position_map.y());
    for (const auto& r : fingerprints[k].readings) {
      const int a = out.find(r.mac);
      float& v = out.rssi[a][k];
      v = std::isnan(v) ? static_cast<float>(r.rssi_dbm) : std::max(v, static_cast<float>(r.rssi_dbm));
    }
  }
  return out;
}

int RadioSamples::find(Mac mac) const {
  const auto it = std::lower_bound(macs.begin(), macs.end(), mac);
  return it != macs.end() && *it == mac ? static_cast<int>(it - macs.begin()) : -1;
}

namespace {

// Grid index -> number among the reached cells (their rank in grid order), in O(1) from a bit set and a count per
// 64 cells: 4.5 bits per grid cell, where a table of 32-bit numbers would take 32.
class CellRank {
 public:
  explicit CellRank(const std::vector<std::uint8_t>& mask)
      : bits_((mask.size() + 63) / 64, 0), before_(bits_.size(), 0) {
    for (std::size_t c = 0; c < mask.size(); ++c)
      if (mask[c]) bits_[c >> 6] |= std::uint64_t{1} << (c & 63);
    std::uint32_t n = 0;
    for (std::size_t w = 0; w < bits_.size(); ++w) {
      before_[w] = n;
      n += static_cast<std::uint32_t>(__builtin_popcountll(bits_[w]));
    }
  }
  std::uint32_t operator()(std::uint32_t c) const {
    const std::uint64_t below = (std::uint64_t{1} << (c & 63)) - 1;
    return before_[c >> 6] + static_cast<std::uint32_t>(__builtin_popcountll(bits_[c >> 6] & below));
  }

 private:
  std::vector<std::uint64_t> bits_;
  std::vector<std::uint32_t> before_;
};

// One fingerprint's bounded Dijkstra: the same moves, costs and bound as dijkstra() above, so the same distances,
// bit for bit, computed faster:
// - on a window of the grid around the seed cell: every cell a path of length <= max_m reaches has its centre within
//   max_m of the seed's, so within floor(max_m / res) + 1 cells of it in x and in y (one more is kept for rounding).
//   The window's free cells are copied into a byte mask with a 2-cell border of non-free cells (no bounds checks; a
//   move's intermediate cells lie between its ends, so inside the window when both ends are);
// - with a bucket queue (Dial's) instead of a binary heap: buckets res/2 wide. Every move costs at least res, so a
//   cell's final distance exceeds that of the cell it is reached from by more than a bucket: when bucket k is taken,
//   every cell in it is final (it can only be reached from earlier buckets) and its cells relax only later buckets.
//   Dijkstra's distances do not depend on the order in which cells of final distance are expanded, so they are
//   those of the heap, float for float;
// - the reached cells are read back in grid order by scanning their bounding box (no sort).
// The window's state is reset after each call, so one WindowDijkstra serves every fingerprint of a thread.
class WindowDijkstra {
 public:
  WindowDijkstra(const FreeSpaceGrid& grid, double max_m) : grid_(grid), max_m_(max_m) {
    const auto& g = grid.geometry;
    const double r = std::floor(max_m / g.resolution) + 2.0;
    radius_ = static_cast<int>(std::min<double>(r, std::max(g.width, g.height)));
    side_ = 2 * radius_ + 1;
    stride_ = side_ + 2 * kPad;
    const std::size_t n = static_cast<std::size_t>(stride_) * stride_;
    dist_.assign(n, kInf);
    free_.assign(n, 0);
    settled_.assign(n, 0);
    res_ = static_cast<float>(g.resolution);
    bucket_m_ = 0.5 * g.resolution;
    buckets_.resize(static_cast<std::size_t>(std::floor(max_m / bucket_m_)) + 2);
    for (const Move& m : moves()) {
      LocalMove lm;
      lm.to = m.dx + m.dy * stride_;
      lm.step = m.cost * res_;
      lm.n_req = m.n_req;
      for (int k = 0; k < m.n_req; ++k) lm.req[k] = m.req[k][0] + m.req[k][1] * stride_;
      local_moves_.push_back(lm);
    }
  }

  // The cells reached from `seed` (a free grid cell) starting at distance d0 [m]: grid indices ascending and their
  // distances [m].
  void run(long seed, float d0, std::vector<std::uint32_t>& cells, std::vector<float>& dist) {
    const auto& g = grid_.geometry;
    cells.clear();
    dist.clear();
    if (!(d0 <= max_m_)) return;
    const int si = static_cast<int>(seed % g.width), sj = static_cast<int>(seed / g.width);
    i0_ = si - radius_ - kPad;  // grid column of local column 0 (the border included)
    j0_ = sj - radius_ - kPad;
    // the window's free mask (the border and cells outside the grid stay 0)
    for (int lj = kPad; lj < kPad + side_; ++lj) {
      const int j = j0_ + lj;
      std::uint8_t* row = &free_[static_cast<std::size_t>(lj) * stride_];
      if (j < 0 || j >= g.height) {
        std::fill(row + kPad, row + kPad + side_, std::uint8_t{0});
        continue;
      }
      for (int li = kPad; li < kPad + side_; ++li) {
        const int i = i0_ + li;
        row[li] = i >= 0 && i < g.width && grid_.cells[g.index(i, j)] == CellState::Free;
      }
    }
    int lo_i = stride_, hi_i = -1, lo_j = stride_, hi_j = -1;
    auto reach = [&](std::uint32_t c, float d) {
      if (dist_[c] == kInf) {
        const int li = static_cast<int>(c % stride_), lj = static_cast<int>(c / stride_);
        lo_i = std::min(lo_i, li);
        hi_i = std::max(hi_i, li);
        lo_j = std::min(lo_j, lj);
        hi_j = std::max(hi_j, lj);
      }
      dist_[c] = d;
      buckets_[static_cast<std::size_t>(d / bucket_m_)].push_back(c);
    };
    reach(static_cast<std::uint32_t>((sj - j0_) * stride_ + (si - i0_)), d0);
    for (std::size_t k = 0; k < buckets_.size(); ++k) {
      for (std::size_t e = 0; e < buckets_[k].size(); ++e) {  // (no push into bucket k while it is taken)
        const std::uint32_t c = buckets_[k][e];
        if (settled_[c]) continue;
        settled_[c] = 1;
        const float d = dist_[c];
        for (const LocalMove& m : local_moves_) {
          const std::uint32_t n = static_cast<std::uint32_t>(static_cast<int>(c) + m.to);
          if (!free_[n]) continue;
          if (m.n_req && (!free_[c + m.req[0]] || !free_[c + m.req[1]])) continue;
          const float nd = d + m.step;
          if (nd > max_m_) continue;
          if (nd < dist_[n]) reach(n, nd);
        }
      }
      buckets_[k].clear();
    }
    // read back in grid order: rows of the bounding box, then columns
    for (int lj = lo_j; lj <= hi_j; ++lj)
      for (int li = lo_i; li <= hi_i; ++li) {
        const std::size_t c = static_cast<std::size_t>(lj) * stride_ + li;
        if (dist_[c] == kInf) continue;
        cells.push_back(static_cast<std::uint32_t>(g.index(i0_ + li, j0_ + lj)));
        dist.push_back(dist_[c]);
        dist_[c] = kInf;
        settled_[c] = 0;
      }
  }

 private:
  static constexpr int kPad = 2;  // the longest move is 2 cells
  struct LocalMove {
    int to = 0;      // offset of the target cell in the window
    float step = 0;  // [m] m.cost * res, as dijkstra() computes it
    int n_req = 0;
    int req[2] = {0, 0};
  };
  const FreeSpaceGrid& grid_;
  double max_m_;
  float res_ = 0;
  double bucket_m_ = 0;
  int radius_ = 0, side_ = 0, stride_ = 0, i0_ = 0, j0_ = 0;
  std::vector<float> dist_;
  std::vector<std::uint8_t> free_, settled_;
  std::vector<std::vector<std::uint32_t>> buckets_;
  std::vector<LocalMove> local_moves_;
};

// Runs fn(t, k) for k = 0 .. n - 1 on `threads` threads (t = the thread's number), fn(0, .) on the calling one;
// rethrows the first exception a thread threw.
template <class Fn>
void parallel_for(std::size_t n, unsigned threads, Fn&& fn) {
  threads = static_cast<unsigned>(std::max<std::size_t>(1, std::min<std::size_t>(threads, n)));
  std::atomic<std::size_t> next{0};
  std::vector<std::exception_ptr> errors(threads);
  auto work = [&](unsigned t) {
    try {
      for (std::size_t k; (k = next.fetch_add(1)) < n;) fn(t, k);
    } catch (...) {
      errors[t] = std::current_exception();
      next = n;
    }
  };
  std::vector<std::thread> helpers;
  for (unsigned t = 1; t < threads; ++t) helpers.emplace_back(work, t);
  work(0);
  for (auto& h : helpers) h.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace

RadioInterpolator::RadioInterpolator(const FreeSpaceGrid& grid, const RadioSamples& samples,
                                     const InterpolationConfig& config, unsigned threads)
    : grid_(&grid), samples_(&samples), config_(config) {
  const auto& g = grid.geometry;
  g.validate("RadioInterpolator");
  if (!(config.max_distance_m > 0)) throw UsageError("interpolation: max_distance_m must be > 0");
  if (!(config.idw_power > 0) || !(config.idw_min_distance_m > 0))
    throw UsageError("interpolation: idw_power and idw_min_distance_m must be > 0");
  if (!(config.gp_length_scale_m > 0) || !(config.gp_signal_sigma_db > 0) || !(config.gp_noise_sigma_db >= 0))
    throw UsageError("interpolation: gp_length_scale_m and gp_signal_sigma_db must be > 0, noise >= 0");
  if (g.size() > std::numeric_limits<std::uint32_t>::max())
    throw UsageError("interpolation: a grid of " + std::to_string(g.size()) + " cells is too large");
  if (threads == 0) threads = std::min(8u, std::max(1u, std::thread::hardware_concurrency()));

  // Geodesic reach of each fingerprint, one bounded Dijkstra each, on the threads (each result is independent).
  const std::size_t n_samples = samples.positions.size();
  std::vector<long> sample_cell(n_samples, -1);
  std::vector<float> sample_off(n_samples, 0.0f);
  sample_used_.assign(n_samples, -1);
  for (std::size_t s = 0; s < n_samples; ++s) {
    double off = 0;
    sample_cell[s] = nearest_free_cell(grid, samples.positions[s], config.snap_m, off);
    sample_off[s] = static_cast<float>(off);
    if (sample_cell[s] < 0) {
      ++result_.samples_dropped;
      continue;
    }
    sample_used_[s] = static_cast<int>(reach_.size());
    reach_.emplace_back();
  }
  result_.samples_used = reach_.size();
  std::vector<long> used_cell(reach_.size());
  std::vector<float> used_off(reach_.size());
  for (std::size_t s = 0; s < n_samples; ++s)
    if (sample_used_[s] >= 0) {
      used_cell[sample_used_[s]] = sample_cell[s];
      used_off[sample_used_[s]] = sample_off[s];
    }
  const bool idw = config.method == InterpolationMethod::Idw;
  std::vector<std::vector<std::uint32_t>> grid_cells(reach_.size());  // grid indices, until numbered
  {
    std::vector<std::unique_ptr<WindowDijkstra>> windows(threads);
    parallel_for(reach_.size(), threads, [&](unsigned t, std::size_t a) {
      if (!windows[t]) windows[t] = std::make_unique<WindowDijkstra>(grid, config.max_distance_m);
      Reach& r = reach_[a];
      windows[t]->run(used_cell[a], used_off[a], grid_cells[a], r.dist);
      if (idw) {  // max(d, min)^p, and in place of d the weight 1 / max(d, min)^p (summed below)
        r.idw_pow.resize(r.dist.size());
        for (std::size_t k = 0; k < r.dist.size(); ++k) {
          const double dp = std::pow(std::max<double>(r.dist[k], config.idw_min_distance_m), config.idw_power);
          r.idw_pow[k] = static_cast<float>(dp);
          r.dist[k] = static_cast<float>(1.0 / dp);
        }
      }
    });
  }
  reached_.assign(g.size(), 0);
  for (const auto& cells : grid_cells)
    for (const auto c : cells) reached_[c] = 1;
  for (std::size_t c = 0; c < g.size(); ++c)
    if (reached_[c]) cells_.push_back(static_cast<std::uint32_t>(c));
  result_.cells_reached = cells_.size();
  {
    const CellRank rank(reached_);
    parallel_for(reach_.size(), threads, [&](unsigned, std::size_t a) {
      std::vector<std::uint32_t>& cells = grid_cells[a];
      for (auto& c : cells) c = rank(c);
      reach_[a].cells.swap(cells);
      std::vector<std::uint32_t>().swap(cells);
    });
  }

  if (idw) {
    // sum_i w_i per cell, the fingerprints in order (the same float sums whatever the thread count)
    idw_den_.assign(cells_.size(), 0.0f);
    for (auto& r : reach_) {
      for (std::size_t k = 0; k < r.cells.size(); ++k) idw_den_[r.cells[k]] += r.dist[k];  // the weights
      std::vector<float>().swap(r.dist);
    }
    return;
  }

  // GP: K_ij = k(d_ij) between used fingerprints (geodesic, symmetrised), factorised once.
  const std::size_t n = reach_.size();
  const CellRank rank(reached_);
  std::vector<std::uint32_t> used_number(n);
  constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();  // a seed no fingerprint reaches
  for (std::size_t a = 0; a < n; ++a)
    used_number[a] = reached_[used_cell[a]] ? rank(static_cast<std::uint32_t>(used_cell[a])) : kNone;
  std::vector<float> dist(cells_.size(), kInf);
  Eigen::MatrixXd D = Eigen::MatrixXd::Constant(n, n, std::numeric_limits<double>::infinity());
  for (std::size_t a = 0; a < n; ++a) {
    const auto& r = reach_[a];
    for (std::size_t k = 0; k < r.cells.size(); ++k) dist[r.cells[k]] = r.dist[k];
    for (std::size_t b = 0; b < n; ++b) D(a, b) = used_number[b] == kNone ? kInf : dist[used_number[b]];
    for (auto cell : r.cells) dist[cell] = kInf;
  }
  const double l2 = 2.0 * config.gp_length_scale_m * config.gp_length_scale_m;
  const double sf2 = config.gp_signal_sigma_db * config.gp_signal_sigma_db;
  parallel_for(n, threads, [&](unsigned, std::size_t a) {
    Reach& r = reach_[a];
    r.gp_k.resize(r.dist.size());
    for (std::size_t k = 0; k < r.dist.size(); ++k)
      r.gp_k[k] = gp_kernel(static_cast<double>(r.dist[k]), sf2, l2, config.max_distance_m);
    std::vector<float>().swap(r.dist);
  });
  Eigen::MatrixXd K(n, n);
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = 0; b < n; ++b) {
      const double dab = D(a, b), dba = D(b, a);
      const double d = std::isfinite(dab) && std::isfinite(dba) ? 0.5 * (dab + dba) : std::min(dab, dba);
      K(a, b) = gp_kernel(d, sf2, l2, config.max_distance_m);
    }
  const double sn2 = config.gp_noise_sigma_db * config.gp_noise_sigma_db;
  double jitter = 0.0;
  for (int attempt = 0; attempt < 12; ++attempt) {
    Eigen::MatrixXd A = K;
    A.diagonal().array() += sn2 + jitter;
    Eigen::LLT<Eigen::MatrixXd> llt(A);
    if (llt.info() == Eigen::Success) {
      gp_chol_ = llt.matrixL();
      result_.gp_jitter = jitter;
      return;
    }
    jitter = jitter == 0.0 ? 1e-6 * sf2 : jitter * 10.0;
  }
  throw Error("GP interpolation: the kernel matrix of " + std::to_string(n) +
              " fingerprints is not positive definite even with jitter; use --method idw");
}

void RadioInterpolator::interpolate_ap_reached(std::size_t ap, std::vector<float>& out) const {
  if (ap >= samples_->macs.size()) throw UsageError("interpolate_ap: AP index out of range");
  const auto& values = samples_->rssi[ap];
  const float floor_dbm = static_cast<float>(config_.missing_rssi_dbm);
  out.assign(cells_.size(), 0.0f);  // the sum, then the value

  if (config_.method == InterpolationMethod::Idw) {
    // v = floor + sum_{heard} w_i (s_i - floor) / sum_i w_i  (not heard: s_i = floor, contributes 0)
    for (std::size_t s = 0; s < values.size(); ++s) {
      if (sample_used_[s] < 0 || std::isnan(values[s])) continue;
      const auto& r = reach_[sample_used_[s]];
      const float ds = values[s] - floor_dbm;
      const std::uint32_t* cell = r.cells.data();
      const float* wp = r.idw_pow.data();
      for (std::size_t k = 0, m = r.cells.size(); k < m; ++k) out[cell[k]] += ds / wp[k];
    }
    for (std::size_t k = 0; k < cells_.size(); ++k) out[k] = floor_dbm + out[k] / idw_den_[k];
    return;
  }

  // GP: alpha = (K + sn^2 I)^-1 (s - mu); v(c) = mu + sum_i k(d_ic) alpha_i.
  const std::size_t n = reach_.size();
  Eigen::VectorXd y = Eigen::VectorXd::Zero(n);
  bool any = false;
  for (std::size_t s = 0; s < values.size(); ++s)
    if (sample_used_[s] >= 0 && !std::isnan(values[s])) {
      y(sample_used_[s]) = values[s] - config_.missing_rssi_dbm;
      any = true;
    }
  if (any) {
    const auto L = gp_chol_.triangularView<Eigen::Lower>();
    Eigen::VectorXd alpha = L.solve(y);
    L.transpose().solveInPlace(alpha);
    const double amax = alpha.cwiseAbs().maxCoeff();
    for (std::size_t a = 0; a < n; ++a) {
      if (std::abs(alpha(a)) <= 1e-9 * amax) continue;  // contributes < 1e-9 of the largest term
      const auto& r = reach_[a];
      const double al = alpha(a);
      for (std::size_t k = 0; k < r.cells.size(); ++k) out[r.cells[k]] += static_cast<float>(r.gp_k[k] * al);
    }
  }
  for (float& v : out) v = floor_dbm + v;
}

Raster RadioInterpolator::interpolate_ap(std::size_t ap) const {
  std::vector<float> v;
  interpolate_ap_reached(ap, v);
  Raster out;
  out.geometry = grid_->geometry;
  out.values.assign(out.geometry.size(), NAN);
  for (std::size_t k = 0; k < cells_.size(); ++k) out.values[cells_[k]] = v[k];
  return out;
}

std::string to_string(HeatmapMode m) {
  switch (m) {
    case HeatmapMode::Ap:
      return "ap";
    case HeatmapMode::Strongest:
      return "strongest";
    case HeatmapMode::Second:
      return "second";
    case HeatmapMode::Count:
      return "count";
    case HeatmapMode::Coverage:
      return "coverage";
    case HeatmapMode::CoChannel:
      return "cochannel";
  }
  return "?";
}

bool channels_overlap_24ghz(int a, int b) { return a >= 1 && a <= 14 && b >= 1 && b <= 14 && std::abs(a - b) <= 4; }

HeatmapMode heatmap_mode_from_string(const std::string& s) {
  if (s == "ap") return HeatmapMode::Ap;
  if (s == "strongest") return HeatmapMode::Strongest;
  if (s == "second") return HeatmapMode::Second;
  if (s == "count") return HeatmapMode::Count;
  if (s == "coverage") return HeatmapMode::Coverage;
  if (s == "cochannel") return HeatmapMode::CoChannel;
  throw UsageError("heatmap mode '" + s + "': expected ap, strongest, second, count, coverage or cochannel");
}

namespace {

/// "; the APs heard: ssid mac, ..." (at most 20, by SSID then MAC), for an --ap that names none of them.
std::string heard_aps(const RadioSamples& samples) {
  std::vector<std::string> names;
  for (std::size_t a = 0; a < samples.macs.size(); ++a)
    names.push_back((samples.ssids[a].empty() ? std::string("(hidden)") : samples.ssids[a]) + " " +
                    format_mac(samples.macs[a]));
  std::sort(names.begin(), names.end());
  std::string s = "; the fingerprints hear " + std::to_string(names.size()) + " APs (SSID MAC): ";
  for (std::size_t i = 0; i < names.size() && i < 20; ++i) s += (i ? ", " : "") + names[i];
  if (names.size() > 20) s += ", ... (" + std::to_string(names.size() - 20) + " more; `radiomap info` lists all)";
  return s;
}

int resolve_ap(const RadioSamples& samples, const std::string& ap) {
  Mac mac = 0;
  if (parse_mac(ap, mac)) {
    const int a = samples.find(mac);
    if (a < 0) throw UsageError("AP " + ap + " is not heard in any fingerprint" + heard_aps(samples));
    return a;
  }
  int best = -1;
  float best_rssi = -1e9f;
  for (std::size_t a = 0; a < samples.macs.size(); ++a) {
    if (samples.ssids[a] != ap) continue;
    float m = -1e9f;
    for (float v : samples.rssi[a])
      if (!std::isnan(v)) m = std::max(m, v);
    if (best < 0 || m > best_rssi) {
      best = static_cast<int>(a);
      best_rssi = m;
    }
  }
  if (best < 0)
    throw UsageError("AP '" + ap + "': no MAC or SSID of that name in the fingerprints" + heard_aps(samples));
  return best;
}

std::size_t times_heard(const RadioSamples& s, std::size_t a) {
  std::size_t n = 0;
  for (float v : s.rssi[a]) n += !std::isnan(v);
  return n;
}

// Per-cell layers on the reached cells only (numbered as RadioInterpolator::reached_cells()).
struct Accumulated {
  std::vector<float> max1, max2, count;
  std::vector<Mac> aps;
};

// A layer on the reached cells spread onto the whole grid: NaN on the cells not reached.
std::vector<float> on_grid(const RadioInterpolator& interp, const std::vector<float>& reached_values) {
  std::vector<float> out(interp.geometry().size(), NAN);
  const auto& cells = interp.reached_cells();
  for (std::size_t k = 0; k < cells.size(); ++k) out[cells[k]] = reached_values[k];
  return out;
}

// One pass over the APs: strongest, second strongest and the number of APs at or above count_dbm, per reached cell
// (where no AP has a value, the floor).
Accumulated accumulate(const RadioInterpolator& interp, const RadioSamples& samples, std::size_t min_heard,
                       double count_dbm) {
  const std::size_t n = interp.reached_count();
  Accumulated acc;
  acc.max1.assign(n, -kInf);
  acc.max2.assign(n, -kInf);
  acc.count.assign(n, 0.0f);
  std::vector<float> r;
  for (std::size_t a = 0; a < samples.macs.size(); ++a) {
    if (times_heard(samples, a) < std::max<std::size_t>(min_heard, 1)) continue;
    acc.aps.push_back(samples.macs[a]);
    interp.interpolate_ap_reached(a, r);
    for (std::size_t c = 0; c < n; ++c) {
      const float v = r[c];
      if (std::isnan(v)) continue;
      if (v > acc.max1[c]) {
        acc.max2[c] = acc.max1[c];
        acc.max1[c] = v;
      } else if (v > acc.max2[c]) {
        acc.max2[c] = v;
      }
      if (v >= count_dbm) acc.count[c] += 1.0f;
    }
  }
  const float floor_dbm = static_cast<float>(interp.config().missing_rssi_dbm);
  for (std::size_t c = 0; c < n; ++c) {
    if (acc.max1[c] == -kInf) acc.max1[c] = floor_dbm;
    if (acc.max2[c] == -kInf) acc.max2[c] = floor_dbm;
  }
  return acc;
}

// One pass over the 2.4 GHz APs: per cell the strongest one at or above thr_dbm (its channel) and how many are at
// or above it on each channel 1..14; then the count on channels overlapping the strongest one's, itself left out.
std::vector<float> co_channel(const RadioInterpolator& interp, const RadioSamples& samples, std::size_t min_heard,
                              double thr_dbm, std::vector<Mac>& aps_used) {
  const std::size_t n = interp.reached_count();
  std::vector<float> best(n, -kInf);
  std::vector<std::uint8_t> best_channel(n, 0);
  std::vector<std::uint8_t> per_channel(n * 14, 0);  // saturating counts, channels 1..14
  std::vector<float> r;
  for (std::size_t a = 0; a < samples.macs.size(); ++a) {
    const int ch = samples.channels.empty() ? 0 : samples.channels[a];
    if (ch < 1 || ch > 14 || times_heard(samples, a) < std::max<std::size_t>(min_heard, 1)) continue;
    aps_used.push_back(samples.macs[a]);
    interp.interpolate_ap_reached(a, r);
    for (std::size_t c = 0; c < n; ++c) {
      const float v = r[c];
      if (!(v >= thr_dbm)) continue;
      std::uint8_t& k = per_channel[c * 14 + static_cast<std::size_t>(ch - 1)];
      if (k < 255) ++k;
      if (v > best[c]) {
        best[c] = v;
        best_channel[c] = static_cast<std::uint8_t>(ch);
      }
    }
  }
  std::vector<float> count(n, 0.0f);
  for (std::size_t c = 0; c < n; ++c) {
    int k = 0;
    if (best_channel[c] != 0) {
      for (int ch = 1; ch <= 14; ++ch)
        if (channels_overlap_24ghz(ch, best_channel[c])) k += per_channel[c * 14 + static_cast<std::size_t>(ch - 1)];
      k -= 1;  // the strongest AP itself
    }
    count[c] = static_cast<float>(k);
  }
  return count;
}

void finish(RadioLayerResult& res, const FreeSpaceGrid& grid) {
  res.cells_free = grid.free_count();
  res.cells_interpolated = 0;
  for (float v : res.raster.values) {
    if (std::isnan(v)) continue;
    ++res.cells_interpolated;
    if (std::isnan(res.value_min) || v < res.value_min) res.value_min = v;
    if (std::isnan(res.value_max) || v > res.value_max) res.value_max = v;
  }
}

}  // namespace

RadioLayerResult compute_radio_layer(const FreeSpaceGrid& grid, const RadioSamples& samples,
                                     const RadioLayerConfig& config) {
  if (grid.free_count() == 0) throw UsageError("radio layer: the free-space grid has no free cell");
  // The layer on the reached cells, then spread onto the grid once the interpolator is gone (its per-cell data and
  // the grid-sized raster are never held together: 0.05 m on the mine, 41 M cells).
  auto interp = std::make_unique<const RadioInterpolator>(grid, samples, config.interpolation);
  RadioLayerResult res;
  res.interpolation = interp->result();
  std::vector<float> values;
  if (config.mode == HeatmapMode::Ap) {
    const int a = resolve_ap(samples, config.ap);
    interp->interpolate_ap_reached(static_cast<std::size_t>(a), values);
    res.aps_used = {samples.macs[a]};
    res.ap_label = (samples.ssids[a].empty() ? std::string("<hidden>") : samples.ssids[a]) + " (" +
                   format_mac(samples.macs[a]) + ")";
    res.quantity = "rssi";
    res.unit = "dBm";
  } else if (config.mode == HeatmapMode::CoChannel) {
    values = co_channel(*interp, samples, config.min_times_heard, config.threshold_dbm, res.aps_used);
    res.quantity = "cochannel_aps";
    res.unit = "APs";
  } else {
    Accumulated acc = accumulate(*interp, samples, config.min_times_heard, config.threshold_dbm);
    res.aps_used = acc.aps;
    res.quantity =
        config.mode == HeatmapMode::Count ? "ap_count" : (config.mode == HeatmapMode::Coverage ? "coverage" : "rssi");
    res.unit = config.mode == HeatmapMode::Count ? "APs" : (config.mode == HeatmapMode::Coverage ? "" : "dBm");
    values = std::move(config.mode == HeatmapMode::Second ? acc.max2
                                                          : (config.mode == HeatmapMode::Count ? acc.count : acc.max1));
    if (config.mode == HeatmapMode::Coverage)
      for (float& v : values)
        if (!std::isnan(v)) v = v >= config.threshold_dbm ? 1.0f : 0.0f;
  }
  const std::vector<std::uint32_t> cells = interp->reached_cells();
  interp.reset();
  res.raster.geometry = grid.geometry;
  res.raster.values.assign(grid.geometry.size(), NAN);
  for (std::size_t k = 0; k < cells.size(); ++k) res.raster.values[cells[k]] = values[k];
  finish(res, grid);
  return res;
}

RequirementsResult check_requirements(const FreeSpaceGrid& grid, const RadioSamples& samples,
                                      const RequirementsProfile& profile, const InterpolationConfig& interpolation) {
  if (grid.free_count() == 0) throw UsageError("requirements: the free-space grid has no free cell");
  const auto& g = grid.geometry;
  const double cell_m2 = g.resolution * g.resolution;
  RequirementsResult out;
  out.profile = profile;
  const bool need_rssi = !std::isnan(profile.min_rssi_dbm), need_second = !std::isnan(profile.min_second_rssi_dbm),
             need_aps = profile.min_aps > 0;
  if (need_rssi) out.rssi_ok_m2 = 0.0;
  if (need_second) out.second_ok_m2 = 0.0;
  if (need_aps) out.aps_ok_m2 = 0.0;
  // Per cell: 0 = not free, 1 = not measured, 2 = passes, 3 = fails; and which criteria it misses.
  std::vector<std::uint8_t> state(g.size(), 0), misses(g.size(), 0);
  std::vector<std::uint8_t> reached(g.size(), 0);
  Accumulated acc;
  if (!samples.positions.empty()) {
    const RadioInterpolator interp(grid, samples, interpolation);
    acc = accumulate(interp, samples, 1, profile.aps_rssi_dbm);
    acc.max1 = on_grid(interp, acc.max1);
    acc.max2 = on_grid(interp, acc.max2);
    acc.count = on_grid(interp, acc.count);
    reached = interp.reached();
  }
  for (std::size_t c = 0; c < g.size(); ++c) {
    if (grid.cells[c] != CellState::Free) continue;
    if (!reached[c]) {
      state[c] = 1;
      out.not_measured_m2 += cell_m2;
      continue;
    }
    out.measured_m2 += cell_m2;
    const bool rssi_ok = !need_rssi || acc.max1[c] >= profile.min_rssi_dbm;
    const bool second_ok = !need_second || acc.max2[c] >= profile.min_second_rssi_dbm;
    const bool aps_ok = !need_aps || acc.count[c] >= profile.min_aps;
    if (need_rssi && rssi_ok) out.rssi_ok_m2 += cell_m2;
    if (need_second && second_ok) out.second_ok_m2 += cell_m2;
    if (need_aps && aps_ok) out.aps_ok_m2 += cell_m2;
    misses[c] = static_cast<std::uint8_t>((rssi_ok ? 0 : 1) | (second_ok ? 0 : 2) | (aps_ok ? 0 : 4));
    state[c] = misses[c] ? 3 : 2;
    if (!misses[c]) out.passing_m2 += cell_m2;
  }
  // The failing areas: 4-connected components of failing cells.
  std::vector<std::uint8_t> seen(g.size(), 0);
  std::vector<std::size_t> stack;
  for (std::size_t start = 0; start < g.size(); ++start) {
    if (state[start] != 3 || seen[start]) continue;
    RequirementArea a;
    a.bbox_min = Eigen::Vector2d::Constant(1e300);
    a.bbox_max = Eigen::Vector2d::Constant(-1e300);
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    std::size_t n = 0;
    stack.assign(1, start);
    seen[start] = 1;
    while (!stack.empty()) {
      const std::size_t c = stack.back();
      stack.pop_back();
      const int i = static_cast<int>(c % static_cast<std::size_t>(g.width)),
                j = static_cast<int>(c / static_cast<std::size_t>(g.width));
      const Eigen::Vector2d p(g.cell_x(i), g.cell_y(j));
      sum += p;
      ++n;
      a.bbox_min = a.bbox_min.cwiseMin(p - Eigen::Vector2d::Constant(0.5 * g.resolution));
      a.bbox_max = a.bbox_max.cwiseMax(p + Eigen::Vector2d::Constant(0.5 * g.resolution));
      if (misses[c] & 1) a.weak_m2 += cell_m2;
      if (misses[c] & 2) a.no_second_m2 += cell_m2;
      if (misses[c] & 4) a.few_aps_m2 += cell_m2;
      const int nb[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
      for (const auto& d : nb) {
        if (!g.contains(i + d[0], j + d[1])) continue;
        const std::size_t k = g.index(i + d[0], j + d[1]);
        if (state[k] == 3 && !seen[k]) {
          seen[k] = 1;
          stack.push_back(k);
        }
      }
    }
    a.area_m2 = static_cast<double>(n) * cell_m2;
    a.centroid = sum / static_cast<double>(n);
    out.failing.push_back(a);
  }
  std::stable_sort(out.failing.begin(), out.failing.end(),
                   [](const RequirementArea& x, const RequirementArea& y) { return x.area_m2 > y.area_m2; });
  out.passed = out.measured_m2 > 0 && out.passing_m2 >= profile.min_area_share * out.measured_m2 - 1e-9;
  return out;
}

std::string Gap::main_reason() const {
  if (cells_not_measured >= cells_measured_weak && cells_not_measured >= cells_measured_few_aps) return "not measured";
  if (cells_measured_weak >= cells_measured_few_aps) return "measured weak";
  return "too few APs";
}

GapResult find_coverage_gaps(const FreeSpaceGrid& grid, const RadioSamples& samples, const GapConfig& config) {
  const auto& g = grid.geometry;
  g.validate("find_coverage_gaps");
  GapResult out;
  out.geometry = g;
  out.mask.assign(g.size(), 0);
  const double cell_area = g.resolution * g.resolution;
  out.free_area_m2 = static_cast<double>(grid.free_count()) * cell_area;

  std::vector<std::uint8_t> far(g.size(), 0), weak(g.size(), 0), few(g.size(), 0), unmeasured(g.size(), 0);
  if (config.max_fingerprint_distance_m > 0) {
    const auto d = geodesic_distance(grid, samples.positions, config.max_fingerprint_distance_m * 1.5,
                                     config.radio.interpolation.snap_m);
    for (std::size_t c = 0; c < g.size(); ++c)
      far[c] = grid.cells[c] == CellState::Free && !(d[c] <= config.max_fingerprint_distance_m);
  }
  const bool use_rssi = !std::isnan(config.min_rssi_dbm);
  if ((use_rssi || config.min_aps > 0) && !samples.positions.empty()) {
    const RadioInterpolator interp(grid, samples, config.radio.interpolation);
    Accumulated acc = accumulate(interp, samples, config.radio.min_times_heard, config.count_rssi_dbm);
    acc.max1 = on_grid(interp, acc.max1);
    acc.count = on_grid(interp, acc.count);
    for (std::size_t c = 0; c < g.size(); ++c) {
      if (grid.cells[c] != CellState::Free) continue;
      weak[c] = use_rssi && !(acc.max1[c] >= config.min_rssi_dbm);
      few[c] = config.min_aps > 0 && !(acc.count[c] >= config.min_aps);
      unmeasured[c] = std::isnan(acc.max1[c]);  // no fingerprint reaches it: nothing was measured there
    }
    out.strongest.raster.geometry = g;
    out.strongest.raster.values = std::move(acc.max1);
    out.strongest.aps_used = acc.aps;
    out.strongest.interpolation = interp.result();
    out.strongest.quantity = "rssi";
    out.strongest.unit = "dBm";
    finish(out.strongest, grid);
  } else if (use_rssi || config.min_aps > 0) {
    for (std::size_t c = 0; c < g.size(); ++c) weak[c] = few[c] = unmeasured[c] = grid.cells[c] == CellState::Free;
  }
  out.reason.assign(g.size(), 0);
  for (std::size_t c = 0; c < g.size(); ++c) {
    out.mask[c] = far[c] || weak[c] || few[c];
    if (out.mask[c]) out.reason[c] = far[c] || unmeasured[c] ? 1 : (weak[c] ? 2 : 3);
  }

  // 8-connected components, scanned in row-major order.
  std::vector<std::uint8_t> seen(g.size(), 0);
  std::vector<std::uint32_t> stack;
  for (std::size_t start = 0; start < g.size(); ++start) {
    if (!out.mask[start] || seen[start]) continue;
    Gap gap;
    double sx = 0, sy = 0;
    int imin = g.width, imax = -1, jmin = g.height, jmax = -1;
    stack.assign(1, static_cast<std::uint32_t>(start));
    seen[start] = 1;
    while (!stack.empty()) {
      const std::uint32_t c = stack.back();
      stack.pop_back();
      const int i = static_cast<int>(c % g.width), j = static_cast<int>(c / g.width);
      ++gap.cells;
      gap.cells_far += far[c];
      gap.cells_weak += weak[c];
      gap.cells_few_aps += few[c];
      gap.cells_not_measured += out.reason[c] == 1;
      gap.cells_measured_weak += out.reason[c] == 2;
      gap.cells_measured_few_aps += out.reason[c] == 3;
      sx += g.cell_x(i);
      sy += g.cell_y(j);
      imin = std::min(imin, i);
      imax = std::max(imax, i);
      jmin = std::min(jmin, j);
      jmax = std::max(jmax, j);
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          const int ni = i + di, nj = j + dj;
          if (!g.contains(ni, nj)) continue;
          const std::size_t n = g.index(ni, nj);
          if (out.mask[n] && !seen[n]) {
            seen[n] = 1;
            stack.push_back(static_cast<std::uint32_t>(n));
          }
        }
    }
    gap.area_m2 = static_cast<double>(gap.cells) * cell_area;
    gap.area_not_measured_m2 = static_cast<double>(gap.cells_not_measured) * cell_area;
    gap.area_measured_weak_m2 = static_cast<double>(gap.cells_measured_weak) * cell_area;
    gap.area_measured_few_aps_m2 = static_cast<double>(gap.cells_measured_few_aps) * cell_area;
    if (gap.area_m2 < config.min_area_m2) {
      ++out.unlisted_small;
      continue;
    }
    gap.centroid = {sx / gap.cells, sy / gap.cells};
    gap.min = {g.origin_x + imin * g.resolution, g.origin_y + jmin * g.resolution};
    gap.max = {g.origin_x + (imax + 1) * g.resolution, g.origin_y + (jmax + 1) * g.resolution};
    out.gap_area_m2 += gap.area_m2;
    out.not_measured_area_m2 += gap.area_not_measured_m2;
    out.measured_weak_area_m2 += gap.area_measured_weak_m2;
    out.measured_few_aps_area_m2 += gap.area_measured_few_aps_m2;
    out.gaps.push_back(gap);
  }
  std::stable_sort(out.gaps.begin(), out.gaps.end(), [](const Gap& a, const Gap& b) {
    if (a.cells != b.cells) return a.cells > b.cells;
    if (a.centroid.x() != b.centroid.x()) return a.centroid.x() < b.centroid.x();
    return a.centroid.y() < b.centroid.y();
  });
  return out;
}

}  // namespace radiomap::radio
