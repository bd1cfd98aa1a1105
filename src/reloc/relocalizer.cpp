// The online relocalization pipeline of method.md (A-D) over plain map data.
#include "radiomap/reloc/relocalizer.hpp"

#include <chrono>
#include <cmath>

#include "json_detail.hpp"
#include "radiomap/error.hpp"
#include "radiomap/reloc/extractors.hpp"

namespace radiomap::reloc {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

std::vector<DescriptorVector> q_vectors(const std::vector<Descriptor>& d) {
  std::vector<DescriptorVector> q;
  q.reserve(d.size());
  for (const auto& x : d) q.push_back(x.q);
  return q;
}

}  // namespace

struct Relocalizer::Impl {
  MapData map;
  RelocConfig cfg;
  std::unique_ptr<DescriptorExtractor> extractor;
  std::unique_ptr<PlaceIndex> places;
  std::unique_ptr<WifiIndex> wifi;

  std::size_t nearest_keyframe(const Eigen::Vector3d& p) const {
    std::size_t best = 0;
    double bd = 1e300;
    for (std::size_t i = 0; i < map.keyframe_poses.size(); ++i) {
      const double d = (map.keyframe_poses[i].translation() - p).squaredNorm();
      if (d < bd) {
        bd = d;
        best = i;
      }
    }
    return best;
  }

  SelectionResult select(const QueryResult& r, bool noisy, bool weak) const {
    std::vector<PlaceCandidate> l, w;
    for (const auto& c : r.lidar) l.push_back({c.keyframe, c.position_map, -c.distance});
    for (const auto& c : r.wifi) w.push_back({c.fingerprint, c.position_map, c.score});
    return select_candidates(l, w, noisy, weak, cfg.selection);
  }
};

Relocalizer::Relocalizer(MapData map, const RelocConfig& cfg) : impl_(std::make_unique<Impl>()) {
  if (map.descriptors.size() != map.keyframe_poses.size())
    throw UsageError("Relocalizer: " + std::to_string(map.descriptors.size()) + " descriptors for " +
                     std::to_string(map.keyframe_poses.size()) + " keyframes");
  impl_->cfg = cfg;
  if (!(impl_->cfg.noise.max_range_m > 0)) impl_->cfg.noise.max_range_m = map.lidar_model.max_range_m;
  impl_->extractor = make_extractor(map.extractor_name, map.lidar_model, map.extractor_params_json);
  impl_->places = std::make_unique<PlaceIndex>(q_vectors(map.descriptors));
  impl_->wifi = std::make_unique<WifiIndex>(map.fingerprints, cfg.wifi);
  impl_->map = std::move(map);
  // The registration target is downsampled once here, not on every query.
  if (impl_->cfg.registration.downsample_map && impl_->cfg.registration.voxel_m > 0) {
    impl_->map.map_cloud = voxel_downsample(impl_->map.map_cloud, impl_->cfg.registration.voxel_m);
    impl_->cfg.registration.downsample_map = false;
  }
}
Relocalizer::~Relocalizer() = default;
Relocalizer::Relocalizer(Relocalizer&&) noexcept = default;
Relocalizer& Relocalizer::operator=(Relocalizer&&) noexcept = default;

const MapData& Relocalizer::map() const { return impl_->map; }
const RelocConfig& Relocalizer::config() const { return impl_->cfg; }
const DescriptorExtractor& Relocalizer::extractor() const { return *impl_->extractor; }

QueryResult Relocalizer::query(const LidarScan& scan, const WifiScan& wifi) const {
  const auto t0 = Clock::now();
  const RangeImage image = impl_->extractor->project(scan);
  const double t_proj = ms_since(t0);
  QueryResult r = query(image, scan.points, wifi);
  r.time_ms.descriptor += t_proj;
  r.time_ms.total += t_proj;
  return r;
}

QueryResult Relocalizer::query(const RangeImage& image, const std::vector<Eigen::Vector3f>& scan_points,
                               const WifiScan& wifi) const {
  const Impl& m = *impl_;
  const RelocConfig& cfg = m.cfg;
  QueryResult r;
  const auto t_all = Clock::now();

  // (A) descriptor, k-d tree top-k.
  auto t0 = Clock::now();
  r.descriptor = m.extractor->extract(image);
  r.time_ms.descriptor = ms_since(t0);
  t0 = Clock::now();
  for (const PlaceMatch& pm : m.places->knn(r.descriptor.q, cfg.report_k))
    r.lidar.push_back({pm.index, m.map.keyframe_poses[pm.index].translation(), pm.distance});
  r.time_ms.lidar_search = ms_since(t0);

  // (B) Wi-Fi top-k through the inverted index.
  t0 = Clock::now();
  for (const WifiMatch& wm : m.wifi->query(wifi, cfg.report_k))
    r.wifi.push_back({wm.fingerprint, m.map.fingerprints[wm.fingerprint].position_map, wm.score, wm.shared_aps});
  r.time_ms.wifi_search = ms_since(t0);

  // (C) evaluation and selection.
  t0 = Clock::now();
  r.noise = lidar_noise_test(image, cfg.noise);
  r.weak = wifi_weak_test(wifi, r.wifi.empty() ? nullptr : &m.map.fingerprints[r.wifi.front().fingerprint], cfg.weak);
  const bool noisy = cfg.use_noise_test && r.noise.noisy;
  const bool weak = cfg.use_weak_test && r.weak.weak;
  r.selection = m.select(r, noisy, weak);
  r.time_ms.selection = ms_since(t0);

  // (D) yaw prior from w, GICP around the best candidate.
  t0 = Clock::now();
  if (!r.selection.candidates.empty() && !m.map.keyframe_poses.empty()) {
    const FusedCandidate& best = r.selection.candidates.front();
    r.has_pose = true;
    r.anchor_keyframe = best.lidar_rank >= 0 ? best.lidar_id : m.nearest_keyframe(best.position_map);
    r.yaw_prior_rad = m.extractor->yaw_between(m.map.descriptors[r.anchor_keyframe], r.descriptor);
    r.T_map_robot_guess =
        m.map.keyframe_poses[r.anchor_keyframe] * Eigen::AngleAxisd(r.yaw_prior_rad, Eigen::Vector3d::UnitZ());
    if (cfg.run_registration && !m.map.map_cloud.empty()) {
      r.registration = register_scan(scan_points, m.map.map_cloud, r.T_map_robot_guess, cfg.registration);
    } else {
      r.registration.T_map_robot = r.T_map_robot_guess;
      r.registration.reason = cfg.run_registration ? "the map has no cloud" : "registration disabled";
    }
  }
  r.time_ms.registration = ms_since(t0);
  r.time_ms.total = ms_since(t_all);
  return r;
}

SelectionResult Relocalizer::reselect(const QueryResult& r, bool lidar_noisy, bool wifi_weak) const {
  return impl_->select(r, lidar_noisy, wifi_weak);
}

std::vector<Eigen::Vector3f> range_image_points(const RangeImage& image, const LidarModel& model) {
  std::vector<Eigen::Vector3f> pts;
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  for (int r = 0; r < image.rows; ++r) {
    const double el = model.ring_elevation_deg(model.rings - 1 - r) * kDeg;
    for (int c = 0; c < image.cols; ++c) {
      const float v = image.at(r, c);
      if (v < 0.0f) continue;
      const double az = (180.0 - 360.0 * (c + 0.5) / image.cols) * kDeg;
      pts.emplace_back(static_cast<float>(v * std::cos(el) * std::cos(az)),
                       static_cast<float>(v * std::cos(el) * std::sin(az)), static_cast<float>(v * std::sin(el)));
    }
  }
  return pts;
}

namespace detail {

nlohmann::json vec3(const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

nlohmann::json query_json(const QueryResult& r, const QueryTruth* gt) {
  using nlohmann::json;
  json j = json::object();
  if (gt) {
    j["index"] = gt->index;
    j["stamp"] = gt->stamp;
    j["scan_file"] = gt->scan_file;
    j["gt_position"] = vec3(gt->T_map_robot.translation());
    j["gt_yaw_deg"] = yaw_deg(gt->T_map_robot);
  }
  auto err = [&](const Eigen::Vector3d& p) { return (p - gt->T_map_robot.translation()).norm(); };
  json lc = json::array();
  for (const auto& c : r.lidar) {
    json e = {{"keyframe", c.keyframe}, {"position", vec3(c.position_map)}, {"score", -c.distance}};
    if (gt) e["error_m"] = err(c.position_map);
    lc.push_back(e);
  }
  j["lidar_candidates"] = lc;
  json wc = json::array();
  for (const auto& c : r.wifi) {
    json e = {{"fingerprint", c.fingerprint},
              {"position", vec3(c.position_map)},
              {"score", c.score},
              {"shared_aps", c.shared_aps}};
    if (gt) e["error_m"] = err(c.position_map);
    wc.push_back(e);
  }
  j["wifi_candidates"] = wc;
  json f = json::object();
  if (!r.selection.candidates.empty()) {
    const Eigen::Vector3d p = r.selection.candidates.front().position_map;
    f["position"] = vec3(p);
    if (gt) {
      f["error_m"] = err(p);
      f["correct"] = err(p) <= gt->correct_radius_m;
    }
  } else {
    f["position"] = nullptr;
    if (gt) {
      f["error_m"] = nullptr;
      f["correct"] = false;
    }
  }
  f["branch"] = branch_name(r.selection.branch);
  f["reason"] = r.selection.reason;
  f["noise_variance"] = r.noise.variance;
  f["lidar_noisy"] = r.noise.noisy;
  f["wifi_weak"] = r.weak.weak;
  f["wifi_weak_reason"] = r.weak.reason;
  json fc = json::array();
  for (const auto& c : r.selection.candidates) {
    json e = {{"position", vec3(c.position_map)}, {"lidar_rank", c.lidar_rank}, {"wifi_rank", c.wifi_rank}};
    if (gt) e["error_m"] = err(c.position_map);
    fc.push_back(e);
  }
  f["candidates"] = fc;
  j["fused"] = f;
  json reg = json::object();
  json T = json::array();
  const Eigen::Matrix4d M = r.registration.T_map_robot.matrix();
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b) T.push_back(M(a, b));
  reg["T_map_robot"] = r.has_pose ? T : json(nullptr);
  reg["attempted"] = r.registration.attempted;
  reg["converged"] = r.registration.converged;
  reg["fitness"] = r.registration.fitness_m2;
  reg["iterations"] = r.registration.iterations;
  reg["anchor_keyframe"] = r.anchor_keyframe;
  reg["yaw_prior_deg"] = r.yaw_prior_rad * 180.0 / 3.14159265358979323846;
  reg["reason"] = r.registration.reason;
  if (gt && r.has_pose) {
    reg["translation_error_m"] = (r.registration.T_map_robot.translation() - gt->T_map_robot.translation()).norm();
    reg["yaw_error_deg"] = yaw_error_deg(gt->T_map_robot, r.registration.T_map_robot);
  }
  j["registration"] = reg;
  j["time_ms"] = r.time_ms.total;
  j["stage_time_ms"] = {{"descriptor", r.time_ms.descriptor},
                        {"lidar_search", r.time_ms.lidar_search},
                        {"wifi_search", r.time_ms.wifi_search},
                        {"selection", r.time_ms.selection},
                        {"registration", r.time_ms.registration}};
  return j;
}

double yaw_deg(const Eigen::Isometry3d& T) {
  const Eigen::Vector3d x = T.linear().col(0);
  return std::atan2(x.y(), x.x()) * 180.0 / 3.14159265358979323846;
}

double yaw_error_deg(const Eigen::Isometry3d& T_gt, const Eigen::Isometry3d& T_est) {
  double d = yaw_deg(T_est) - yaw_deg(T_gt);
  while (d > 180.0) d -= 360.0;
  while (d < -180.0) d += 360.0;
  return std::abs(d);
}

}  // namespace detail

std::string query_to_json(const QueryResult& r, int indent) { return detail::query_json(r, nullptr).dump(indent); }

}  // namespace radiomap::reloc
