// The store binding: a maps::Store as the engine's plain map data.
#include "radiomap/eval/store_binding.hpp"

#include "radiomap/descriptor.hpp"
#include "radiomap/maps/store.hpp"

namespace radiomap::eval {

reloc::MapData map_data_from_store(const maps::Store& store, const std::string& extractor_name,
                                   const std::string& extractor_params_json, const BindOptions& options) {
  reloc::MapData m;
  m.lidar_model = store.lidar_model();
  m.extractor_name = store.extractor_name();
  m.extractor_params_json = store.extractor_params_json();
  for (const auto& k : store.keyframes()) {
    m.keyframe_poses.push_back(k.T_map_robot);
    m.keyframe_stamps.push_back(k.stamp);
  }
  m.descriptors = store.descriptors();
  m.fingerprints = store.fingerprints();
  bool has_cloud = false;
  for (const auto& l : store.layers()) has_cloud = has_cloud || l.name == "map_cloud";
  if (options.stamped_map_cloud) {
    for (std::size_t i = 0; i < store.keyframes().size(); ++i) {
      const Eigen::Isometry3f T = store.keyframes()[i].T_map_robot.cast<float>();
      for (const auto& p : store.load_keyframe_cloud(i).points) {
        m.map_cloud.push_back(T * p);
        m.map_cloud_stamps.push_back(store.keyframes()[i].stamp);
      }
    }
  } else if (has_cloud) {
    m.map_cloud = store.load_map_cloud();
  }
  if (m.extractor_name.empty()) m.extractor_name = "fourier";
  const auto stored =
      m.descriptors.empty() ? nullptr : make_extractor(m.extractor_name, m.lidar_model, m.extractor_params_json);
  bool recompute = false;
  if (!extractor_name.empty()) {
    m.extractor_name = extractor_name;
    m.extractor_params_json = extractor_params_json;
    recompute = true;
  }
  if (!recompute && m.descriptors.empty()) return m;
  const auto ex = make_extractor(m.extractor_name, m.lidar_model, m.extractor_params_json);
  // The store's own extractor named again (same name, same parameters): its descriptors are the ones it would make.
  if (recompute && stored && ex->name() == stored->name() && ex->params_json() == stored->params_json())
    recompute = false;
  // A two-stage extractor's codes (fourier's profiles, Scan Context's matrices) come from the descriptor_codes layer;
  // a store without it (built before the layer existed, or extended from such a store) has the keyframe clouds,
  // the scans the build extracted from, so extracting them again gives the build's descriptors with their codes.
  if (ex->rerank_candidates() > 0)
    for (const auto& d : m.descriptors) recompute = recompute || d.code.empty();
  if (recompute) {
    m.extractor_params_json = ex->params_json();
    for (std::size_t i = 0; i < m.descriptors.size(); ++i) m.descriptors[i] = ex->extract(store.load_keyframe_cloud(i));
  }
  return m;
}

}  // namespace radiomap::eval
