// The map's free space seen from above: from the map cloud (ray carving from the trajectory) or the OctoMap.
#include <octomap/OcTree.h>
#include <nanoflann.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#include "radiomap/angles.hpp"
#include "radiomap/error.hpp"
#include "radiomap/io/silence.hpp"
#include "radiomap/radio/radio_map.hpp"

namespace radiomap::radio {
namespace {

// Height of the sensor near a map point: z of the nearest trajectory pose in xy (poses thinned to 0.5 m).
class SensorHeight {
 public:
  explicit SensorHeight(const Trajectory& trajectory) {
    if (trajectory.empty()) throw UsageError("free space: the trajectory is empty");
    for (const auto& p : trajectory) {
      const Eigen::Vector3d t = p.T_map_robot.translation();
      if (!pts_.empty() && (t.head<2>() - pts_.back().head<2>()).norm() < 0.5) continue;
      pts_.push_back(t);
    }
    tree_ = std::make_unique<Tree>(2, *this, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    tree_->buildIndex();
  }
  double at(double x, double y) const {
    const double q[2] = {x, y};
    unsigned int idx = 0;
    double d2 = 0;
    tree_->knnSearch(q, 1, &idx, &d2);
    return pts_[idx].z();
  }
  const std::vector<Eigen::Vector3d>& points() const { return pts_; }

  // nanoflann dataset adaptor
  std::size_t kdtree_get_point_count() const { return pts_.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t dim) const { return pts_[i][static_cast<int>(dim)]; }
  template <class B>
  bool kdtree_get_bbox(B&) const {
    return false;
  }

 private:
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, SensorHeight>, SensorHeight, 2>;
  std::vector<Eigen::Vector3d> pts_;
  std::unique_ptr<Tree> tree_;
};

/// The points' extent in xy: {x0, y0, x1, y1} (+-1e300 inverted when there is none).
template <class Points>
std::array<double, 4> xy_extent(const Points& points) {
  std::array<double, 4> e{1e300, 1e300, -1e300, -1e300};
  for (const auto& p : points) {
    e[0] = std::min(e[0], p.x());
    e[1] = std::min(e[1], p.y());
    e[2] = std::max(e[2], p.x());
    e[3] = std::max(e[3], p.y());
  }
  return e;
}

GridGeometry bounds_geometry(double x0, double y0, double x1, double y1, double res) {
  if (!(res > 0)) throw UsageError("free space: resolution_m must be > 0");
  GridGeometry g;
  g.resolution = res;
  g.origin_x = std::floor(x0 / res) * res;
  g.origin_y = std::floor(y0 / res) * res;
  g.width = std::max(1, static_cast<int>(std::ceil((x1 - g.origin_x) / res)));
  g.height = std::max(1, static_cast<int>(std::ceil((y1 - g.origin_y) / res)));
  if (static_cast<double>(g.width) * g.height > 4.0e8)
    throw UsageError("free space: a " + std::to_string(g.width) + "x" + std::to_string(g.height) +
                     " grid is too large; use a coarser resolution");
  return g;
}

// The map-cloud points in the sensor-height band (relative to the nearest trajectory pose's z), in xy.
std::vector<Eigen::Vector2d> band_points(const std::vector<Eigen::Vector3f>& map_cloud, const SensorHeight& height,
                                         const FreeSpaceConfig& config) {
  std::vector<Eigen::Vector2d> band;
  band.reserve(map_cloud.size());
  for (const auto& p : map_cloud) {
    if (!p.allFinite()) continue;
    const double zr = height.at(p.x(), p.y());
    if (p.z() < zr - config.band_below_m || p.z() > zr + config.band_above_m) continue;
    band.emplace_back(p.x(), p.y());
  }
  return band;
}

// 1 for the cells holding a band point, grown by `dilation` cells (8-neighbourhood per step).
std::vector<std::uint8_t> band_occupancy(const GridGeometry& g, const std::vector<Eigen::Vector2d>& band,
                                         int dilation) {
  std::vector<std::uint8_t> occ(g.size(), 0);
  for (const auto& p : band) {
    const int i = g.col_of(p.x()), j = g.row_of(p.y());
    if (g.contains(i, j)) occ[g.index(i, j)] = 1;
  }
  for (int it = 0; it < dilation; ++it) {
    std::vector<std::uint8_t> grown = occ;
    for (int j = 0; j < g.height; ++j)
      for (int i = 0; i < g.width; ++i) {
        if (!occ[g.index(i, j)]) continue;
        for (int dj = -1; dj <= 1; ++dj)
          for (int di = -1; di <= 1; ++di)
            if (g.contains(i + di, j + dj)) grown[g.index(i + di, j + dj)] = 1;
      }
    occ.swap(grown);
  }
  return occ;
}

}  // namespace

FreeSpaceGrid free_space_from_survey(const std::vector<Eigen::Vector3d>& points, const FreeSpaceConfig& config) {
  if (points.empty()) throw UsageError("free space: a survey without a map needs at least one fingerprint");
  if (!(config.survey_radius_m > 0)) throw UsageError("free space: survey_radius_m must be > 0");
  const double r = config.survey_radius_m, grow = r + config.margin_m;
  const auto [x0, y0, x1, y1] = xy_extent(points);
  FreeSpaceGrid grid;
  grid.geometry = bounds_geometry(x0 - grow, y0 - grow, x1 + grow, y1 + grow, config.resolution_m);
  grid.cells.assign(grid.geometry.size(), CellState::Unknown);
  grid.source = "survey";
  const auto& g = grid.geometry;
  const int reach = static_cast<int>(std::ceil(r / g.resolution)) + 1;
  for (const auto& p : points) {
    const int ci = g.col_of(p.x()), cj = g.row_of(p.y());
    for (int j = std::max(0, cj - reach); j <= std::min(g.height - 1, cj + reach); ++j)
      for (int i = std::max(0, ci - reach); i <= std::min(g.width - 1, ci + reach); ++i) {
        const double dx = g.cell_x(i) - p.x(), dy = g.cell_y(j) - p.y();
        if (dx * dx + dy * dy <= r * r) grid.cells[g.index(i, j)] = CellState::Free;
      }
  }
  return grid;
}

FreeSpaceGrid free_space_from_cloud(const std::vector<Eigen::Vector3f>& map_cloud, const Trajectory& trajectory,
                                    const FreeSpaceConfig& config) {
  const SensorHeight height(trajectory);
  // Extent: the trajectory grown by the carving range, clipped to the in-band cloud (grown by the margin).
  const auto [tx0, ty0, tx1, ty1] = xy_extent(height.points());
  const std::vector<Eigen::Vector2d> band = band_points(map_cloud, height, config);
  const auto [cx0, cy0, cx1, cy1] = xy_extent(band);
  const double grow = config.max_range_m + config.margin_m;
  double x0 = tx0 - grow, y0 = ty0 - grow, x1 = tx1 + grow, y1 = ty1 + grow;
  if (!band.empty()) {
    x0 = std::max(x0, std::min(cx0, tx0) - config.margin_m);
    y0 = std::max(y0, std::min(cy0, ty0) - config.margin_m);
    x1 = std::min(x1, std::max(cx1, tx1) + config.margin_m);
    y1 = std::min(y1, std::max(cy1, ty1) + config.margin_m);
  }
  FreeSpaceGrid grid;
  grid.geometry = bounds_geometry(x0, y0, x1, y1, config.resolution_m);
  grid.cells.assign(grid.geometry.size(), CellState::Unknown);
  grid.source = "map_cloud";
  const auto& g = grid.geometry;

  const std::vector<std::uint8_t> occ = band_occupancy(g, band, config.occupied_dilation);
  for (std::size_t c = 0; c < g.size(); ++c)
    if (occ[c]) grid.cells[c] = CellState::Occupied;

  // Carve free space with rays from poses spaced pose_step_m along the trajectory.
  const double step = 0.5 * g.resolution;
  const int n_rays = std::max(8, config.rays);
  double since = 1e300;
  Eigen::Vector2d last(0, 0);
  for (std::size_t k = 0; k < trajectory.size(); ++k) {
    const Eigen::Vector2d o = trajectory[k].T_map_robot.translation().head<2>();
    if (k > 0) since += (o - last).norm();
    last = o;
    if (since < config.pose_step_m && k + 1 != trajectory.size()) continue;
    since = 0;
    for (int r = 0; r < n_rays; ++r) {
      const double a = 2.0 * kPi * r / n_rays;
      const double dx = std::cos(a), dy = std::sin(a);
      for (double t = 0; t <= config.max_range_m; t += step) {
        const int i = g.col_of(o.x() + t * dx), j = g.row_of(o.y() + t * dy);
        if (!g.contains(i, j)) break;
        CellState& c = grid.cells[g.index(i, j)];
        if (c == CellState::Occupied) break;
        c = CellState::Free;
      }
    }
  }
  return grid;
}

FreeSpaceGrid free_space_from_octomap(const std::string& bt_path, const Trajectory& trajectory,
                                      const FreeSpaceConfig& config) {
  if (!std::filesystem::is_regular_file(bt_path)) throw InputError(bt_path, "OctoMap file not found");
  octomap::OcTree tree(0.1);
  bool read_ok;
  {
    const io::SilenceStdStreams quiet;  // OctoMap's "Reading binary octree type" line
    read_ok = tree.readBinary(bt_path);
  }
  if (!read_ok) throw InputError(bt_path, "not a readable binary OctoMap (.bt)");
  const SensorHeight height(trajectory);
  struct Leaf {
    double x, y, half;
    bool occupied;
  };
  std::vector<Leaf> leaves;
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const double half = 0.5 * it.getSize();
    const double x = it.getX(), y = it.getY(), z = it.getZ();
    const double zr = height.at(x, y);
    if (z + half < zr - config.band_below_m || z - half > zr + config.band_above_m) continue;
    leaves.push_back({x, y, half, tree.isNodeOccupied(*it)});
    x0 = std::min(x0, x - half);
    y0 = std::min(y0, y - half);
    x1 = std::max(x1, x + half);
    y1 = std::max(y1, y + half);
  }
  if (leaves.empty()) throw InputError(bt_path, "no OctoMap leaf in the sensor-height band of the trajectory");
  FreeSpaceGrid grid;
  grid.geometry = bounds_geometry(x0 - config.margin_m, y0 - config.margin_m, x1 + config.margin_m,
                                  y1 + config.margin_m, config.resolution_m);
  grid.cells.assign(grid.geometry.size(), CellState::Unknown);
  grid.source = "octomap";
  const auto& g = grid.geometry;
  for (int pass = 0; pass < 2; ++pass)  // free first, then occupied on top (occupied wins)
    for (const auto& l : leaves) {
      if (l.occupied != (pass == 1)) continue;
      const int i0 = std::max(0, g.col_of(l.x - l.half + 0.5 * g.resolution));
      const int i1 = std::min(g.width - 1, g.col_of(l.x + l.half - 0.5 * g.resolution));
      const int j0 = std::max(0, g.row_of(l.y - l.half + 0.5 * g.resolution));
      const int j1 = std::min(g.height - 1, g.row_of(l.y + l.half - 0.5 * g.resolution));
      // a leaf smaller than a cell still marks the cell containing its centre
      const int ia = std::min(i0, g.col_of(l.x)), ib = std::max(i1, g.col_of(l.x));
      const int ja = std::min(j0, g.row_of(l.y)), jb = std::max(j1, g.row_of(l.y));
      for (int j = std::max(0, ja); j <= std::min(g.height - 1, jb); ++j)
        for (int i = std::max(0, ia); i <= std::min(g.width - 1, ib); ++i)
          grid.cells[g.index(i, j)] = l.occupied ? CellState::Occupied : CellState::Free;
    }
  return grid;
}

std::size_t add_cloud_obstacles(FreeSpaceGrid& grid, const std::vector<Eigen::Vector3f>& map_cloud,
                                const Trajectory& trajectory, const FreeSpaceConfig& config) {
  const SensorHeight height(trajectory);
  const std::vector<std::uint8_t> occ =
      band_occupancy(grid.geometry, band_points(map_cloud, height, config), config.cloud_obstacle_dilation);
  std::size_t changed = 0;
  for (std::size_t c = 0; c < occ.size(); ++c) {
    if (!occ[c]) continue;
    changed += grid.cells[c] == CellState::Free;
    grid.cells[c] = CellState::Occupied;
  }
  grid.cloud_obstacle_cells += changed;
  return changed;
}

std::size_t keep_reachable_free_space(FreeSpaceGrid& grid, const Trajectory& trajectory) {
  if (trajectory.empty()) throw UsageError("free space: the trajectory is empty");
  const GridGeometry& g = grid.geometry;
  std::vector<std::uint8_t> reached(g.size(), 0);
  std::vector<std::size_t> queue;
  const int snap = std::max(1, static_cast<int>(std::ceil(1.0 / g.resolution)));
  auto seed = [&](int i, int j) {
    // the free cell nearest to (i, j) within `snap` cells (ties: lowest row, then column: deterministic)
    long best = -1;
    int best_d2 = std::numeric_limits<int>::max();
    for (int dj = -snap; dj <= snap; ++dj)
      for (int di = -snap; di <= snap; ++di) {
        const int d2 = di * di + dj * dj;
        if (d2 > snap * snap || d2 >= best_d2 || !grid.is_free(i + di, j + dj)) continue;
        best_d2 = d2;
        best = static_cast<long>(g.index(i + di, j + dj));
      }
    if (best >= 0 && !reached[static_cast<std::size_t>(best)]) {
      reached[static_cast<std::size_t>(best)] = 1;
      queue.push_back(static_cast<std::size_t>(best));
    }
  };
  for (const auto& p : trajectory) {
    const Eigen::Vector3d t = p.T_map_robot.translation();
    seed(g.col_of(t.x()), g.row_of(t.y()));
  }
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const int i = static_cast<int>(queue[head] % static_cast<std::size_t>(g.width));
    const int j = static_cast<int>(queue[head] / static_cast<std::size_t>(g.width));
    const int ni[4] = {i + 1, i - 1, i, i}, nj[4] = {j, j, j + 1, j - 1};
    for (int k = 0; k < 4; ++k) {
      if (!grid.is_free(ni[k], nj[k])) continue;
      const std::size_t c = g.index(ni[k], nj[k]);
      if (reached[c]) continue;
      reached[c] = 1;
      queue.push_back(c);
    }
  }
  std::size_t dropped = 0;
  for (std::size_t c = 0; c < g.size(); ++c)
    if (grid.cells[c] == CellState::Free && !reached[c]) {
      grid.cells[c] = CellState::Unknown;
      ++dropped;
    }
  grid.unreachable_cells += dropped;
  return dropped;
}

namespace {

constexpr char kGridMagic[8] = {'R', 'M', 'F', 'S', 'G', 'R', 'I', 'D'};
constexpr std::uint32_t kGridFormat = 1;

template <class T>
void put(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.append(b, sizeof(T));
}

class Reader {
 public:
  Reader(std::string_view bytes, const std::string& what) : bytes_(bytes), what_(what) {}
  template <class T>
  T get(const char* field) {
    if (bytes_.size() - pos_ < sizeof(T)) fail(std::string("truncated at ") + field);
    T v;
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  std::string_view take(std::size_t n, const char* field) {
    if (bytes_.size() - pos_ < n) fail(std::string("truncated at ") + field);
    const std::string_view v = bytes_.substr(pos_, n);
    pos_ += n;
    return v;
  }
  bool done() const { return pos_ == bytes_.size(); }
  [[noreturn]] void fail(const std::string& problem) const {
    throw InputError(what_, "not a free-space grid: " + problem);
  }

 private:
  std::string_view bytes_;
  const std::string& what_;
  std::size_t pos_ = 0;
};

}  // namespace

std::string encode_free_space(const FreeSpaceGrid& grid) {
  const auto& g = grid.geometry;
  if (grid.cells.size() != g.size()) throw UsageError("encode_free_space: cells do not match the geometry");
  std::string out(kGridMagic, sizeof(kGridMagic));
  put(out, kGridFormat);
  put(out, g.origin_x);
  put(out, g.origin_y);
  put(out, g.resolution);
  put<std::int32_t>(out, g.width);
  put<std::int32_t>(out, g.height);
  put<std::uint64_t>(out, grid.cloud_obstacle_cells);
  put<std::uint64_t>(out, grid.unreachable_cells);
  put<std::uint32_t>(out, static_cast<std::uint32_t>(grid.source.size()));
  out += grid.source;
  // runs: (state u8, length u32), row-major
  std::string runs;
  std::uint64_t n_runs = 0;
  for (std::size_t c = 0; c < grid.cells.size();) {
    std::size_t e = c + 1;
    while (e < grid.cells.size() && grid.cells[e] == grid.cells[c] && e - c < 0xffffffffu) ++e;
    put<std::uint8_t>(runs, static_cast<std::uint8_t>(grid.cells[c]));
    put<std::uint32_t>(runs, static_cast<std::uint32_t>(e - c));
    ++n_runs;
    c = e;
  }
  put(out, n_runs);
  out += runs;
  return out;
}

FreeSpaceGrid decode_free_space(std::string_view bytes, const std::string& what) {
  Reader r(bytes, what);
  if (r.take(sizeof(kGridMagic), "magic") != std::string_view(kGridMagic, sizeof(kGridMagic))) r.fail("bad magic");
  if (r.get<std::uint32_t>("format") != kGridFormat) r.fail("unknown format version");
  FreeSpaceGrid grid;
  auto& g = grid.geometry;
  g.origin_x = r.get<double>("origin_x");
  g.origin_y = r.get<double>("origin_y");
  g.resolution = r.get<double>("resolution");
  g.width = r.get<std::int32_t>("width");
  g.height = r.get<std::int32_t>("height");
  if (!std::isfinite(g.origin_x) || !std::isfinite(g.origin_y) || !(g.resolution > 0) || !std::isfinite(g.resolution) ||
      g.width <= 0 || g.height <= 0 || static_cast<double>(g.width) * g.height > 4.0e8)
    r.fail("bad geometry");
  grid.cloud_obstacle_cells = r.get<std::uint64_t>("cloud_obstacle_cells");
  grid.unreachable_cells = r.get<std::uint64_t>("unreachable_cells");
  const auto source_bytes = r.get<std::uint32_t>("source");
  grid.source = std::string(r.take(source_bytes, "source"));
  const auto n_runs = r.get<std::uint64_t>("runs");
  if (n_runs > g.size()) r.fail("more runs than cells");
  grid.cells.reserve(g.size());
  for (std::uint64_t k = 0; k < n_runs; ++k) {
    const auto state = r.get<std::uint8_t>("run state");
    const auto length = r.get<std::uint32_t>("run length");
    if (state > static_cast<std::uint8_t>(CellState::Occupied)) r.fail("bad cell state");
    if (length == 0 || length > g.size() - grid.cells.size()) r.fail("runs do not add up to the grid");
    grid.cells.insert(grid.cells.end(), length, static_cast<CellState>(state));
  }
  if (grid.cells.size() != g.size()) r.fail("runs do not add up to the grid");
  if (!r.done()) r.fail("bytes after the grid");
  return grid;
}

}  // namespace radiomap::radio
