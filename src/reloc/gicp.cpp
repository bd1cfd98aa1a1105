// Method.md (D): radiomap's GICP (Segal et al. 2009) on Eigen + nanoflann: a target built once per map, the
// query's covariances per scan, Levenberg-Marquardt on SE(3). The contract is in registration.hpp.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <nanoflann.hpp>
#include <string>

#include "radiomap/angles.hpp"
#include "radiomap/error.hpp"
#include "radiomap/interpolate.hpp"
#include "radiomap/reloc/registration.hpp"
#include "radiomap/voxel.hpp"

namespace radiomap::reloc {
namespace {

/// A point and the upper triangle of its regularised covariance (xx, xy, xz, yy, yz, zz), in one cache line half.
struct Gaussian {
  Eigen::Vector3f p;
  float c[6];
};

struct CloudAdaptor {
  const std::vector<Eigen::Vector3f>* pts = nullptr;
  std::size_t kdtree_get_point_count() const { return pts->size(); }
  float kdtree_get_pt(std::size_t i, std::size_t d) const { return (*pts)[i][static_cast<Eigen::Index>(d)]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const {
    return false;
  }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, CloudAdaptor>, CloudAdaptor, 3,
                                                 std::uint32_t>;

/// nanoflann result set: the one nearest point within a radius (the radius prunes the descent from the start).
class NearestWithin {
 public:
  explicit NearestWithin(float radius2) : worst_(radius2) {}
  void init() {}
  std::size_t size() const { return found_ ? 1 : 0; }
  bool full() const { return true; }
  bool addPoint(float dist, std::uint32_t index) {
    if (dist < worst_) {
      worst_ = dist;
      index_ = index;
      found_ = true;
    }
    return true;
  }
  float worstDist() const { return worst_; }
  bool found() const { return found_; }
  std::uint32_t index() const { return index_; }

 private:
  float worst_;
  std::uint32_t index_ = 0;
  bool found_ = false;
};

/// A k-d tree over a point vector it does not own.
struct KdCloud {
  std::vector<Eigen::Vector3f> pts;
  CloudAdaptor adaptor;
  std::unique_ptr<Tree> tree;
  explicit KdCloud(std::vector<Eigen::Vector3f> p) : pts(std::move(p)) {
    adaptor.pts = &pts;
    tree = std::make_unique<Tree>(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(12));
    tree->buildIndex();
  }
};

/// Per point: the covariance of its k nearest neighbours (itself included) in `cloud`, with its eigenvalues
/// replaced by (1e-3, 1, 1): a plane through the neighbourhood (Segal et al.'s regularisation). Fewer than 3
/// neighbours (a lone point): an isotropic covariance.
/// When `graph` is given, it receives each point's neighbour list (the k-NN graph of the correspondence search).
struct NeighbourGraph {
  std::size_t k = 0;
  std::vector<std::uint32_t> index;  ///< k per point (the point itself first); padded with the point itself
  std::vector<float> reach2;         ///< per point: squared distance of its k-th neighbour (inf with < k points)
};

std::vector<Gaussian> surface_gaussians(const KdCloud& cloud, int k, NeighbourGraph* graph = nullptr) {
  const std::size_t n = cloud.pts.size();
  const std::size_t kk = std::min<std::size_t>(static_cast<std::size_t>(k), n);
  std::vector<Gaussian> out(n);
  if (graph) {
    graph->k = kk;
    graph->index.assign(n * kk, 0);
    graph->reach2.assign(n, std::numeric_limits<float>::infinity());
  }
  std::vector<std::uint32_t> idx(kk);
  std::vector<float> d2(kk);
  for (std::size_t i = 0; i < n; ++i) {
    nanoflann::KNNResultSet<float, std::uint32_t> rs(kk);
    rs.init(idx.data(), d2.data());
    cloud.tree->findNeighbors(rs, cloud.pts[i].data(), nanoflann::SearchParams());
    const std::size_t m = rs.size();
    if (graph) {
      for (std::size_t j = 0; j < kk; ++j) graph->index[i * kk + j] = j < m ? idx[j] : static_cast<std::uint32_t>(i);
      if (m == kk && n > kk) graph->reach2[i] = d2[m - 1];
    }
    Eigen::Matrix3d C = Eigen::Matrix3d::Identity();
    if (m >= 3) {
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
      for (std::size_t j = 0; j < m; ++j) {
        const Eigen::Vector3d q = cloud.pts[idx[j]].cast<double>();
        mean += q;
        S.noalias() += q * q.transpose();
      }
      mean /= static_cast<double>(m);
      S = S / static_cast<double>(m) - mean * mean.transpose();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
      es.computeDirect(S);
      const Eigen::Matrix3d V = es.eigenvectors();  // eigenvalues ascending: column 0 is the normal
      C = V * Eigen::Vector3d(1e-3, 1.0, 1.0).asDiagonal() * V.transpose();
    }
    Gaussian& g = out[i];
    g.p = cloud.pts[i];
    g.c[0] = static_cast<float>(C(0, 0));
    g.c[1] = static_cast<float>(C(0, 1));
    g.c[2] = static_cast<float>(C(0, 2));
    g.c[3] = static_cast<float>(C(1, 1));
    g.c[4] = static_cast<float>(C(1, 2));
    g.c[5] = static_cast<float>(C(2, 2));
  }
  return out;
}

Eigen::Matrix3d cov_of(const Gaussian& g) {
  Eigen::Matrix3d C;
  C << g.c[0], g.c[1], g.c[2], g.c[1], g.c[3], g.c[4], g.c[2], g.c[4], g.c[5];
  return C;
}

/// Voxel-grid downsampling by an open-addressing hash (centroid per voxel, voxels in the order of their first
/// point): the per-query path, cheaper than a sort. Same input order -> same output.
inline std::int64_t floor_to_int(double v) {
  const auto i = static_cast<std::int64_t>(v);
  return i - (v < static_cast<double>(i));
}

std::vector<Eigen::Vector3f> downsample_scan(const std::vector<Eigen::Vector3f>& points, double leaf_m,
                                             double max_range_m) {
  const double inv = 1.0 / leaf_m;
  const float r2 =
      max_range_m > 0 ? static_cast<float>(max_range_m * max_range_m) : std::numeric_limits<float>::infinity();
  // Open addressing, at most half full (grown when needed): sized for a few points per voxel, so that the table
  // stays small (allocating and touching a table per point costs more than the hashing).
  std::size_t cap = 1024;
  while (cap < points.size() / 2) cap <<= 1;
  const std::uint64_t kEmpty = ~std::uint64_t{0};
  std::vector<std::uint64_t> keys(cap, kEmpty);
  std::vector<std::uint32_t> slot(cap);
  auto probe = [&](std::uint64_t key) {
    std::size_t h = static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> 20) & (cap - 1);
    while (keys[h] != kEmpty && keys[h] != key) h = (h + 1) & (cap - 1);
    return h;
  };
  std::vector<Eigen::Vector4d> acc;  // sum x, y, z, count
  acc.reserve(points.size() / 4 + 16);
  std::uint64_t last_key = kEmpty;  // consecutive returns of a ring often share a voxel
  std::uint32_t last_slot = 0;
  for (const auto& p : points) {
    if (!p.allFinite() || p.squaredNorm() > r2) continue;
    const std::int64_t ix = floor_to_int(p.x() * inv), iy = floor_to_int(p.y() * inv), iz = floor_to_int(p.z() * inv);
    if (!VoxelKey::in_range(ix) || !VoxelKey::in_range(iy) || !VoxelKey::in_range(iz))
      throw UsageError("registration: a scan point is outside the voxel key range at leaf " + std::to_string(leaf_m) +
                       " m");
    const auto key = static_cast<std::uint64_t>(VoxelKey::pack(ix, iy, iz));
    if (key != last_key) {
      std::size_t h = probe(key);
      if (keys[h] == kEmpty) {
        if (2 * (acc.size() + 1) > cap) {  // grow and re-insert
          std::vector<std::uint64_t> old_keys(std::move(keys));
          std::vector<std::uint32_t> old_slot(std::move(slot));
          cap *= 2;
          keys.assign(cap, kEmpty);
          slot.assign(cap, 0);
          for (std::size_t k = 0; k < old_keys.size(); ++k)
            if (old_keys[k] != kEmpty) {
              const std::size_t g = probe(old_keys[k]);
              keys[g] = old_keys[k];
              slot[g] = old_slot[k];
            }
          h = probe(key);
        }
        keys[h] = key;
        slot[h] = static_cast<std::uint32_t>(acc.size());
        acc.emplace_back(0, 0, 0, 0);
      }
      last_key = key;
      last_slot = slot[h];
    }
    acc[last_slot] += Eigen::Vector4d(p.x(), p.y(), p.z(), 1.0);
  }
  std::vector<Eigen::Vector3f> out;
  out.reserve(acc.size());
  for (const auto& a : acc) out.push_back((a.head<3>() / a.w()).cast<float>());
  return out;
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

/// exp of se(3), xi = (omega, v): rotation by the angle-axis omega, translation V(omega) v.
Eigen::Isometry3d se3_exp(const Eigen::Matrix<double, 6, 1>& xi) {
  const Eigen::Vector3d w = xi.head<3>(), v = xi.tail<3>();
  const double th = w.norm();
  const Eigen::Matrix3d W = skew(w);
  Eigen::Matrix3d R, V;
  if (th < 1e-10) {
    R = Eigen::Matrix3d::Identity() + W;
    V = Eigen::Matrix3d::Identity() + 0.5 * W;
  } else {
    R = Eigen::AngleAxisd(th, w / th).toRotationMatrix();
    V = Eigen::Matrix3d::Identity() + (1 - std::cos(th)) / (th * th) * W + (th - std::sin(th)) / (th * th * th) * W * W;
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = V * v;
  return T;
}

/// Inverse of a symmetric positive definite 3x3 matrix by its cofactors.
inline Eigen::Matrix3d inverse_sym3(const Eigen::Matrix3d& A) {
  const double a = A(0, 0), b = A(0, 1), c = A(0, 2), d = A(1, 1), e = A(1, 2), f = A(2, 2);
  const double A00 = d * f - e * e, A01 = c * e - b * f, A02 = b * e - c * d;
  const double A11 = a * f - c * c, A12 = b * c - a * e, A22 = a * d - b * b;
  const double inv_det = 1.0 / (a * A00 + b * A01 + c * A02);
  Eigen::Matrix3d M;
  M << A00, A01, A02, A01, A11, A12, A02, A12, A22;
  return M * inv_det;
}

/// One resolution of the target: points, k-d tree, covariances.
struct Level {
  std::unique_ptr<KdCloud> cloud;
  NeighbourGraph graph;
  std::vector<Gaussian> gaussians;
  Level(const std::vector<Eigen::Vector3f>& points, double voxel_m, int k)
      : cloud(std::make_unique<KdCloud>(voxel_downsample(points, voxel_m))),
        gaussians(surface_gaussians(*cloud, k, &graph)) {}

  /// The nearest point to q within sqrt(max_d2), exactly, from `hint` (the previous correspondence, or -1):
  /// greedy descent on the k-NN graph from the hint; its end j is the exact nearest point when q is closer to j
  /// than half the distance of j's k-th neighbour (every point nearer to q than j then lies within that radius of
  /// j, i.e. in j's list, and none is nearer). Otherwise, or without a hint, the k-d tree answers. -1: none.
  std::int32_t nearest(const Eigen::Vector3f& q, std::int32_t hint, float max_d2) const {
    if (hint >= 0) {
      std::uint32_t j = static_cast<std::uint32_t>(hint);
      float dj = (cloud->pts[j] - q).squaredNorm();
      for (int step = 0; step < 8; ++step) {
        const std::uint32_t* nb = &graph.index[static_cast<std::size_t>(j) * graph.k];
        std::uint32_t best = j;
        float bd = dj;
        for (std::size_t m = 0; m < graph.k; ++m) {
          const float d = (cloud->pts[nb[m]] - q).squaredNorm();
          if (d < bd) {
            bd = d;
            best = nb[m];
          }
        }
        if (best == j) break;
        j = best;
        dj = bd;
      }
      if (4.0f * dj < graph.reach2[j]) return dj <= max_d2 ? static_cast<std::int32_t>(j) : -1;
    }
    NearestWithin nn(max_d2);
    cloud->tree->findNeighbors(nn, q.data(), nanoflann::SearchParams(32, 0.0f, false));
    return nn.found() ? static_cast<std::int32_t>(nn.index()) : -1;
  }
};

}  // namespace

struct RegistrationTarget::Impl {
  std::unique_ptr<Level> fine;    ///< map_voxel_m
  std::unique_ptr<Level> coarse;  ///< coarse_voxel_m; null when coarse_voxel_m = 0
};

RegistrationTarget::RegistrationTarget(const std::vector<Eigen::Vector3f>& map_points, const RegistrationConfig& cfg) {
  if (!(cfg.map_voxel_m > 0) || cfg.k_covariance < 3 || cfg.coarse_voxel_m < 0)
    throw UsageError("RegistrationTarget: map_voxel_m > 0, coarse_voxel_m >= 0 and k_covariance >= 3 required");
  auto impl = std::make_shared<Impl>();
  impl->fine = std::make_unique<Level>(map_points, cfg.map_voxel_m, cfg.k_covariance);
  if (cfg.coarse_voxel_m > 0)
    impl->coarse = std::make_unique<Level>(impl->fine->cloud->pts, cfg.coarse_voxel_m, cfg.k_covariance);
  impl_ = std::move(impl);
}

std::size_t RegistrationTarget::size() const { return impl_ ? impl_->fine->gaussians.size() : 0; }

const std::vector<Eigen::Vector3f>& RegistrationTarget::points() const {
  static const std::vector<Eigen::Vector3f> kNone;
  return impl_ ? impl_->fine->cloud->pts : kNone;
}

namespace {

/// One correspondence of the last linearisation: target index (or -1) and its combined inverse covariance.
struct Pair {
  std::int32_t target = -1;
  Eigen::Matrix3d M;  ///< (R^T C_j R + C_i)^-1, in the source frame
};

struct Optimum {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  int iterations = 0;
  bool converged = false;
  std::vector<Pair> pairs;  ///< of the last linearisation
};

/// Levenberg-Marquardt on SE(3) of the GICP cost of `src` against `tgt` from T0; correspondences (nearest target
/// point within max_corr_m) re-found at every outer iteration.
Optimum optimize(const std::vector<Gaussian>& src, const Level& tgt, const Eigen::Isometry3d& T0, double max_corr_m,
                 int max_iterations, const RegistrationConfig& cfg) {
  const float max_d2 = static_cast<float>(max_corr_m * max_corr_m);
  const std::size_t n = src.size();
  Optimum o;
  o.pairs.resize(n);
  std::vector<Pair>& pairs = o.pairs;

  // Cost of T with the correspondences of the last linearisation (the LM step test).
  auto cost_at = [&](const Eigen::Isometry3d& T) {
    double e = 0.0;
    const Eigen::Matrix3d R = T.linear();
    for (std::size_t i = 0; i < n; ++i) {
      if (pairs[i].target < 0) continue;
      const Eigen::Vector3d q = tgt.gaussians[static_cast<std::size_t>(pairs[i].target)].p.cast<double>();
      const Eigen::Vector3d rs = R.transpose() * (q - T * src[i].p.cast<double>());  // source frame
      e += rs.dot(pairs[i].M * rs);
    }
    return e;
  };

  Eigen::Isometry3d T = T0;
  double lambda = 1e-4;
  int it = 0;
  while (it < max_iterations) {
    ++it;
    Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
    double cost = 0.0;
    std::size_t inliers = 0;
    const Eigen::Matrix3d R = T.linear(), Rt = R.transpose();
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d p = src[i].p.cast<double>();
      const Eigen::Vector3d tp = T * p;
      Pair& pr = pairs[i];
      pr.target = tgt.nearest(tp.cast<float>(), pr.target, max_d2);
      if (pr.target < 0) continue;
      const Gaussian& g = tgt.gaussians[static_cast<std::size_t>(pr.target)];
      pr.M = inverse_sym3(Rt * cov_of(g) * R + cov_of(src[i]));
      const Eigen::Vector3d rs = Rt * (g.p.cast<double>() - tp);  // residual in the source frame
      const Eigen::Vector3d gr = pr.M * rs;
      const Eigen::Matrix3d P = skew(p);
      const Eigen::Matrix3d PM = P * pr.M;  // [p]x M
      H.block<3, 3>(0, 0).noalias() -= PM * P;
      H.block<3, 3>(0, 3) += PM;
      H.block<3, 3>(3, 3) += pr.M;
      b.head<3>() += gr.cross(p);
      b.tail<3>() -= gr;
      cost += rs.dot(gr);
      ++inliers;
    }
    H.block<3, 3>(3, 0) = H.block<3, 3>(0, 3).transpose();
    if (inliers < 6) break;
    // Levenberg-Marquardt: damp until the step lowers the cost with these correspondences.
    bool accepted = false;
    Eigen::Matrix<double, 6, 1> delta = Eigen::Matrix<double, 6, 1>::Zero();
    for (int inner = 0; inner < 10; ++inner) {
      delta = (H + lambda * Eigen::Matrix<double, 6, 6>::Identity()).ldlt().solve(-b);
      const Eigen::Isometry3d Tn = T * se3_exp(delta);
      if (cost_at(Tn) <= cost) {
        T = Tn;
        lambda = std::max(lambda / 10.0, 1e-8);
        accepted = true;
        break;
      }
      lambda *= 10.0;
    }
    if (!accepted ||
        (delta.head<3>().norm() < cfg.rotation_epsilon_rad && delta.tail<3>().norm() < cfg.translation_epsilon_m)) {
      o.converged = true;
      break;
    }
  }
  o.T = T;
  o.iterations = it;
  return o;
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

}  // namespace

RegistrationResult register_scan(const std::vector<Eigen::Vector3f>& scan_robot, const RegistrationTarget& target,
                                 const Eigen::Isometry3d& T_map_robot_guess, const RegistrationConfig& cfg) {
  if (cfg.max_iterations < 1 || !(cfg.max_correspondence_m > 0) || !(cfg.voxel_m > 0) || cfg.k_covariance < 3 ||
      cfg.coarse_voxel_m < 0 || (cfg.coarse_voxel_m > 0 && !(cfg.coarse_max_correspondence_m > 0)))
    throw UsageError(
        "RegistrationConfig: max_iterations >= 1, max_correspondence_m > 0, voxel_m > 0, k_covariance >= 3 and "
        "coarse_voxel_m >= 0 (with coarse_max_correspondence_m > 0) required");
  RegistrationResult r;
  r.T_map_robot = T_map_robot_guess;
  std::vector<Eigen::Vector3f> src_pts = downsample_scan(scan_robot, cfg.voxel_m, cfg.max_range_m);
  if (cfg.max_points > 0 && src_pts.size() > cfg.max_points) {
    std::vector<Eigen::Vector3f> kept;
    kept.reserve(cfg.max_points);
    const double step = static_cast<double>(src_pts.size()) / static_cast<double>(cfg.max_points);
    for (std::size_t i = 0; i < cfg.max_points; ++i) kept.push_back(src_pts[static_cast<std::size_t>(i * step)]);
    src_pts = std::move(kept);
  }
  r.query_points = src_pts.size();
  r.map_points = target.size();
  if (static_cast<int>(src_pts.size()) < cfg.min_points || static_cast<int>(target.size()) < cfg.min_points) {
    r.reason = "too few points (query " + std::to_string(src_pts.size()) + ", map " + std::to_string(target.size()) +
               ", need " + std::to_string(cfg.min_points) + ")";
    return r;
  }
  r.attempted = true;
  const RegistrationTarget::Impl& tgt = *target.impl_;
  const KdCloud src_cloud(src_pts);
  const std::vector<Gaussian> src = surface_gaussians(src_cloud, cfg.k_covariance);
  const double ov2 = cfg.overlap_distance_m * cfg.overlap_distance_m;

  // One attempt: [coarse level from T0, then] the fine level; its fitness and overlap at the final pose (with the
  // last correspondences' target points).
  struct Attempt {
    Optimum fine;
    int coarse_iterations = 0;
    double fitness_m2 = 0, overlap = 0;
  };
  std::vector<Gaussian> coarse_src;
  auto attempt = [&](const Eigen::Isometry3d& T0, bool coarse) {
    Attempt a;
    Eigen::Isometry3d T = T0;
    if (coarse) {
      if (coarse_src.empty()) {
        const KdCloud cc(downsample_scan(src_pts, cfg.coarse_voxel_m, 0.0));
        coarse_src = surface_gaussians(cc, cfg.k_covariance);
      }
      const Optimum c = optimize(coarse_src, *tgt.coarse, T, cfg.coarse_max_correspondence_m, cfg.max_iterations, cfg);
      T = c.T;
      a.coarse_iterations = c.iterations;
    }
    a.fine = optimize(src, *tgt.fine, T, cfg.max_correspondence_m, cfg.max_iterations, cfg);
    double sum_d2 = 0.0;
    std::size_t with_pair = 0, explained = 0;
    for (std::size_t i = 0; i < src.size(); ++i) {
      if (a.fine.pairs[i].target < 0) continue;
      const double d2 = (tgt.fine->gaussians[static_cast<std::size_t>(a.fine.pairs[i].target)].p.cast<double>() -
                         a.fine.T * src[i].p.cast<double>())
                            .squaredNorm();
      sum_d2 += d2;
      ++with_pair;
      explained += d2 <= ov2;
    }
    a.fitness_m2 = with_pair ? sum_d2 / static_cast<double>(with_pair) : 0.0;
    a.overlap = static_cast<double>(explained) / static_cast<double>(src.size());
    return a;
  };
  // The fine level from the guess; when it did not converge or explains too little of the scan (a local minimum a
  // few degrees off, a slide), again from the guess turned by +-retry_yaw_deg and twice that, then with the coarse
  // level first (wider correspondences); a converged attempt beats one that did not, then the one explaining more
  // of the scan (ties: the earlier).
  Attempt best = attempt(T_map_robot_guess, false);
  r.attempts = 1;
  std::vector<std::pair<Eigen::Isometry3d, bool>> retries;
  if (cfg.retry_below_overlap > 0) {
    for (const double k : {1.0, -1.0, 2.0, -2.0}) {
      if (!(cfg.retry_yaw_deg > 0)) break;
      Eigen::Isometry3d T0 = T_map_robot_guess;
      T0.linear() = Eigen::AngleAxisd(k * cfg.retry_yaw_deg * kPi / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                    T0.linear();
      retries.push_back({T0, false});
    }
    if (tgt.coarse) retries.push_back({T_map_robot_guess, true});
  }
  // An attempt is better when it converged and the other did not, else when it explains more of the scan.
  auto better = [](const Attempt& a, const Attempt& b) {
    if (a.fine.converged != b.fine.converged) return a.fine.converged;
    return a.overlap > b.overlap;
  };
  for (const auto& [T0, coarse] : retries) {
    if (best.fine.converged && best.overlap >= cfg.retry_below_overlap) break;
    Attempt a = attempt(T0, coarse);
    ++r.attempts;
    if (better(a, best)) best = std::move(a);
  }
  const Eigen::Isometry3d T = best.fine.T;
  r.T_map_robot = T;
  r.iterations = best.fine.iterations;
  r.coarse_iterations = best.coarse_iterations;
  r.optimizer_converged = best.fine.converged;
  r.fitness_m2 = best.fitness_m2;
  r.overlap = best.overlap;
  r.moved_m = (T.translation() - T_map_robot_guess.translation()).head<2>().norm();
  const double dyaw = yaw_of(T) - yaw_of(T_map_robot_guess);
  r.turned_deg = std::abs(std::atan2(std::sin(dyaw), std::cos(dyaw))) * 180.0 / kPi;
  if (!r.optimizer_converged)
    r.reason = "the optimiser did not converge in " + std::to_string(cfg.max_iterations) + " iterations";
  else if (r.overlap < cfg.min_overlap)
    r.reason = "overlap " + num(r.overlap) + " below " + num(cfg.min_overlap) + " (query points within " +
               num(cfg.overlap_distance_m) + " m of the map)";
  else if (r.fitness_m2 > cfg.max_fitness_m2)
    r.reason = "fitness " + num(r.fitness_m2) + " m^2 above " + num(cfg.max_fitness_m2);
  else if (cfg.max_move_m > 0 && r.moved_m > cfg.max_move_m)
    r.reason = "moved " + num(r.moved_m) + " m from the guess (more than " + num(cfg.max_move_m) + " m: a slide?)";
  else if (cfg.max_turn_deg > 0 && r.turned_deg > cfg.max_turn_deg)
    r.reason =
        "turned " + num(r.turned_deg) + " deg from the guess (more than " + num(cfg.max_turn_deg) + " deg: a flip?)";
  r.converged = r.reason.empty();
  return r;
}

RegistrationResult register_scan(const std::vector<Eigen::Vector3f>& scan_robot,
                                 const std::vector<Eigen::Vector3f>& map_points,
                                 const Eigen::Isometry3d& T_map_robot_guess, const RegistrationConfig& cfg) {
  return register_scan(scan_robot, RegistrationTarget(map_points, cfg), T_map_robot_guess, cfg);
}

}  // namespace radiomap::reloc
