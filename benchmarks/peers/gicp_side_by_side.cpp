// Side-by-side registration benchmark: radiomap's GICP against small_gicp (koide3), PCL's GICP (radiomap's
// registration before issue 12) and, when built with it, Open3D's GICP, on the same query scans of a simulated
// run against the same store's map cloud. Built only when the peer's path is given (benchmarks/peers/run.sh).
//
//   bench_peer_gicp STORE RUN [--stride N] [--rounds R] [--offset-m M] [--offset-deg D] [--seed S] [--json FILE]
//
// Each query's start pose is its ground truth moved M metres in a random horizontal direction and turned D
// degrees (sign at random; mt19937_64(seed + query)). Rounds are interleaved (every method on query i before
// query i + 1; the order of the methods rotates every round); times are the median of every call. The errors
// are against the ground truth (the store's map frame is the survey's estimate, whose drift bounds every
// method's accuracy alike).
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <nlohmann/json.hpp>
#include <random>
#include <small_gicp/registration/registration_helper.hpp>
#include <string>
#include <vector>

#include "radiomap/angles.hpp"
#include "radiomap/eval/queries.hpp"
#include "radiomap/io/atomic_file.hpp"
#include "radiomap/maps/store.hpp"
#include "radiomap/reloc/registration.hpp"
#include "radiomap/statistics.hpp"
#include "radiomap/voxel.hpp"

#ifdef RADIOMAP_PEER_OPEN3D
#include <open3d/geometry/PointCloud.h>
#include <open3d/pipelines/registration/GeneralizedICP.h>
#include <open3d/pipelines/registration/Registration.h>
#endif

using namespace radiomap;
using Clock = std::chrono::steady_clock;

namespace {

struct Outcome {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  bool converged = false;
  int iterations = 0;
  std::string reason;
  double overlap = -1, fitness_m2 = -1;  // radiomap only
  std::size_t query_points = 0;          // radiomap only: after downsampling
};

struct Method {
  std::string name;
  std::function<Outcome(const std::vector<Eigen::Vector3f>& scan, const Eigen::Isometry3d& guess)> run;
  std::vector<double> times_ms;
  std::vector<Outcome> outcomes;  // of round 0, per query
};

std::vector<Eigen::Vector3f> crop(const std::vector<Eigen::Vector3f>& map, const Eigen::Vector3d& c, double r) {
  std::vector<Eigen::Vector3f> out;
  for (const auto& p : map)
    if ((p.x() - c.x()) * (p.x() - c.x()) + (p.y() - c.y()) * (p.y() - c.y()) <= r * r) out.push_back(p);
  return out;
}

Eigen::Isometry3d orthonormal(const Eigen::Matrix4d& M) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(M.block<3, 3>(0, 0), Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d U = svd.matrixU();
  if ((U * svd.matrixV().transpose()).determinant() < 0) U.col(2) *= -1;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = U * svd.matrixV().transpose();
  T.translation() = M.block<3, 1>(0, 3);
  return T;
}

class PclGicp : public pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> {
 public:
  int iterations() const { return nr_iterations_; }
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr,
                 "usage: %s STORE RUN [--stride N] [--rounds R] [--offset-m M] [--offset-deg D] [--seed S] "
                 "[--json FILE] [--no-pcl]\n",
                 argv[0]);
    return 2;
  }
  const std::string store_dir = argv[1], run_dir = argv[2];
  int stride = 4, rounds = 5;
  double offset_m = 0.5, offset_deg = 10.0;
  std::uint64_t seed = 1;
  std::string json_out;
  bool with_pcl = true, only_ours = false, with_open3d = true;
  reloc::RegistrationConfig ours_cfg;
  for (int i = 3; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
    if (a == "--stride")
      stride = std::stoi(next());
    else if (a == "--rounds")
      rounds = std::stoi(next());
    else if (a == "--offset-m")
      offset_m = std::stod(next());
    else if (a == "--offset-deg")
      offset_deg = std::stod(next());
    else if (a == "--seed")
      seed = std::stoull(next());
    else if (a == "--json")
      json_out = next();
    else if (a == "--no-pcl")
      with_pcl = false;
    else if (a == "--only-radiomap")
      only_ours = true;
    else if (a == "--no-open3d")
      with_open3d = false;
    else if (a == "--voxel")
      ours_cfg.voxel_m = ours_cfg.map_voxel_m = std::stod(next());
    else if (a == "--src-voxel")
      ours_cfg.voxel_m = std::stod(next());
    else if (a == "--coarse-voxel")
      ours_cfg.coarse_voxel_m = std::stod(next());
    else if (a == "--coarse-corr")
      ours_cfg.coarse_max_correspondence_m = std::stod(next());
    else if (a == "--corr")
      ours_cfg.max_correspondence_m = std::stod(next());
    else if (a == "--k")
      ours_cfg.k_covariance = std::stoi(next());
    else if (a == "--max-range")
      ours_cfg.max_range_m = std::stod(next());
    else if (a == "--max-points")
      ours_cfg.max_points = static_cast<std::size_t>(std::stoul(next()));
    else {
      std::fprintf(stderr, "unknown option %s\n", a.c_str());
      return 2;
    }
  }

  const maps::Store store = maps::Store::open(store_dir);
  const std::vector<Eigen::Vector3f> map = store.load_map_cloud();
  const std::vector<eval::EvalInput> queries = eval::load_queries(run_dir, stride);
  std::vector<Eigen::Isometry3d> guesses;
  for (std::size_t i = 0; i < queries.size(); ++i) {
    std::mt19937_64 rng(seed + i);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double dir = 2 * kPi * u(rng);
    const double sgn = u(rng) < 0.5 ? -1.0 : 1.0;
    Eigen::Isometry3d d = Eigen::Isometry3d::Identity();
    d.translation() = Eigen::Vector3d(offset_m * std::cos(dir), offset_m * std::sin(dir), 0.0);
    Eigen::Isometry3d g = queries[i].T_map_robot_gt;
    g.linear() =
        Eigen::AngleAxisd(sgn * offset_deg * kPi / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix() * g.linear();
    g.translation() += d.translation();
    guesses.push_back(g);
  }

  // radiomap: the target is built once (as the Relocalizer does per store).
  auto t0 = Clock::now();
  const reloc::RegistrationTarget ours_target(map, ours_cfg);
  const double ours_target_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();

  // small_gicp, 1 thread, its defaults (0.25 m downsampling, 10 neighbours, 1 m correspondences, LM).
  small_gicp::RegistrationSetting sg;
  sg.num_threads = 1;
  t0 = Clock::now();
  auto [sg_target, sg_tree] = small_gicp::preprocess_points(map, sg.downsampling_resolution, 10, 1);
  const double sg_target_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();

  std::vector<Method> methods;
  methods.push_back({"radiomap GICP (target once per store)",
                     [&](const std::vector<Eigen::Vector3f>& scan, const Eigen::Isometry3d& guess) {
                       const auto r = reloc::register_scan(scan, ours_target, guess, ours_cfg);
                       return Outcome{
                           r.T_map_robot, r.converged, r.iterations + 1000 * r.coarse_iterations + 100000 * r.attempts,
                           r.reason,      r.overlap,   r.fitness_m2,
                           r.query_points};
                     },
                     {},
                     {}});
  if (!only_ours) {
    methods.push_back({"small_gicp (map prepared once)",
                       [&](const std::vector<Eigen::Vector3f>& scan, const Eigen::Isometry3d& guess) {
                         auto [src, src_tree] = small_gicp::preprocess_points(scan, sg.downsampling_resolution, 10, 1);
                         const auto r = small_gicp::align(*sg_target, *src, *sg_tree, guess, sg);
                         return Outcome{r.T_target_source, r.converged, static_cast<int>(r.iterations), ""};
                       },
                       {},
                       {}});
    methods.push_back({"small_gicp (15 m map crop per query)",
                       [&](const std::vector<Eigen::Vector3f>& scan, const Eigen::Isometry3d& guess) {
                         const auto tgt = crop(map, guess.translation(), 15.0);
                         const auto r = small_gicp::align(tgt, scan, guess, sg);
                         return Outcome{r.T_target_source, r.converged, static_cast<int>(r.iterations), ""};
                       },
                       {},
                       {}});
    if (with_pcl)
      methods.push_back(
          {"PCL GICP (radiomap before issue 12)",
           [&](const std::vector<Eigen::Vector3f>& scan, const Eigen::Isometry3d& guess) {
             const auto src = radiomap::voxel_downsample(scan, 0.5);
             const auto tgt = radiomap::voxel_downsample(crop(map, guess.translation(), 15.0), 0.5);
             pcl::PointCloud<pcl::PointXYZ>::Ptr s(new pcl::PointCloud<pcl::PointXYZ>),
                 t(new pcl::PointCloud<pcl::PointXYZ>);
             for (const auto& p : src) s->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
             for (const auto& p : tgt) t->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
             PclGicp g;
             g.setInputSource(s);
             g.setInputTarget(t);
             g.setMaxCorrespondenceDistance(2.0);
             g.setMaximumIterations(30);
             g.setTransformationEpsilon(1e-6);
             g.setCorrespondenceRandomness(15);
             pcl::PointCloud<pcl::PointXYZ> aligned;
             g.align(aligned, guess.matrix().cast<float>());
             const bool conv = g.hasConverged() && g.getFitnessScore(2.0) <= 0.5;
             return Outcome{orthonormal(g.getFinalTransformation().cast<double>()), conv, g.iterations(), ""};
           },
           {},
           {}});
  }
#ifdef RADIOMAP_PEER_OPEN3D
  if (!only_ours && with_open3d) {
    namespace o3r = open3d::pipelines::registration;
    auto to_o3d = [](const std::vector<Eigen::Vector3f>& pts) {
      auto pc = std::make_shared<open3d::geometry::PointCloud>();
      pc->points_.reserve(pts.size());
      for (const auto& p : pts) pc->points_.push_back(p.cast<double>());
      return pc;
    };
    t0 = Clock::now();
    auto o3_target = to_o3d(map)->VoxelDownSample(0.25);
    o3_target->EstimateCovariances(open3d::geometry::KDTreeSearchParamKNN(10));
    const double o3_target_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    methods.push_back({"Open3D GICP 0.16 (map prepared once)",
                       [&](const std::vector<Eigen::Vector3f>& scan, const Eigen::Isometry3d& guess) {
                         auto src = to_o3d(scan)->VoxelDownSample(0.25);
                         src->EstimateCovariances(open3d::geometry::KDTreeSearchParamKNN(10));
                         const auto r = o3r::RegistrationGeneralizedICP(
                             *src, *o3_target, 1.0, guess.matrix(), o3r::TransformationEstimationForGeneralizedICP(),
                             o3r::ICPConvergenceCriteria(1e-6, 1e-6, 30));
                         return Outcome{orthonormal(r.transformation_), r.fitness_ > 0.5, 0, ""};
                       },
                       {},
                       {}});
  }
#endif

  std::fprintf(stderr, "%zu queries, %zu map points; targets: radiomap %.0f ms (%zu points), small_gicp %.0f ms\n",
               queries.size(), map.size(), ours_target_ms, ours_target.size(), sg_target_ms);
  for (int round = 0; round < rounds; ++round) {
    for (std::size_t q = 0; q < queries.size(); ++q) {
      for (std::size_t k = 0; k < methods.size(); ++k) {
        Method& m = methods[(k + static_cast<std::size_t>(round)) % methods.size()];
        const auto a = Clock::now();
        Outcome o = m.run(queries[q].scan.points, guesses[q]);
        m.times_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - a).count());
        if (round == 0) m.outcomes.push_back(std::move(o));
      }
    }
    std::fprintf(stderr, "round %d/%d done\n", round + 1, rounds);
  }

  nlohmann::json out = {{"store", store_dir},
                        {"queries", run_dir},
                        {"num_queries", queries.size()},
                        {"rounds", rounds},
                        {"offset_m", offset_m},
                        {"offset_deg", offset_deg},
                        {"map_points", map.size()},
                        {"target_build_ms", {{"radiomap", ours_target_ms}, {"small_gicp", sg_target_ms}}},
                        {"methods", nlohmann::json::array()}};
  const double ours_median = median(methods[0].times_ms, 0.0);
  std::printf(
      "| method | median ms | ratio (method / radiomap) | err median m | err max m | rot median deg | "
      "rot max deg | within 0.5 m | converged | converged but > 0.5 m or > 2 deg "
      "|\n|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Method& m : methods) {
    std::vector<double> et, er;
    int within = 0, conv = 0, conv_wrong = 0;
    nlohmann::json per = nlohmann::json::array();
    for (std::size_t q = 0; q < queries.size(); ++q) {
      const Eigen::Isometry3d E = queries[q].T_map_robot_gt.inverse() * m.outcomes[q].T;
      const double t = (m.outcomes[q].T.translation() - queries[q].T_map_robot_gt.translation()).norm();
      const double a = Eigen::AngleAxisd(E.linear()).angle() * 180 / kPi;
      et.push_back(t);
      er.push_back(a);
      within += t <= 0.5;
      conv += m.outcomes[q].converged;
      conv_wrong += m.outcomes[q].converged && (t > 0.5 || a > 2.0);
      per.push_back({{"translation_error_m", t},
                     {"rotation_error_deg", a},
                     {"converged", m.outcomes[q].converged},
                     {"iterations", m.outcomes[q].iterations},
                     {"reason", m.outcomes[q].reason},
                     {"overlap", m.outcomes[q].overlap},
                     {"fitness_m2", m.outcomes[q].fitness_m2},
                     {"query_points", m.outcomes[q].query_points}});
    }
    const double med = median(m.times_ms, 0.0);
    std::printf("| %s | %.2f | %.2f | %.3f | %.3f | %.3f | %.3f | %d / %zu | %d | %d |\n", m.name.c_str(), med,
                med / ours_median, median(et, 0.0), *std::max_element(et.begin(), et.end()), median(er, 0.0),
                *std::max_element(er.begin(), er.end()), within, queries.size(), conv, conv_wrong);
    out["methods"].push_back({{"name", m.name},
                              {"median_ms", med},
                              {"ratio_to_radiomap", med / ours_median},
                              {"translation_error_median_m", median(et, 0.0)},
                              {"translation_error_max_m", *std::max_element(et.begin(), et.end())},
                              {"rotation_error_median_deg", median(er, 0.0)},
                              {"within_0_5_m", within},
                              {"converged", conv},
                              {"converged_but_wrong", conv_wrong},
                              {"queries", per}});
  }
  if (!json_out.empty()) io::write_file_atomic(json_out, out.dump(1));  // throws IoError naming the file
  return 0;
}
