// radiomap's GICP on real-size simulated scenes (the example sites' geometry, the simulator's VLP-16 Hi-Res and
// OS1-32 scans with their range noise): a map made of the frames around a place, the query a frame between them,
// its true pose known. Known perturbations drawn at random (up to 1 m and 15 deg, as small_gicp's registration
// test draws them) must be undone; wrong answers (a flip, a slide, a scan of another place) must say they are
// not converged, and why.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <tuple>

#include "radiomap/angles.hpp"
#include "radiomap/error.hpp"
#include "radiomap/reloc/registration.hpp"
#include "radiomap/sim/simulate.hpp"
#include "radiomap/sim/site.hpp"
#include "radiomap/voxel.hpp"

namespace radiomap {
namespace {

struct Place {
  std::vector<Eigen::Vector3f> map;  ///< map frame = the run's ground-truth frame
  LidarScan query;                   ///< robot frame
  Eigen::Isometry3d T_map_query = Eigen::Isometry3d::Identity();
};

/// The map from every 5th frame of `run` within `half_window` frames of `centre`, voxelised at 0.1 m like a
/// store's map cloud; the query is frame centre + 2 (not in the map).
Place simulate_place(const std::string& site_file, std::size_t centre, std::size_t half_window) {
  const sim::Site site = sim::load_site(std::string(RADIOMAP_SOURCE_DIR) + "/examples/sites/" + site_file);
  const sim::SiteSimulator simulator(site, 1);
  const sim::RunTracks tracks = simulator.tracks(0);
  Place p;
  std::vector<Eigen::Vector3f> raw;
  for (std::size_t f = centre - half_window; f <= centre + half_window; f += 5) {
    const StampedPose& pose = tracks.ground_truth.at(f);
    const LidarScan s = simulator.frame(0, pose, f);
    const Eigen::Isometry3f T = pose.T_map_robot.cast<float>();
    for (const auto& q : s.points) raw.push_back(T * q);
  }
  p.map = radiomap::voxel_downsample(raw, 0.1);
  const std::size_t qf = centre + 2;
  p.T_map_query = tracks.ground_truth.at(qf).T_map_robot;
  p.query = simulator.frame(0, tracks.ground_truth.at(qf), qf);
  return p;
}

/// The same, simulated once per test program.
const Place& make_place(const std::string& site_file, std::size_t centre, std::size_t half_window) {
  static std::map<std::tuple<std::string, std::size_t, std::size_t>, Place> cache;
  const auto key = std::make_tuple(site_file, centre, half_window);
  auto it = cache.find(key);
  if (it == cache.end()) it = cache.emplace(key, simulate_place(site_file, centre, half_window)).first;
  return it->second;
}

Eigen::Isometry3d perturbation(std::mt19937_64& rng, double max_m, double max_deg) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Vector3d t(u(rng), u(rng), 0.2 * u(rng));
  t *= max_m * std::abs(u(rng)) / std::max(1e-9, t.norm());
  const double yaw = max_deg * u(rng) * kPi / 180, roll = 2.0 * u(rng) * kPi / 180, pitch = 2.0 * u(rng) * kPi / 180;
  Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
  D.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  D.translation() = t;
  return D;
}

double angle_deg(const Eigen::Isometry3d& E) { return Eigen::AngleAxisd(E.linear()).angle() * 180 / kPi; }

void expect_recovers_random_perturbations(const Place& p, std::uint64_t seed, int trials) {
  const reloc::RegistrationConfig cfg;
  const reloc::RegistrationTarget target(p.map, cfg);
  std::mt19937_64 rng(seed);
  for (int k = 0; k < trials; ++k) {
    const Eigen::Isometry3d D = perturbation(rng, 1.0, 15.0);
    // The perturbation applied about the robot (rotating about the sensor, not the map origin).
    Eigen::Isometry3d guess = p.T_map_query;
    guess.linear() = D.linear() * guess.linear();
    guess.translation() += D.translation();
    const reloc::RegistrationResult r = reloc::register_scan(p.query.points, target, guess, cfg);
    ASSERT_TRUE(r.attempted) << r.reason;
    const Eigen::Isometry3d E = p.T_map_query.inverse() * r.T_map_robot;
    SCOPED_TRACE("trial " + std::to_string(k) + ": start " + std::to_string(D.translation().norm()) + " m, " +
                 std::to_string(angle_deg(D)) + " deg");
    EXPECT_TRUE(r.converged) << r.reason << " overlap " << r.overlap << " attempts " << r.attempts << " its "
                             << r.iterations << " err " << E.translation().transpose();
    EXPECT_LT(E.translation().norm(), 0.05);
    EXPECT_LT(angle_deg(E), 0.3);
    EXPECT_GT(r.overlap, 0.8);
  }
}

TEST(Gicp, RecoversRandomPerturbationsInTheCorridors) {
  // A junction of the corridors site, VLP-16 Hi-Res.
  expect_recovers_random_perturbations(make_place("corridors.json", 400, 40), 7, 12);
}

TEST(Gicp, RecoversRandomPerturbationsInTheMine) {
  // A tunnel of the mine site, OS1-32 (rough rock walls).
  expect_recovers_random_perturbations(make_place("mine.json", 600, 40), 11, 12);
}

TEST(Gicp, IsDeterministic) {
  const Place& p = make_place("corridors.json", 400, 40);
  const reloc::RegistrationConfig cfg;
  Eigen::Isometry3d guess = p.T_map_query;
  guess.translation() += Eigen::Vector3d(0.4, -0.3, 0.05);
  const auto a = reloc::register_scan(p.query.points, reloc::RegistrationTarget(p.map, cfg), guess, cfg);
  const auto b = reloc::register_scan(p.query.points, p.map, guess, cfg);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_TRUE(a.T_map_robot.matrix() == b.T_map_robot.matrix());  // bit for bit
  EXPECT_EQ(a.fitness_m2, b.fitness_m2);
}

TEST(Gicp, AHeadingFlipFromTheGuessIsNotConverged) {
  // Started turned 180 deg (as a verification that picked the other heading would start it), the guess trusted to
  // 5 deg.
  const Place& p = make_place("corridors.json", 400, 40);
  reloc::RegistrationConfig cfg;
  cfg.max_move_m = 1.0;
  cfg.max_turn_deg = 5.0;
  Eigen::Isometry3d guess = p.T_map_query;
  guess.linear() = Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitZ()).toRotationMatrix() * guess.linear();
  const auto r = reloc::register_scan(p.query.points, p.map, guess, cfg);
  ASSERT_TRUE(r.attempted);
  // Either it stays flipped (and the map explains too little of the scan) or it turns back (more than 5 deg).
  EXPECT_FALSE(r.converged) << angle_deg(p.T_map_query.inverse() * r.T_map_robot) << " deg off";
  EXPECT_TRUE(r.reason.find("overlap") != std::string::npos || r.reason.find("turned") != std::string::npos)
      << r.reason;
}

TEST(Gicp, ASlideFromTheGuessIsNotConverged) {
  // Started 2.5 m from the truth with the guess trusted to 1 m: a result 2.5 m from the guess is a slide.
  const Place& p = make_place("corridors.json", 400, 40);
  reloc::RegistrationConfig cfg;
  cfg.max_move_m = 1.0;
  cfg.max_turn_deg = 5.0;
  cfg.max_correspondence_m = 3.0;
  Eigen::Isometry3d guess = p.T_map_query;
  guess.translation() += p.T_map_query.linear() * Eigen::Vector3d(2.5, 0, 0);
  const auto r = reloc::register_scan(p.query.points, p.map, guess, cfg);
  ASSERT_TRUE(r.attempted);
  EXPECT_FALSE(r.converged);
  const double err = (r.T_map_robot.translation() - p.T_map_query.translation()).norm();
  if (err < 0.3) {  // it found the truth, 2.5 m from the guess: the move is what gives it away
    EXPECT_NE(r.reason.find("moved"), std::string::npos) << r.reason;
  }
  EXPECT_FALSE(r.reason.empty());
}

TEST(Gicp, AScanOfAnotherPlaceIsNotConverged) {
  // The query of one place against the map of another (same site, 60 m away): low overlap.
  const Place& here = make_place("corridors.json", 400, 40);
  const Place& there = make_place("corridors.json", 1000, 40);
  const reloc::RegistrationConfig cfg;
  Eigen::Isometry3d guess = there.T_map_query;
  guess.linear() = here.T_map_query.linear();
  const auto r = reloc::register_scan(here.query.points, there.map, guess, cfg);
  ASSERT_TRUE(r.attempted);
  EXPECT_FALSE(r.converged) << "overlap " << r.overlap << " fitness " << r.fitness_m2;
  EXPECT_NE(r.reason.find("overlap"), std::string::npos) << r.reason;
}

TEST(Gicp, TooFewPointsIsNotAttempted) {
  const Place& p = make_place("corridors.json", 400, 40);
  const reloc::RegistrationConfig cfg;
  const auto none = reloc::register_scan({}, p.map, p.T_map_query, cfg);
  EXPECT_FALSE(none.attempted);
  EXPECT_FALSE(none.converged);
  EXPECT_TRUE(none.T_map_robot.isApprox(p.T_map_query));
  EXPECT_NE(none.reason.find("too few"), std::string::npos);
  reloc::RegistrationConfig bad;
  bad.voxel_m = 0;
  EXPECT_THROW(reloc::register_scan(p.query.points, p.map, p.T_map_query, bad), UsageError);
}

}  // namespace
}  // namespace radiomap
