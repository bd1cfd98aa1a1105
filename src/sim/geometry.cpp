// Site geometry: walls from the union of free-space pieces, the wall grid and the LiDAR ray caster.
#include "radiomap/sim/geometry.hpp"
#include "radiomap/angles.hpp"

#include <algorithm>
#include <cmath>

#include "radiomap/error.hpp"
#include "radiomap/sim/random.hpp"

namespace radiomap::sim {
namespace {

using V2 = Eigen::Vector2d;

double cross(const V2& a, const V2& b) { return a.x() * b.y() - a.y() * b.x(); }

/// A convex free-space polygon (CCW) of one corridor segment or room.
struct Piece {
  std::vector<V2> v;  // CCW vertices
  int space = -1;
  int segment = -1;                                      // corridor segment index, -1 for a room
  V2 p0 = V2::Zero(), u = V2::UnitX(), n = V2::UnitY();  // corridor segment: start, unit direction, left normal
  double half_width = 0;
};

bool inside_convex(const std::vector<V2>& ccw, const V2& p) {
  const std::size_t m = ccw.size();
  for (std::size_t i = 0; i < m; ++i)
    if (cross(ccw[(i + 1) % m] - ccw[i], p - ccw[i]) < 0) return false;
  return true;
}

bool strictly_inside(const Piece& pc, const V2& p) {
  const std::size_t m = pc.v.size();
  for (std::size_t i = 0; i < m; ++i)
    if (cross(pc.v[(i + 1) % m] - pc.v[i], p - pc.v[i]) <= 1e-9) return false;
  return true;
}

std::vector<Piece> make_pieces(const Site& site) {
  std::vector<Piece> out;
  for (std::size_t si = 0; si < site.spaces.size(); ++si) {
    const Space& s = site.spaces[si];
    if (s.is_room) {
      Piece p;
      p.space = static_cast<int>(si);
      p.v = {s.min, V2(s.max.x(), s.min.y()), s.max, V2(s.min.x(), s.max.y())};
      out.push_back(p);
      continue;
    }
    for (std::size_t k = 0; k + 1 < s.path.size(); ++k) {
      Piece p;
      p.space = static_cast<int>(si);
      p.segment = static_cast<int>(k);
      p.p0 = s.path[k];
      p.u = (s.path[k + 1] - s.path[k]).normalized();
      p.n = V2(-p.u.y(), p.u.x());
      p.half_width = s.width_m / 2;
      const V2 a = s.path[k] - p.u * p.half_width, b = s.path[k + 1] + p.u * p.half_width;
      // CCW: right side along +u, end cap, left side back, start cap.
      p.v = {a - p.n * p.half_width, b - p.n * p.half_width, b + p.n * p.half_width, a + p.n * p.half_width};
      out.push_back(p);
    }
  }
  return out;
}

/// A boundary interval of one polygon edge: edge e of piece i between parameters t0 < t1.
struct BoundaryPiece {
  int piece, edge;
  double t0, t1;
};

// The boundary of the union of convex pieces: each edge is cut where other pieces' edges cross or touch it; a
// sub-interval is a wall when the point just outside its middle is in no piece; coincident sub-intervals with
// the same outward side are kept once (by the lower piece index).
std::vector<BoundaryPiece> union_boundary(const std::vector<Piece>& pieces) {
  std::vector<BoundaryPiece> out;
  const double eps_out = 1e-4;
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    const Piece& pi = pieces[i];
    const std::size_t m = pi.v.size();
    for (std::size_t e = 0; e < m; ++e) {
      const V2 p = pi.v[e], q = pi.v[(e + 1) % m];
      const V2 d = q - p;
      const double len = d.norm();
      const V2 dir = d / len;
      const V2 outward(dir.y(), -dir.x());
      std::vector<double> ts = {0.0, 1.0};
      for (std::size_t j = 0; j < pieces.size(); ++j) {
        if (j == i) continue;
        const Piece& pj = pieces[j];
        const std::size_t mj = pj.v.size();
        for (std::size_t f = 0; f < mj; ++f) {
          const V2 a = pj.v[f], b = pj.v[(f + 1) % mj];
          // Vertices of the other piece that lie on this edge.
          const double dist_a = std::abs(cross(dir, a - p));
          if (dist_a < 1e-7) {
            const double t = (a - p).dot(d) / (len * len);
            if (t > 0 && t < 1) ts.push_back(t);
          }
          const V2 eb = b - a;
          const double den = cross(d, eb);
          if (std::abs(den) < 1e-12) continue;
          const double t = cross(a - p, eb) / den;
          const double w = cross(a - p, d) / den;
          if (t > 0 && t < 1 && w >= -1e-12 && w <= 1 + 1e-12) ts.push_back(t);
        }
      }
      std::sort(ts.begin(), ts.end());
      for (std::size_t k = 0; k + 1 < ts.size(); ++k) {
        const double t0 = ts[k], t1 = ts[k + 1];
        if ((t1 - t0) * len < 1e-6) continue;
        const V2 mid = p + d * (0.5 * (t0 + t1));
        const V2 probe = mid + outward * eps_out;
        bool covered = false;
        for (std::size_t j = 0; j < pieces.size() && !covered; ++j)
          if (j != i && strictly_inside(pieces[j], probe)) covered = true;
        if (covered) continue;
        // Coincident with an edge of a lower-index piece facing the same way: that piece keeps it.
        bool duplicate = false;
        for (std::size_t j = 0; j < i && !duplicate; ++j) {
          const Piece& pj = pieces[j];
          const std::size_t mj = pj.v.size();
          for (std::size_t f = 0; f < mj; ++f) {
            const V2 a = pj.v[f], b = pj.v[(f + 1) % mj];
            const V2 eb = b - a;
            const double lb = eb.norm();
            if (eb.dot(dir) / lb < 1 - 1e-9) continue;  // not parallel with the same orientation
            if (std::abs(cross(eb / lb, mid - a)) > 1e-7) continue;
            const double s = (mid - a).dot(eb) / (lb * lb);
            if (s > 0 && s < 1) {
              duplicate = true;
              break;
            }
          }
        }
        if (!duplicate) out.push_back({static_cast<int>(i), static_cast<int>(e), t0, t1});
      }
    }
  }
  return out;
}

/// Smooth deterministic value noise in [0, 1] along a wall: knots every `wavelength`, cosine interpolation.
double value_noise(std::uint64_t key, double s, double wavelength) {
  const double x = s / wavelength;
  const double k = std::floor(x);
  const double f = x - k;
  auto knot = [key](double kk) {
    return static_cast<double>(mix64(key ^ static_cast<std::uint64_t>(static_cast<long long>(kk) + (1LL << 40))) >>
                               11) *
           0x1.0p-53;
  };
  const double w = 0.5 - 0.5 * std::cos(kPi * f);
  return knot(k) * (1 - w) + knot(k + 1) * w;
}

void add_plain_wall(std::vector<Wall>& walls, const V2& a, const V2& b, const V2& outward, int material, int space,
                    const Roughness& rough, std::uint64_t key, double s_offset) {
  const double len = (b - a).norm();
  if (len < 1e-6) return;
  if (rough.amplitude_m <= 0) {
    walls.push_back({a, b, material, space});
    return;
  }
  const int n = std::max(1, static_cast<int>(std::ceil(len / rough.step_m)));
  const double taper = std::min(1.5, len / 2);
  auto point = [&](int q) {
    const double s = len * q / n;
    const double ramp = std::min(1.0, std::min(s, len - s) / taper);
    const double disp = rough.amplitude_m * value_noise(key, s_offset + s, rough.wavelength_m) * ramp;
    return V2(a + (b - a) * (s / len) + outward * disp);
  };
  V2 prev = point(0);
  for (int q = 1; q <= n; ++q) {
    const V2 cur = point(q);
    walls.push_back({prev, cur, material, space});
    prev = cur;
  }
}

}  // namespace

SiteGeometry build_geometry(const Site& site, const std::string& run) {
  SiteGeometry g;
  g.materials = site.materials;
  g.floor_z_m = site.floor_z_m;
  g.ceiling_z_m = site.ceiling_z_m;
  const std::vector<Piece> pieces = make_pieces(site);
  for (const BoundaryPiece& bp : union_boundary(pieces)) {
    const Piece& pc = pieces[static_cast<std::size_t>(bp.piece)];
    const Space& space = site.spaces[static_cast<std::size_t>(pc.space)];
    const std::size_t m = pc.v.size();
    const V2 p = pc.v[static_cast<std::size_t>(bp.edge)], q = pc.v[(static_cast<std::size_t>(bp.edge) + 1) % m];
    const V2 d = q - p;
    const V2 dir = d.normalized();
    const V2 outward(dir.y(), -dir.x());
    const V2 a = p + d * bp.t0, b = p + d * bp.t1;
    const std::uint64_t key = mix64((static_cast<std::uint64_t>(bp.piece) << 8) ^ static_cast<std::uint64_t>(bp.edge));
    const double s_offset = bp.t0 * d.norm();
    // Corridor side walls (edges 0 = right, 2 = left) carry the features.
    const bool side = pc.segment >= 0 && (bp.edge == 0 || bp.edge == 2);
    if (!side || space.features.empty()) {
      // A room's edges are south, east, north, west in this order (make_pieces), each maybe its own material.
      const int own = pc.segment < 0 ? space.side_material[bp.edge] : -1;
      add_plain_wall(g.walls, a, b, outward, own >= 0 ? own : space.wall_material, pc.space, space.roughness, key,
                     s_offset);
      continue;
    }
    const bool left = bp.edge == 2;
    const V2 side_offset = (left ? pc.n : V2(-pc.n)) * pc.half_width;
    auto at = [&](double s) { return V2(pc.p0 + pc.u * s + side_offset); };
    double s_lo = (a - pc.p0).dot(pc.u), s_hi = (b - pc.p0).dot(pc.u);
    if (s_lo > s_hi) std::swap(s_lo, s_hi);
    // Feature intervals that fit in this piece with a margin, in increasing s; overlapping ones are skipped.
    struct Slot {
      double s0, s1;
      const WallFeature* f;
    };
    std::vector<Slot> slots;
    const double margin = 0.3;
    for (const WallFeature& f : space.features) {
      if (left ? !f.left : !f.right) continue;
      const double k0 = std::ceil((s_lo + margin - f.offset_m) / f.every_m);
      for (double k = std::max(0.0, k0);; k += 1) {
        const double s0 = f.offset_m + k * f.every_m;
        if (s0 + f.width_m > s_hi - margin) break;
        if (s0 >= s_lo + margin) slots.push_back({s0, s0 + f.width_m, &f});
      }
    }
    std::sort(slots.begin(), slots.end(), [](const Slot& x, const Slot& y) { return x.s0 < y.s0; });
    double cursor = s_lo;
    for (const Slot& sl : slots) {
      if (sl.s0 < cursor + 0.05) continue;  // overlaps the previous feature
      add_plain_wall(g.walls, at(cursor), at(sl.s0), outward, space.wall_material, pc.space, space.roughness, key,
                     cursor);
      const V2 w0 = at(sl.s0), w1 = at(sl.s1);
      const V2 off = outward * sl.f->depth_m;
      if (std::abs(sl.f->depth_m) < 1e-9) {
        g.walls.push_back({w0, w1, sl.f->material, pc.space});
      } else {
        g.walls.push_back({w0, w0 + off, space.wall_material, pc.space});
        g.walls.push_back({w0 + off, w1 + off, sl.f->material, pc.space});
        g.walls.push_back({w1 + off, w1, space.wall_material, pc.space});
      }
      cursor = sl.s1;
    }
    add_plain_wall(g.walls, at(cursor), at(s_hi), outward, space.wall_material, pc.space, space.roughness, key, cursor);
  }
  for (const WallSpec& w : site.walls) g.walls.push_back({w.from, w.to, w.material, -1});
  for (const Obstacle& o : site.obstacles) {
    if (!(o.runs.empty() || (!run.empty() && o.present_in(run)))) continue;
    int index = -1;
    if (!o.full_height) {
      index = static_cast<int>(g.obstacles.size());
      g.obstacles.push_back({o.footprint, o.top_z_m, o.material});
    }
    const std::size_t n = o.footprint.size();
    for (std::size_t k = 0; k < n; ++k)
      g.walls.push_back({o.footprint[k], o.footprint[(k + 1) % n], o.material, -1, index});
  }
  return g;
}

// ---------------------------------------------------------------------------------------------------------------
// WallGrid

WallGrid::WallGrid(const std::vector<Wall>& walls, double cell_m) : cell_(cell_m) {
  if (!(cell_m > 0)) throw UsageError("WallGrid: cell size must be > 0");
  Eigen::AlignedBox2d box;
  for (const Wall& w : walls) {
    box.extend(w.a);
    box.extend(w.b);
  }
  if (walls.empty()) box = Eigen::AlignedBox2d(V2(0, 0), V2(1, 1));
  origin_ = box.min() - V2(cell_, cell_);
  nx_ = static_cast<int>(std::ceil((box.max().x() - origin_.x()) / cell_)) + 1;
  ny_ = static_cast<int>(std::ceil((box.max().y() - origin_.y()) / cell_)) + 1;
  const std::size_t ncell = static_cast<std::size_t>(nx_) * ny_;
  std::vector<std::uint32_t> count(ncell + 1, 0);
  auto cells_of = [&](const Wall& w, auto&& fn) {
    const int x0 = static_cast<int>(std::floor((std::min(w.a.x(), w.b.x()) - origin_.x()) / cell_));
    const int x1 = static_cast<int>(std::floor((std::max(w.a.x(), w.b.x()) - origin_.x()) / cell_));
    const int y0 = static_cast<int>(std::floor((std::min(w.a.y(), w.b.y()) - origin_.y()) / cell_));
    const int y1 = static_cast<int>(std::floor((std::max(w.a.y(), w.b.y()) - origin_.y()) / cell_));
    const V2 e = w.b - w.a;
    const double len = e.norm();
    for (int iy = y0; iy <= y1; ++iy)
      for (int ix = x0; ix <= x1; ++ix) {
        // Skip cells of the bounding box that the (diagonal) segment does not come near.
        const V2 c = origin_ + V2((ix + 0.5) * cell_, (iy + 0.5) * cell_);
        if (len > 0 && std::abs(cross(e, c - w.a)) / len > cell_ * 0.7072) continue;
        fn(static_cast<std::size_t>(iy) * nx_ + ix);
      }
  };
  for (const Wall& w : walls) cells_of(w, [&](std::size_t c) { ++count[c + 1]; });
  for (std::size_t c = 0; c < ncell; ++c) count[c + 1] += count[c];
  cell_start_ = count;
  cell_walls_.resize(count[ncell]);
  std::vector<std::uint32_t> fill(count.begin(), count.end() - 1);
  for (std::size_t i = 0; i < walls.size(); ++i)
    cells_of(walls[i], [&](std::size_t c) { cell_walls_[fill[c]++] = static_cast<std::uint32_t>(i); });
}

std::vector<int> WallGrid::walls_crossed(const std::vector<Wall>& walls, const V2& p, const V2& q) const {
  std::vector<int> out;
  const V2 d = q - p;
  // Cells along the segment: conservative walk over the cells of sample points every half cell, plus neighbours.
  const double len = d.norm();
  const int n = std::max(1, static_cast<int>(std::ceil(len / (0.5 * cell_))));
  std::vector<std::size_t> cells;
  for (int k = 0; k <= n; ++k) {
    const V2 s = p + d * (static_cast<double>(k) / n);
    const int ix = static_cast<int>(std::floor((s.x() - origin_.x()) / cell_));
    const int iy = static_cast<int>(std::floor((s.y() - origin_.y()) / cell_));
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int cx = ix + dx, cy = iy + dy;
        if (cx < 0 || cy < 0 || cx >= nx_ || cy >= ny_) continue;
        cells.push_back(static_cast<std::size_t>(cy) * nx_ + cx);
      }
  }
  std::sort(cells.begin(), cells.end());
  cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
  std::vector<int> candidates;
  for (std::size_t c : cells)
    for (std::uint32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k)
      candidates.push_back(static_cast<int>(cell_walls_[k]));
  std::sort(candidates.begin(), candidates.end());
  candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
  for (int i : candidates) {
    const Wall& w = walls[static_cast<std::size_t>(i)];
    const V2 e = w.b - w.a;
    const double den = cross(d, e);
    if (std::abs(den) < 1e-12) continue;
    const double t = cross(w.a - p, e) / den;
    const double u = cross(w.a - p, d) / den;
    if (t >= 0 && t <= 1 && u >= 0 && u <= 1) out.push_back(i);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------------------------
// RayCaster

RayCaster::RayCaster(SiteGeometry geometry, Config config)
    : geometry_(std::move(geometry)), grid_(geometry_.walls, config.cell_m) {
  walls_.reserve(geometry_.walls.size());
  for (const Wall& w : geometry_.walls)
    walls_.push_back({w.a.x(), w.a.y(), w.b.x() - w.a.x(), w.b.y() - w.a.y(), w.material, w.obstacle});
}

std::optional<RayHit> RayCaster::cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_range,
                                      double t_min, int ignore_wall) const {
  // End of the ray: the floor or ceiling plane, or the maximum range.
  double t_end = max_range;
  int plane = 0;
  if (d.z() < -1e-12) {
    const double t = (geometry_.floor_z_m - o.z()) / d.z();
    if (t < t_end) {
      t_end = t;
      plane = RayHit::kFloor;
    }
  } else if (d.z() > 1e-12) {
    const double t = (geometry_.ceiling_z_m - o.z()) / d.z();
    if (t < t_end) {
      t_end = t;
      plane = RayHit::kCeiling;
    }
  }
  double best = t_end;
  int best_wall = -1;
  bool best_top = false;  // the hit is the flat top of the low obstacle whose side best_wall is
  const double hx = d.x(), hy = d.y();
  const double cell = grid_.cell_m();
  const Eigen::Vector2d g0 = grid_.origin();
  const int nx = grid_.nx(), ny = grid_.ny();
  // Clip the ray (in plan) to the grid box.
  double t0 = std::max(0.0, t_min), t1 = t_end;
  const double bx0 = g0.x(), bx1 = g0.x() + nx * cell, by0 = g0.y(), by1 = g0.y() + ny * cell;
  auto slab = [&](double oc, double dc, double lo, double hi) {
    if (std::abs(dc) < 1e-15) {
      if (oc < lo || oc > hi) t1 = -1;
      return;
    }
    double ta = (lo - oc) / dc, tb = (hi - oc) / dc;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  };
  slab(o.x(), hx, bx0, bx1);
  slab(o.y(), hy, by0, by1);
  if (t0 <= t1) {
    const double px = o.x() + hx * t0, py = o.y() + hy * t0;
    int ix = std::clamp(static_cast<int>(std::floor((px - bx0) / cell)), 0, nx - 1);
    int iy = std::clamp(static_cast<int>(std::floor((py - by0) / cell)), 0, ny - 1);
    const int sx = hx > 0 ? 1 : -1, sy = hy > 0 ? 1 : -1;
    const double inf = std::numeric_limits<double>::infinity();
    const double ddx = std::abs(hx) > 1e-15 ? cell / std::abs(hx) : inf;
    const double ddy = std::abs(hy) > 1e-15 ? cell / std::abs(hy) : inf;
    double tmx = std::abs(hx) > 1e-15 ? (bx0 + (ix + (sx > 0 ? 1 : 0)) * cell - o.x()) / hx : inf;
    double tmy = std::abs(hy) > 1e-15 ? (by0 + (iy + (sy > 0 ? 1 : 0)) * cell - o.y()) / hy : inf;
    const auto& cw = grid_.cell_walls();
    for (;;) {
      const auto [b, e] = grid_.cell_range(ix, iy);
      for (std::uint32_t k = b; k < e; ++k) {
        const std::uint32_t wi = cw[k];
        if (static_cast<int>(wi) == ignore_wall) continue;
        const WallData& w = walls_[wi];
        const double den = hx * w.ey - hy * w.ex;
        if (std::abs(den) < 1e-15) continue;
        const double qx = w.ax - o.x(), qy = w.ay - o.y();
        const double t = (qx * w.ey - qy * w.ex) / den;
        if (t <= t_min || t >= best) continue;
        const double u = (qx * hy - qy * hx) / den;
        if (u < 0 || u > 1) continue;
        if (w.obstacle >= 0) {
          const ObstacleTop& ob = geometry_.obstacles[static_cast<std::size_t>(w.obstacle)];
          if (o.z() + d.z() * t > ob.top_z_m) {
            // The ray passes over this side; coming down, it lands on the top if it is inside the footprint there.
            if (d.z() < 0) {
              const double tt = (ob.top_z_m - o.z()) / d.z();
              if (tt > t_min && tt < best &&
                  inside_convex(ob.footprint, Eigen::Vector2d(o.x() + hx * tt, o.y() + hy * tt))) {
                best = tt;
                best_wall = static_cast<int>(wi);
                best_top = true;
              }
            }
            continue;
          }
        }
        best = t;
        best_wall = static_cast<int>(wi);
        best_top = false;
      }
      const double t_exit = std::min(tmx, tmy);
      if (best <= t_exit || t_exit >= t1) break;
      if (tmx < tmy) {
        ix += sx;
        tmx += ddx;
        if (ix < 0 || ix >= nx) break;
      } else {
        iy += sy;
        tmy += ddy;
        if (iy < 0 || iy >= ny) break;
      }
    }
  }
  RayHit hit;
  if (best_wall >= 0) {
    const WallData& w = walls_[static_cast<std::size_t>(best_wall)];
    const double el = std::hypot(w.ex, w.ey);
    // Normal of a vertical wall is (ey, -ex, 0) / |e|; of an obstacle's top, z.
    hit.cos_incidence = best_top ? std::abs(d.z()) : std::abs(hx * w.ey - hy * w.ex) / el;
    hit.top = best_top;
    hit.range_m = best;
    hit.wall = best_wall;
    hit.material = w.material;
    return hit;
  }
  if (plane == 0) return std::nullopt;
  hit.range_m = t_end;
  hit.wall = plane;
  hit.material = -1;
  hit.cos_incidence = std::abs(d.z());
  return hit;
}

LidarScan RayCaster::sweep(const Eigen::Isometry3d& T_map_sensor, const LidarModel& model,
                           const LidarNoiseConfig& noise, std::uint64_t seed, double stamp) const {
  LidarScan scan;
  scan.stamp = stamp;
  Rng rng(seed);
  const double deg = kPi / 180.0;
  std::vector<double> ce(static_cast<std::size_t>(model.rings)), se(ce.size());
  for (int r = 0; r < model.rings; ++r) {
    const double el = model.ring_elevation_deg(r) * deg;
    ce[static_cast<std::size_t>(r)] = std::cos(el);
    se[static_cast<std::size_t>(r)] = std::sin(el);
  }
  const Eigen::Matrix3d R = T_map_sensor.linear();
  const Eigen::Vector3d origin = T_map_sensor.translation();
  const double cos_grazing = std::cos(noise.grazing_limit_deg * deg);
  const std::size_t expect = static_cast<std::size_t>(model.azimuth_bins) * model.rings;
  scan.points.reserve(expect);
  scan.intensity.reserve(expect);
  scan.ring.reserve(expect);
  for (int c = 0; c < model.azimuth_bins; ++c) {
    double az_deg = 360.0 * c / model.azimuth_bins;
    if (az_deg >= 180.0) az_deg -= 360.0;
    if (model.azimuth_fov_deg < 360.0 && std::abs(az_deg) > model.azimuth_fov_deg / 2 + 1e-9) continue;
    const double ca = std::cos(az_deg * deg), sa = std::sin(az_deg * deg);
    for (int r = 0; r < model.rings; ++r) {
      const std::size_t ri = static_cast<std::size_t>(r);
      const Eigen::Vector3d d_sensor(ce[ri] * ca, ce[ri] * sa, se[ri]);
      const Eigen::Vector3d d_map = R * d_sensor;
      double t_min = 0.0;
      int ignore = -1;
      std::optional<RayHit> hit;
      // Follow the beam through glass panes that it passes.
      for (int pass = 0; pass < 8; ++pass) {
        hit = cast(origin, d_map, model.max_range_m, t_min, ignore);
        if (!hit || hit->material < 0) break;
        const Material& m = geometry_.materials[static_cast<std::size_t>(hit->material)];
        if (!m.glass) break;
        const double u = rng.uniform();
        if (u < m.glass_return_p) break;                 // returns from the pane
        if (u < m.glass_return_p + m.glass_dropout_p) {  // lost
          hit.reset();
          break;
        }
        t_min = hit->range_m + 1e-6;  // passes through
        ignore = hit->wall;
        hit.reset();
      }
      if (!hit) continue;
      if (rng.uniform() < noise.dropout_p) continue;
      if (hit->cos_incidence < cos_grazing) continue;
      const double range = hit->range_m + noise.range_sigma_m * rng.normal();
      if (range < model.min_range_m || range > model.max_range_m) continue;
      double refl = hit->wall == RayHit::kFloor ? noise.floor_reflectivity
                    : hit->wall == RayHit::kCeiling
                        ? noise.ceiling_reflectivity
                        : geometry_.materials[static_cast<std::size_t>(hit->material)].reflectivity;
      scan.points.push_back((d_sensor * range).cast<float>());
      scan.intensity.push_back(static_cast<float>(std::round(255.0 * refl * hit->cos_incidence)));
      scan.ring.push_back(static_cast<std::uint16_t>(r));
    }
  }
  return scan;
}

}  // namespace radiomap::sim
