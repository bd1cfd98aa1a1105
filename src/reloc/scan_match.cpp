// Candidate verification by correlative scan matching with branch and bound (scan_match.hpp).
#include "radiomap/reloc/scan_match.hpp"
#include "radiomap/angles.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <exception>
#include <limits>
#include <system_error>
#include <thread>
#include <tuple>
#include <unordered_map>

#include "radiomap/error.hpp"
#include "radiomap/interpolate.hpp"
#include "radiomap/voxel.hpp"

namespace radiomap::reloc {
namespace {

constexpr double kTile = 8.0;  // [m] side of the horizontal tiles the map is bucketed in

// (shifts on the unsigned bits: a negative signed value shifted left is undefined behaviour in C++17)
std::int64_t tile_key(std::int64_t tx, std::int64_t ty) {
  return static_cast<std::int64_t>((static_cast<std::uint64_t>(tx) << 32) ^
                                   (static_cast<std::uint64_t>(ty) & 0xffffffffULL));
}

/// A point of the query slice in the plane.
struct Point2 {
  float x, y;
};

/// A map point and the stamp of the earliest observation it stands for (-inf when the map has no stamps).
struct MapPoint {
  Eigen::Vector3f p;
  double stamp;
};

/// One square grid per seed: the map slice's occupancy, its likelihood field and the field's max-pool pyramid
/// (the branch and bound's upper bounds). The buffers are reused from seed to seed and call to call (one
/// workspace per thread), so that a query does not pay for fresh pages.
struct Field {
  int size = 0;  // cells per side; the seed sits at the centre of cell (half, half)
  int half = 0;
  std::vector<std::uint32_t> cnt;
  /// pyramid[0] = the likelihood field; pyramid[h](x, y) = its max over [x, x + w_h) x [y, y + w_h), w_h = the
  /// node width of level h (ScanMatchConfig::coarse_cells^h). Row-major,
  /// index = y * size + x.
  std::vector<std::vector<float>> pyramid;
  std::vector<float> row;      // scratch of the pyramid's separable max
  std::vector<double> sx, sy;  // [m] sums of the map points' coordinates per cell, from the grid's corner
  std::size_t occupied = 0;
  bool occ(std::size_t i) const { return cnt[i] != 0; }
};

/// Offsets (dx, dy) and values exp(-d^2 / (2 sigma^2)) of the cells within 3 sigma.
std::vector<std::tuple<int, int, float>> gaussian_kernel(double res, double sigma) {
  const int k = static_cast<int>(std::ceil(3.0 * sigma / res));
  std::vector<std::tuple<int, int, float>> kernel;
  for (int dy = -k; dy <= k; ++dy)
    for (int dx = -k; dx <= k; ++dx) {
      const double d2 = (dx * dx + dy * dy) * res * res;
      if (d2 > 9.0 * sigma * sigma) continue;
      kernel.emplace_back(dx, dy, static_cast<float>(std::exp(-d2 / (2.0 * sigma * sigma))));
    }
  return kernel;
}

/// The likelihood field of an occupancy grid into `f`: the max of the kernel over the occupied cells near each cell.
void likelihood_field(const std::vector<std::uint32_t>& cnt, int size,
                      const std::vector<std::tuple<int, int, float>>& kernel, std::vector<float>& f) {
  f.assign(cnt.size(), 0.0f);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      if (!cnt[static_cast<std::size_t>(y) * size + x]) continue;
      for (const auto& [dx, dy, v] : kernel) {
        const int xx = x + dx, yy = y + dy;
        if (xx < 0 || yy < 0 || xx >= size || yy >= size) continue;
        float& c = f[static_cast<std::size_t>(yy) * size + xx];
        c = std::max(c, v);
      }
    }
}

}  // namespace

struct ScanMatcher::Impl {
  ScanMatchConfig cfg;
  std::unordered_map<std::int64_t, std::vector<MapPoint>> tiles;
  std::vector<std::tuple<int, int, float>> kernel;

  /// Node width [cells] of branch-and-bound level h: coarse_cells^h.
  int node_width(int h) const {
    int w = 1;
    for (int i = 0; i < h; ++i) w *= cfg.coarse_cells;
    return w;
  }

  /// Calls f(point) for every map point of the slice |z - cz| <= band_m observed before `before_stamp`, in the
  /// tiles that cover [x0, x1] x [y0, y1] (tile by tile, x then y; each tile's run by height). The tiles' points are
  /// sorted by z: the slice is the run of each tile whose |z - cz| <= band_m (the same test as a scan of every point,
  /// which |z - cz|'s monotony on each side of cz makes a contiguous run).
  template <class F>
  void for_each_slice_point(double x0, double x1, double y0, double y1, double cz, double before_stamp, F&& f) const {
    const auto t0x = static_cast<std::int64_t>(std::floor(x0 / kTile)),
               t1x = static_cast<std::int64_t>(std::floor(x1 / kTile));
    const auto t0y = static_cast<std::int64_t>(std::floor(y0 / kTile)),
               t1y = static_cast<std::int64_t>(std::floor(y1 / kTile));
    auto below = [&](const MapPoint& m) { return m.p.z() < cz && std::abs(m.p.z() - cz) > cfg.band_m; };
    auto not_above = [&](const MapPoint& m) { return !(m.p.z() > cz && std::abs(m.p.z() - cz) > cfg.band_m); };
    for (std::int64_t tx = t0x; tx <= t1x; ++tx)
      for (std::int64_t ty = t0y; ty <= t1y; ++ty) {
        const auto it = tiles.find(tile_key(tx, ty));
        if (it == tiles.end()) continue;
        const std::vector<MapPoint>& tile = it->second;
        const auto lo = std::partition_point(tile.begin(), tile.end(), below);
        const auto hi = std::partition_point(lo, tile.end(), not_above);
        for (auto m = lo; m != hi; ++m)
          if (m->stamp < before_stamp) f(m->p);
      }
  }

  /// The seed's slice of the map as a likelihood field centred on (cx, cy), from the map points observed before
  /// `before_stamp`, into `f` (its buffers reused).
  void build_field(double cx, double cy, double cz, double before_stamp, Field& f) const {
    const double res = cfg.resolution_m;
    const int radius_cells = static_cast<int>(std::ceil(cfg.search_radius_m / res));
    const int range_cells = static_cast<int>(std::ceil(cfg.max_range_m / res)) + 1;
    f.half = radius_cells + node_width(cfg.levels) + range_cells + 1;
    f.size = 2 * f.half + 1;
    f.occupied = 0;
    const std::size_t n = static_cast<std::size_t>(f.size) * f.size;
    f.cnt.assign(n, 0);
    const double ox = cx - (f.half + 0.5) * res, oy = cy - (f.half + 0.5) * res;
    const double ex = ox + f.size * res, ey = oy + f.size * res;
    f.sx.assign(n, 0.0);
    f.sy.assign(n, 0.0);
    for_each_slice_point(ox, ex, oy, ey, cz, before_stamp, [&](const Eigen::Vector3f& p) {
      // The cell relative to the seed's (not to the grid's corner, which moves with the margin levels and
      // coarse_cells need): a point on a cell border falls on the same side whatever the search's parameters.
      const int ix = f.half + static_cast<int>(std::floor((p.x() - cx) / res + 0.5));
      const int iy = f.half + static_cast<int>(std::floor((p.y() - cy) / res + 0.5));
      if (ix < 0 || iy < 0 || ix >= f.size || iy >= f.size) return;
      const std::size_t i = static_cast<std::size_t>(iy) * f.size + ix;
      f.sx[i] += p.x() - ox;  // in double: the order of a cell's points (by height) barely shows in its float mean
      f.sy[i] += p.y() - oy;
      if (f.cnt[i]++ == 0) ++f.occupied;
    });
    f.pyramid.resize(static_cast<std::size_t>(cfg.levels) + 1);
    likelihood_field(f.cnt, f.size, kernel, f.pyramid[0]);
    // pyramid[h](x, y) = max of pyramid[h - 1] over the b x b offsets (i s, j s), s = b^(h - 1), b = coarse_cells:
    // the max of the field over [x, x + b^h)^2, an upper bound for every translation of a node of that size.
    const int bf = cfg.coarse_cells;
    for (int h = 1; h <= cfg.levels; ++h) {
      const std::vector<float>& a = f.pyramid[static_cast<std::size_t>(h - 1)];
      std::vector<float>& b = f.pyramid[static_cast<std::size_t>(h)];
      const int st = node_width(h - 1);
      std::vector<float>& row = f.row;  // max over the b offsets along x, then along y (offsets past the edge skipped)
      const std::size_t sz = static_cast<std::size_t>(f.size);
      row = a;
      for (int y = 0; y < f.size; ++y) {
        float* r = row.data() + y * sz;
        const float* src = a.data() + y * sz;
        for (int i = 1; i < bf; ++i) {
          const int o = i * st;
          for (int x = 0; x + o < f.size; ++x) r[x] = std::max(r[x], src[x + o]);
        }
      }
      b = row;
      for (int j = 1; j < bf; ++j) {
        const int o = j * st;
        for (int y = 0; y + o < f.size; ++y) {
          float* d = b.data() + y * sz;
          const float* src = row.data() + (y + o) * sz;
          for (std::size_t x = 0; x < sz; ++x) d[x] = std::max(d[x], src[x]);
        }
      }
    }
  }
};

ScanMatcher::ScanMatcher(const std::vector<Eigen::Vector3f>& map_points, const ScanMatchConfig& cfg,
                         const std::vector<double>& point_stamps)
    : impl_(std::make_unique<Impl>()) {
  if (!(cfg.resolution_m > 0) || !(cfg.sigma_m > 0) || !(cfg.band_m > 0) || !(cfg.max_range_m > cfg.min_range_m) ||
      !(cfg.search_radius_m >= 0) || !(cfg.yaw_step_deg > 0) || !(cfg.yaw_window_deg >= 0) || cfg.coarse_cells < 1 ||
      cfg.coarse_cells > 16 || cfg.levels < 0 || cfg.levels > 6 || cfg.max_points < 1 || !(cfg.fov_deg > 0) ||
      cfg.fov_deg > 360.0 || !(cfg.other_headings_weight >= 0 && cfg.other_headings_weight <= 1) ||
      !(cfg.other_headings_step_deg > 0) || cfg.threads < 1 ||
      !(cfg.displacement_weight_per_m >= 0 && std::isfinite(cfg.displacement_weight_per_m)))
    throw UsageError(
        "ScanMatchConfig: resolution_m, sigma_m, band_m, yaw_step_deg, other_headings_step_deg > 0; max_range_m > "
        "min_range_m; search_radius_m, yaw_window_deg, displacement_weight_per_m (finite) >= 0; "
        "coarse_cells in [1, 16]; levels in [0, 6]; max_points, threads >= 1; fov_deg in (0, 360]; "
        "other_headings_weight in [0, 1] required");
  if (!point_stamps.empty() && point_stamps.size() != map_points.size())
    throw UsageError("ScanMatcher: " + std::to_string(point_stamps.size()) + " stamps for " +
                     std::to_string(map_points.size()) + " map points");
  impl_->cfg = cfg;
  impl_->kernel = gaussian_kernel(cfg.resolution_m, cfg.sigma_m);
  // The map's horizontal surfaces (floors, ceilings) are dropped: inside the slice they would look like walls
  // everywhere (a sensor mounted low has the floor in its slice). On a grid of resolution_m voxels, a voxel is a
  // horizontal surface when its column holds fewer than 3 consecutive occupied voxels around it and at least 7
  // of its 8 horizontal neighbours (in its layer or the ones above and below) are occupied. Walls (tall runs)
  // and the lines of a planar scanner's map (few neighbours) stay. One point per kept voxel: its earliest (by
  // stamp, then by index), which carries the voxel's first observation.
  const double inv = 1.0 / cfg.resolution_m;
  auto key = [](std::int64_t x, std::int64_t y, std::int64_t z) { return VoxelKey::pack(x, y, z); };  // by (x, y, z)
  auto cell_of = [&](const Eigen::Vector3f& p) {
    return std::array<std::int64_t, 3>{static_cast<std::int64_t>(std::floor(p.x() * inv)),
                                       static_cast<std::int64_t>(std::floor(p.y() * inv)),
                                       static_cast<std::int64_t>(std::floor(p.z() * inv))};
  };
  const bool stamped = !point_stamps.empty();
  struct Key {
    std::int64_t first;  // voxel key
    double stamp;
    std::uint32_t index;
    bool operator<(const Key& o) const { return std::tie(first, stamp, index) < std::tie(o.first, o.stamp, o.index); }
  };
  std::vector<Key> keys;
  keys.reserve(map_points.size());
  for (std::size_t i = 0; i < map_points.size(); ++i) {
    if (!map_points[i].allFinite()) continue;
    const auto c = cell_of(map_points[i]);
    keys.push_back({key(c[0], c[1], c[2]), stamped ? point_stamps[i] : 0.0, static_cast<std::uint32_t>(i)});
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end(), [](const Key& a, const Key& b) { return a.first == b.first; }),
             keys.end());
  auto occupied = [&](std::int64_t k) {
    const auto it =
        std::lower_bound(keys.begin(), keys.end(), k, [](const Key& e, std::int64_t v) { return e.first < v; });
    return it != keys.end() && it->first == k;
  };
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const std::int64_t k = keys[i].first;
    // The column's run through this voxel: keys of one column are consecutive, ordered by z.
    int run = 1;
    for (std::size_t j = i; j > 0 && run < 3 && keys[j - 1].first == keys[j].first - 1; --j) ++run;
    for (std::size_t j = i; j + 1 < keys.size() && run < 3 && keys[j + 1].first == keys[j].first + 1; ++j) ++run;
    if (run < 3) {
      int around = 0;
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dx = -1; dx <= 1; ++dx) {
          if (!dx && !dy) continue;
          const std::int64_t n = k + dx * VoxelKey::kStepX + dy * VoxelKey::kStepY;
          if (occupied(n) || occupied(n + 1) || occupied(n - 1)) ++around;
        }
      if (around >= 7) continue;
    }
    const auto& p = map_points[keys[i].index];
    impl_
        ->tiles[tile_key(static_cast<std::int64_t>(std::floor(p.x() / kTile)),
                         static_cast<std::int64_t>(std::floor(p.y() / kTile)))]
        .push_back({p, stamped ? keys[i].stamp : -std::numeric_limits<double>::infinity()});
  }
  for (auto& [k, tile] : impl_->tiles)  // by z, so that a seed's slice is one run of each tile (build_field)
    std::stable_sort(tile.begin(), tile.end(), [](const MapPoint& a, const MapPoint& b) { return a.p.z() < b.p.z(); });
}
ScanMatcher::~ScanMatcher() = default;
ScanMatcher::ScanMatcher(ScanMatcher&&) noexcept = default;
ScanMatcher& ScanMatcher::operator=(ScanMatcher&&) noexcept = default;

const ScanMatchConfig& ScanMatcher::config() const { return impl_->cfg; }

std::vector<float> ScanMatcher::horizontal_profile(const Eigen::Vector3d& position_map, int azimuths, double range_m,
                                                   double before_stamp) const {
  return horizontal_profiles({position_map}, azimuths, range_m, before_stamp).front();
}

std::vector<std::vector<float>> ScanMatcher::horizontal_profiles(const std::vector<Eigen::Vector3d>& positions_map,
                                                                 int azimuths, double range_m,
                                                                 double before_stamp) const {
  if (azimuths < 1 || !(range_m > 0) || positions_map.empty())
    throw UsageError("horizontal_profiles: a position, azimuths >= 1 and range_m > 0 required");
  const double cz = positions_map.front().z();
  for (const auto& p : positions_map)
    if (p.z() != cz) throw UsageError("horizontal_profiles: the positions must share one height");
  const ScanMatchConfig& cfg = impl_->cfg;
  const double res = cfg.resolution_m;
  // The slice's occupancy on the map's own voxel columns (cells [i res, (i + 1) res) a side, as the map's voxels),
  // so that a surface's voxels, one point each, leave no gap a ray could slip through, and a cell is the same
  // whichever position's ray reads it. The grid covers every position's reach.
  double x0 = positions_map.front().x(), x1 = x0, y0 = positions_map.front().y(), y1 = y0;
  for (const auto& p : positions_map) {
    x0 = std::min(x0, p.x()), x1 = std::max(x1, p.x());
    y0 = std::min(y0, p.y()), y1 = std::max(y1, p.y());
  }
  x0 -= range_m + res, x1 += range_m + res, y0 -= range_m + res, y1 += range_m + res;
  const auto gx = static_cast<std::int64_t>(std::floor(x0 / res)), gy = static_cast<std::int64_t>(std::floor(y0 / res));
  const std::int64_t nx = static_cast<std::int64_t>(std::floor(x1 / res)) - gx + 1,
                     ny = static_cast<std::int64_t>(std::floor(y1 / res)) - gy + 1;
  auto index = [&](double x, double y, std::size_t& i) {
    const std::int64_t ix = static_cast<std::int64_t>(std::floor(x / res)) - gx;
    const std::int64_t iy = static_cast<std::int64_t>(std::floor(y / res)) - gy;
    if (ix < 0 || iy < 0 || ix >= nx || iy >= ny) return false;
    i = static_cast<std::size_t>(iy * nx + ix);
    return true;
  };
  std::vector<std::uint8_t> occ(static_cast<std::size_t>(nx * ny), 0);
  std::size_t cell = 0;
  impl_->for_each_slice_point(x0, x1, y0, y1, cz, before_stamp, [&](const Eigen::Vector3f& p) {
    if (index(p.x(), p.y(), cell)) occ[cell] = 1;
  });
  // Rays sampled every quarter cell (a surface's cells, 8-connected, are not crossed between samples but at a
  // corner).
  std::vector<double> dx(static_cast<std::size_t>(azimuths)), dy(static_cast<std::size_t>(azimuths));
  for (int k = 0; k < azimuths; ++k) {
    const double phi = 2.0 * kPi * k / azimuths;
    dx[static_cast<std::size_t>(k)] = std::cos(phi);
    dy[static_cast<std::size_t>(k)] = std::sin(phi);
  }
  const double step = 0.25 * res;
  std::vector<std::vector<float>> out;
  for (const auto& p : positions_map) {
    std::vector<float>& prof =
        out.emplace_back(static_cast<std::size_t>(azimuths), std::numeric_limits<float>::quiet_NaN());
    for (int k = 0; k < azimuths; ++k) {
      std::size_t i = 0;
      for (double d = cfg.min_range_m; d <= range_m; d += step) {
        if (!index(p.x() + d * dx[static_cast<std::size_t>(k)], p.y() + d * dy[static_cast<std::size_t>(k)], i)) break;
        if (occ[i]) {
          prof[static_cast<std::size_t>(k)] = static_cast<float>(d);
          break;
        }
      }
    }
  }
  return out;
}

ScanMatchResult ScanMatcher::match(const std::vector<Eigen::Vector3f>& scan_robot,
                                   const std::vector<ScanMatchSeed>& seeds) const {
  const ScanMatchConfig& cfg = impl_->cfg;
  const double res = cfg.resolution_m;
  ScanMatchResult r;

  // The query slice, one point (the cell mean) per occupied cell, in cell-key order.
  std::vector<std::tuple<std::int64_t, std::int64_t, float, float>> cells;
  cells.reserve(scan_robot.size());
  for (const auto& p : scan_robot) {
    if (!p.allFinite() || std::abs(p.z()) > cfg.band_m) continue;
    const double rh = std::hypot(p.x(), p.y());
    if (rh < cfg.min_range_m || rh > cfg.max_range_m) continue;
    cells.emplace_back(static_cast<std::int64_t>(std::floor(p.x() / res)),
                       static_cast<std::int64_t>(std::floor(p.y() / res)), p.x(), p.y());
  }
  std::sort(cells.begin(), cells.end());
  std::vector<Point2> pts;
  for (std::size_t i = 0; i < cells.size();) {
    std::size_t j = i;
    double sx = 0, sy = 0;
    while (j < cells.size() && std::get<0>(cells[j]) == std::get<0>(cells[i]) &&
           std::get<1>(cells[j]) == std::get<1>(cells[i])) {
      sx += std::get<2>(cells[j]);
      sy += std::get<3>(cells[j]);
      ++j;
    }
    pts.push_back({static_cast<float>(sx / (j - i)), static_cast<float>(sy / (j - i))});
    i = j;
  }
  const std::vector<Point2> all_pts = pts;
  if (pts.size() > cfg.max_points) {
    std::vector<Point2> strided;
    const double step = static_cast<double>(pts.size()) / static_cast<double>(cfg.max_points);
    for (std::size_t i = 0; i < cfg.max_points; ++i) strided.push_back(pts[static_cast<std::size_t>(i * step)]);
    pts = std::move(strided);
  }
  r.query_points = pts.size();
  if (pts.size() < cfg.min_points) {
    r.reason = "too few query points in the slice (" + std::to_string(pts.size()) + ", need " +
               std::to_string(cfg.min_points) + ")";
    return r;
  }
  r.attempted = true;

  // The query's slice cells in the robot frame (all of them, not strided), indexed by cell: the returns the map
  // predicts at a pose are scored by their distance to the nearest of these points.
  const int kq = static_cast<int>(std::ceil(3.0 * cfg.sigma_m / res));
  const int qh = static_cast<int>(std::ceil(cfg.max_range_m / res)) + kq + 1;
  const int qs = 2 * qh + 1;
  std::vector<std::int32_t> qindex(static_cast<std::size_t>(qs) * qs, -1);
  for (std::size_t i = 0; i < all_pts.size(); ++i) {
    const long ix = std::lround(all_pts[i].x / res) + qh, iy = std::lround(all_pts[i].y / res) + qh;
    if (ix >= 0 && iy >= 0 && ix < qs && iy < qs)
      qindex[static_cast<std::size_t>(iy) * qs + ix] = static_cast<std::int32_t>(i);
  }
  const double inv_2s2 = 1.0 / (2.0 * cfg.sigma_m * cfg.sigma_m), cut2 = 9.0 * cfg.sigma_m * cfg.sigma_m;
  auto query_likelihood = [&](double x, double y) {  // robot frame [m]
    const long cx = std::lround(x / res) + qh, cy = std::lround(y / res) + qh;
    double best = cut2;
    for (long yy = std::max(0L, cy - kq); yy <= std::min<long>(qs - 1, cy + kq); ++yy)
      for (long xx = std::max(0L, cx - kq); xx <= std::min<long>(qs - 1, cx + kq); ++xx) {
        const std::int32_t i = qindex[static_cast<std::size_t>(yy) * qs + xx];
        if (i < 0) continue;
        const double dx = all_pts[static_cast<std::size_t>(i)].x - x, dy = all_pts[static_cast<std::size_t>(i)].y - y;
        best = std::min(best, dx * dx + dy * dy);
      }
    return best >= cut2 ? 0.0 : std::exp(-best * inv_2s2);
  };
  // Map -> query agreement at a pose: ray-cast the map slice from the pose over n_rays azimuths; each first hit
  // (the return the map predicts, at the mean of its cell's map points) is scored against the query's points.
  const int n_rays = 360;
  auto map_score = [&](const Field& f, int tx, int ty, double yaw) {
    const int px = f.half + tx, py = f.half + ty;
    const double rx = (px + 0.5) * res, ry = (py + 0.5) * res;  // the robot, from the field's corner
    const double cy = std::cos(yaw), sy = std::sin(yaw);
    const double step = 0.5 * res;
    double sum = 0.0;
    int hits = 0;
    for (int k = 0; k < n_rays; ++k) {
      // Only the azimuths the sensor sees (relative to the robot's +x, in (-180, 180] deg): the map behind a
      // 180-deg scanner predicts returns the scan cannot have.
      const double rel_deg = 360.0 * (k <= n_rays / 2 ? k : k - n_rays) / n_rays;
      if (cfg.fov_deg < 360.0 && std::abs(rel_deg) > 0.5 * cfg.fov_deg + 1e-9) continue;
      const double phi = yaw + 2.0 * kPi * k / n_rays;
      const double dx = std::cos(phi), dy = std::sin(phi);
      for (double d = cfg.min_range_m; d <= cfg.max_range_m; d += step) {
        const long ix = px + std::lround(d * dx / res), iy = py + std::lround(d * dy / res);
        if (ix < 0 || iy < 0 || ix >= f.size || iy >= f.size) break;
        const std::size_t i = static_cast<std::size_t>(iy) * f.size + ix;
        if (!f.occ(i)) continue;
        // The mean of the cell's map points (rounded to float, as the map's points are).
        const double hx = static_cast<float>(f.sx[i] / f.cnt[i]) - rx, hy = static_cast<float>(f.sy[i] / f.cnt[i]) - ry;
        sum += query_likelihood(cy * hx + sy * hy, -sy * hx + cy * hy);
        ++hits;
        break;
      }
    }
    return hits ? sum / hits : 0.0;
  };

  const float inv_n = 1.0f / static_cast<float>(pts.size());
  const int radius_cells = static_cast<int>(std::ceil(cfg.search_radius_m / res));
  const int r2 = static_cast<int>(std::floor((cfg.search_radius_m / res) * (cfg.search_radius_m / res) + 1e-9));
  const int top = cfg.levels;
  // The yaws of one heading: prior + j * step, |j| <= window / step; when that spans the circle, one heading of
  // evenly spaced yaws over 360 deg instead (the "both headings" split is then moot).
  int n_side = static_cast<int>(std::floor(cfg.yaw_window_deg / cfg.yaw_step_deg + 1e-9));
  const bool full_circle = (2 * n_side + 1) * cfg.yaw_step_deg >= 360.0 - 1e-9;
  const int n_full = static_cast<int>(std::ceil(360.0 / cfg.yaw_step_deg - 1e-9));
  const int prior_headings = cfg.both_headings && !full_circle ? 2 : 1;
  // The other headings: the circle's yaws other_headings_step_deg apart, outside the prior's windows (and its
  // opposite's), as one more hypothesis whose score is weighted by other_headings_weight.
  const bool others = cfg.other_headings_weight > 0 && !full_circle;
  const int n_other = others ? static_cast<int>(std::ceil(360.0 / cfg.other_headings_step_deg - 1e-9)) : 0;
  const double prior_half = n_side * cfg.yaw_step_deg + 0.5 * cfg.other_headings_step_deg;  // [deg]
  const int headings = prior_headings + (others ? 1 : 0);
  // One seed's search (every seed is independent of the others: the seeds may run on several threads, each with
  // its own field buffers, and give the same answers in the same order).
  auto match_seed = [&](const ScanMatchSeed& seed, Field& f, std::size_t& poses_scored) {
    const Eigen::Vector3d t0 = seed.T_map_robot.translation();
    const double yaw0 = yaw_of(seed.T_map_robot);
    const float penalty =  // [1/cell] the displacement prior
        seed.displacement_prior ? static_cast<float>(cfg.displacement_weight_per_m * res) : 0.0f;
    impl_->build_field(t0.x(), t0.y(), t0.z(), seed.map_before_stamp, f);
    SeedMatch sm;
    sm.map_cells = f.occupied;
    const std::ptrdiff_t centre = static_cast<std::ptrdiff_t>(f.half) * f.size + f.half;
    // The search maximises the scan score less the displacement prior (displacement_weight_per_m per metre from the
    // seed); `obj` is that objective, `scan` the raw scan score of the pose it chose.
    struct Best {
      double obj = -1.0, scan = -1.0, map = 0.0, score = -1.0, yaw = 0.0;
      int tx = 0, ty = 0;
      bool found = false;
    } best_h[3];
    if (f.occupied >= cfg.min_points) {
      for (int h = 0; h < headings; ++h) {
        // Offsets of the rotated points (in cells, as linear indices) for each yaw of this heading.
        std::vector<double> yaws;
        std::vector<std::vector<std::ptrdiff_t>> offsets;
        const bool other = h == prior_headings;
        const int j0 = full_circle || other ? 0 : -n_side, j1 = full_circle ? n_full - 1 : other ? n_other - 1 : n_side;
        for (int j = j0; j <= j1; ++j) {
          double yaw = 0.0;
          if (full_circle) {
            yaw = yaw0 + 2.0 * kPi * j / n_full;
          } else if (other) {
            const double rel = 360.0 * j / n_other;  // [deg] from the prior, in [0, 360)
            const double from_prior = std::min(rel, 360.0 - rel);
            if (from_prior < prior_half || (prior_headings == 2 && std::abs(rel - 180.0) < prior_half)) continue;
            yaw = yaw0 + rel * kPi / 180.0;
          } else {
            yaw = yaw0 + h * kPi + j * cfg.yaw_step_deg * kPi / 180.0;
          }
          const double cs = std::cos(yaw), sn = std::sin(yaw);
          std::vector<std::ptrdiff_t> off;
          off.reserve(pts.size());
          for (const auto& p : pts) {
            const auto dx = static_cast<std::ptrdiff_t>(std::lround((cs * p.x - sn * p.y) / res));
            const auto dy = static_cast<std::ptrdiff_t>(std::lround((sn * p.x + cs * p.y) / res));
            off.push_back(dy * f.size + dx);
          }
          yaws.push_back(yaw);
          offsets.push_back(std::move(off));
        }
        // A node: the translations [tx, tx + w) x [ty, ty + w) of one yaw, w = the node width of its level; its
        // bound = the mean of pyramid[level] under the points, >= the score of each of its translations. Only
        // nodes with a translation inside the disc exist.
        struct Node {
          float bound;
          int level, yaw, tx, ty;
        };
        // [cells^2] the squared distance from the seed of a node's translation nearest it
        auto nearest2 = [](int tx, int ty, int w) {
          const int nx = std::clamp(0, tx, tx + w - 1), ny = std::clamp(0, ty, ty + w - 1);
          return nx * nx + ny * ny;
        };
        auto in_disc = [&](int tx, int ty, int w) {
          return tx <= radius_cells && ty <= radius_cells && nearest2(tx, ty, w) <= r2;
        };
        // The displacement prior's least cost over a node (at its translation nearest the seed): subtracted from
        // the node's bound, the bound still holds for the objective.
        auto prior_cost = [&](int tx, int ty, int w) {
          return penalty > 0.0f ? penalty * std::sqrt(static_cast<float>(nearest2(tx, ty, w))) : 0.0f;
        };
        // The bounds of `count` nodes of one level and yaw in a row, at (tx0 + k * step, ty), k < count: each is the
        // mean of pyramid[level] under the points, summed in point order (the same floats as one node at a time),
        // four nodes at once (four independent sums: the loop is bound by the adds' latency otherwise). The nodes
        // past the disc are computed too (their cells are inside the field's margin) but neither counted nor used.
        auto bounds_row = [&](int level, int yi, int tx0, int ty, int step, int count, float* out) {
          const float* base = f.pyramid[static_cast<std::size_t>(level)].data() + centre +
                              static_cast<std::ptrdiff_t>(ty) * f.size + tx0;
          const std::vector<std::ptrdiff_t>& off = offsets[static_cast<std::size_t>(yi)];
          int k = 0;
          for (; k + 4 <= count; k += 4) {
            const float* b0 = base + static_cast<std::ptrdiff_t>(k) * step;
            const std::ptrdiff_t d1 = step, d2 = 2 * step, d3 = 3 * step;
            float s0 = 0.0f, s1 = 0.0f, s2 = 0.0f, s3 = 0.0f;
            for (const std::ptrdiff_t o : off) {
              const float* q = b0 + o;
              s0 += q[0];
              s1 += q[d1];
              s2 += q[d2];
              s3 += q[d3];
            }
            out[k] = s0 * inv_n;
            out[k + 1] = s1 * inv_n;
            out[k + 2] = s2 * inv_n;
            out[k + 3] = s3 * inv_n;
          }
          for (; k < count; ++k) {
            const float* b0 = base + static_cast<std::ptrdiff_t>(k) * step;
            float s0 = 0.0f;
            for (const std::ptrdiff_t o : off) s0 += b0[o];
            out[k] = s0 * inv_n;
          }
        };
        auto by_bound = [](const Node& a, const Node& b) {
          return std::tie(b.bound, a.yaw, a.ty, a.tx) < std::tie(a.bound, b.yaw, b.ty, b.tx);
        };
        Best& b = best_h[h];
        if (other) {
          // A pose of the other headings wins only if weight x scan x map beats the prior's best, and map <= 1: its
          // scan score must exceed that / weight, so the search starts there (what it finds is the same, it only
          // prunes more; nothing found = the prior wins).
          double need = 0.0;
          for (int k = 0; k < prior_headings; ++k) need = std::max(need, best_h[k].score);
          b.obj = need / cfg.other_headings_weight;
        }
        auto consider = [&](float score, int yi, int tx, int ty) {
          const float obj = score - prior_cost(tx, ty, 1);
          if (obj > b.obj) {
            b.found = true;
            b.obj = obj;
            b.scan = score;
            b.yaw = yaws[static_cast<std::size_t>(yi)];
            b.tx = tx;
            b.ty = ty;
          }
        };
        const int wtop = impl_->node_width(top);
        std::vector<Node> nodes;
        const int row_nodes = 2 * radius_cells / wtop + 1;  // top nodes per row: tx = -radius_cells + k * wtop
        std::vector<float> row_bounds(static_cast<std::size_t>(std::max(row_nodes, 16)));
        for (std::size_t yi = 0; yi < yaws.size(); ++yi)
          for (int ty = -radius_cells; ty <= radius_cells; ty += wtop) {
            bounds_row(top, static_cast<int>(yi), -radius_cells, ty, wtop, row_nodes, row_bounds.data());
            for (int k = 0; k < row_nodes; ++k) {
              const int tx = -radius_cells + k * wtop;
              if (!in_disc(tx, ty, wtop)) continue;
              ++poses_scored;
              nodes.push_back({row_bounds[static_cast<std::size_t>(k)] - prior_cost(tx, ty, wtop), top,
                               static_cast<int>(yi), tx, ty});
            }
          }
        std::sort(nodes.begin(), nodes.end(), by_bound);
        // Best-first depth-first descent: a node whose bound cannot beat the best score found is dropped; a level-1
        // node's poses are scored in row order, a higher node is split into its children (best bound first).
        const int bf = cfg.coarse_cells;
        std::vector<Node> stack, kids;
        for (const Node& root : nodes) {
          if (root.bound <= b.obj) break;
          if (root.level == 0) {
            consider(root.bound + prior_cost(root.tx, root.ty, 1), root.yaw, root.tx, root.ty);
            continue;
          }
          stack.push_back(root);
          while (!stack.empty()) {
            const Node nd = stack.back();
            stack.pop_back();
            if (nd.bound <= b.obj) continue;
            const int w = impl_->node_width(nd.level - 1);
            if (nd.level == 1) {
              for (int bb = 0; bb < bf; ++bb) {
                bounds_row(0, nd.yaw, nd.tx, nd.ty + bb, 1, bf, row_bounds.data());
                for (int aa = 0; aa < bf; ++aa) {
                  const int tx = nd.tx + aa, ty = nd.ty + bb;
                  if (!in_disc(tx, ty, 1)) continue;
                  ++poses_scored;
                  consider(row_bounds[static_cast<std::size_t>(aa)], nd.yaw, tx, ty);
                }
              }
              continue;
            }
            kids.clear();
            for (int bb = 0; bb < bf; ++bb) {
              bounds_row(nd.level - 1, nd.yaw, nd.tx, nd.ty + bb * w, w, bf, row_bounds.data());
              for (int aa = 0; aa < bf; ++aa) {
                const int tx = nd.tx + aa * w, ty = nd.ty + bb * w;
                if (!in_disc(tx, ty, w)) continue;
                ++poses_scored;
                kids.push_back(
                    {row_bounds[static_cast<std::size_t>(aa)] - prior_cost(tx, ty, w), nd.level - 1, nd.yaw, tx, ty});
              }
            }
            std::sort(kids.begin(), kids.end(), by_bound);
            for (auto it = kids.rbegin(); it != kids.rend(); ++it) stack.push_back(*it);  // the best is popped first
          }
        }
        if (!b.found) b.scan = b.obj = -1.0;
        if (b.scan >= 0) {
          b.map = map_score(f, b.tx, b.ty, b.yaw);
          b.score = cfg.use_map_score ? b.scan * b.map : b.scan;
        }
      }
    }
    // The hypotheses' scores, the other headings' weighted; the best wins (ties: the prior, then its opposite).
    double weighted[3] = {0.0, 0.0, 0.0};
    for (int h = 0; h < headings; ++h)
      weighted[h] = std::max(0.0, best_h[h].score) * (h == prior_headings ? cfg.other_headings_weight : 1.0);
    int w = 0;
    for (int h = 1; h < headings; ++h)
      if (weighted[h] > weighted[w]) w = h;
    const Best& b = best_h[w];
    sm.score = weighted[w];
    sm.scan_score = std::max(0.0, b.scan);
    sm.map_score = b.map;
    sm.second_heading_score = prior_headings == 2 ? weighted[w == 1 ? 0 : 1] : 0.0;
    sm.flipped = prior_headings == 2 && w == 1;
    sm.other_heading = others && w == prior_headings;
    Eigen::Isometry3d T = seed.T_map_robot;
    if (b.scan >= 0) {
      T.linear() = Eigen::AngleAxisd(b.yaw - yaw0, Eigen::Vector3d::UnitZ()).toRotationMatrix() * T.linear();
      T.translation() = Eigen::Vector3d(t0.x() + b.tx * res, t0.y() + b.ty * res, t0.z());
    }
    sm.T_map_robot = T;
    return sm;
  };

  r.seeds.resize(seeds.size());
  const std::size_t n_threads = std::max<std::size_t>(1, std::min<std::size_t>(cfg.threads, seeds.size()));
  std::vector<std::size_t> poses(n_threads, 0);
  std::vector<std::exception_ptr> errors(n_threads);
  auto work = [&](std::size_t t) {
    try {
      thread_local Field f;  // reused buffers (see Field), one per thread
      for (std::size_t i = t; i < seeds.size(); i += n_threads) r.seeds[i] = match_seed(seeds[i], f, poses[t]);
    } catch (...) {
      errors[t] = std::current_exception();
    }
  };
  std::vector<std::thread> helpers;
  std::size_t started = 1;
  try {
    for (; started < n_threads; ++started) helpers.emplace_back(work, started);
  } catch (const std::system_error&) {  // no thread to spare: this one searches the seeds of those not started
  }
  work(0);
  for (std::size_t t = started; t < n_threads; ++t) work(t);
  for (auto& h : helpers) h.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  for (const std::size_t n : poses) r.poses_scored += n;
  return r;
}

}  // namespace radiomap::reloc
