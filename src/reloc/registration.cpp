// Method.md (D): GICP (PCL) of the query scan against the map around the chosen candidate.
#include "radiomap/reloc/registration.hpp"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "radiomap/error.hpp"

namespace radiomap::reloc {
namespace {

/// PCL keeps the iteration count protected.
class Gicp : public pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> {
 public:
  int iterations() const { return nr_iterations_; }
};

}  // namespace

std::vector<Eigen::Vector3f> voxel_downsample(const std::vector<Eigen::Vector3f>& points, double leaf_m) {
  if (!(leaf_m > 0.0)) return points;
  std::vector<std::pair<std::int64_t, std::size_t>> keys;
  keys.reserve(points.size());
  const double inv = 1.0 / leaf_m;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    if (!p.allFinite()) continue;
    const std::int64_t x = static_cast<std::int64_t>(std::floor(p.x() * inv)) + (1 << 20);
    const std::int64_t y = static_cast<std::int64_t>(std::floor(p.y() * inv)) + (1 << 20);
    const std::int64_t z = static_cast<std::int64_t>(std::floor(p.z() * inv)) + (1 << 20);
    keys.push_back({(x << 42) | (y << 21) | z, i});
  }
  std::sort(keys.begin(), keys.end());
  std::vector<Eigen::Vector3f> out;
  for (std::size_t i = 0; i < keys.size();) {
    std::size_t j = i;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    while (j < keys.size() && keys[j].first == keys[i].first) sum += points[keys[j++].second].cast<double>();
    out.push_back((sum / static_cast<double>(j - i)).cast<float>());
    i = j;
  }
  return out;
}

RegistrationResult register_scan(const std::vector<Eigen::Vector3f>& scan_robot,
                                 const std::vector<Eigen::Vector3f>& map_points,
                                 const Eigen::Isometry3d& T_map_robot_guess, const RegistrationConfig& cfg) {
  if (cfg.max_iterations < 1 || !(cfg.max_correspondence_m > 0))
    throw UsageError("RegistrationConfig: max_iterations >= 1 and max_correspondence_m > 0 required");
  RegistrationResult r;
  r.T_map_robot = T_map_robot_guess;
  const std::vector<Eigen::Vector3f> src = voxel_downsample(scan_robot, cfg.voxel_m);
  std::vector<Eigen::Vector3f> cropped;
  const Eigen::Vector3d c = T_map_robot_guess.translation();
  const double r2 = cfg.crop_radius_m * cfg.crop_radius_m;
  for (const auto& p : map_points) {
    const double dx = p.x() - c.x(), dy = p.y() - c.y();
    if (dx * dx + dy * dy <= r2) cropped.push_back(p);
  }
  const std::vector<Eigen::Vector3f> tgt = cfg.downsample_map ? voxel_downsample(cropped, cfg.voxel_m) : cropped;
  r.query_points = src.size();
  r.map_points = tgt.size();
  if (static_cast<int>(src.size()) < cfg.min_points || static_cast<int>(tgt.size()) < cfg.min_points) {
    r.reason = "too few points (query " + std::to_string(src.size()) + ", map " + std::to_string(tgt.size()) +
               ", need " + std::to_string(cfg.min_points) + ")";
    return r;
  }
  pcl::PointCloud<pcl::PointXYZ>::Ptr source(new pcl::PointCloud<pcl::PointXYZ>);
  pcl::PointCloud<pcl::PointXYZ>::Ptr target(new pcl::PointCloud<pcl::PointXYZ>);
  source->reserve(src.size());
  for (const auto& p : src) source->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  target->reserve(tgt.size());
  for (const auto& p : tgt) target->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));

  Gicp gicp;
  gicp.setInputSource(source);
  gicp.setInputTarget(target);
  gicp.setMaxCorrespondenceDistance(cfg.max_correspondence_m);
  gicp.setMaximumIterations(cfg.max_iterations);
  gicp.setTransformationEpsilon(cfg.transformation_epsilon);
  gicp.setCorrespondenceRandomness(cfg.k_correspondences);
  pcl::PointCloud<pcl::PointXYZ> aligned;
  gicp.align(aligned, T_map_robot_guess.matrix().cast<float>());
  r.attempted = true;
  const Eigen::Matrix4d T = gicp.getFinalTransformation().cast<double>();
  Eigen::Isometry3d iso = Eigen::Isometry3d::Identity();
  // Re-orthonormalise the float rotation.
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(T.block<3, 3>(0, 0), Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
  if (R.determinant() < 0) {
    Eigen::Matrix3d U = svd.matrixU();
    U.col(2) *= -1;
    R = U * svd.matrixV().transpose();
  }
  iso.linear() = R;
  iso.translation() = T.block<3, 1>(0, 3);
  r.T_map_robot = iso;
  r.fitness_m2 = gicp.getFitnessScore(cfg.max_correspondence_m);
  r.iterations = gicp.iterations();
  const bool conv = gicp.hasConverged();
  r.converged = conv && r.fitness_m2 <= cfg.max_fitness_m2;
  if (!conv)
    r.reason = "GICP did not converge";
  else if (!r.converged)
    r.reason = "fitness " + std::to_string(r.fitness_m2) + " m^2 above " + std::to_string(cfg.max_fitness_m2);
  return r;
}

}  // namespace radiomap::reloc
