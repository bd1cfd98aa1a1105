// The Store overloads of the views: read what a view needs from a map store, then draw from plain data.
#include <filesystem>
#include <map>
#include <set>

#include "radiomap/error.hpp"
#include "radiomap/maps/store.hpp"
#include "radiomap/render/views.hpp"

namespace radiomap::render {

SiteData site_from_store(const maps::Store& store, bool free_space, bool cloud, FreeSpaceSource source,
                         const FreeSpaceConfig& config) {
  SiteData site;
  std::filesystem::path dir(store.dir());
  if (dir.filename().empty()) dir = dir.parent_path();
  site.name = dir.filename().string();
  site.trajectory = store.trajectory();
  site.fingerprints = store.fingerprints();
  // Sessions of the survey, and the sessions each AP was heard in (an AP heard in fewer was not always on).
  std::set<std::uint32_t> sessions;
  std::map<Mac, std::set<std::uint32_t>> heard_in;
  for (const auto& f : site.fingerprints) {
    sessions.insert(f.session);
    for (const auto& r : f.readings) heard_in[r.mac].insert(f.session);
  }
  for (const auto& ap : store.aps()) {
    if (!ap.position_valid) continue;
    ApMarker m;
    m.mac = ap.mac;
    m.label = (ap.ssid.empty() ? std::string("<hidden>") : ap.ssid) + " " + format_mac(ap.mac);
    m.position_map = ap.position_map;
    m.sigma_m = ap.position_sigma_m;
    if (sessions.size() > 1) {
      const std::size_t k = heard_in[ap.mac].size();
      m.temporary = k < sessions.size();
      m.sessions_heard = std::to_string(k) + " of " + std::to_string(sessions.size()) + " sessions";
    }
    site.aps.push_back(m);
  }
  bool has_octomap = false, has_cloud = false;
  for (const auto& l : store.layers()) {
    has_octomap |= l.name == "octomap";
    has_cloud |= l.name == "map_cloud";
  }
  const bool use_octomap =
      free_space && (source == FreeSpaceSource::Octomap || (source == FreeSpaceSource::Auto && has_octomap));
  if (source == FreeSpaceSource::Octomap && !has_octomap)
    throw InputError(store.dir(), 0, "layers", "the store has no octomap layer (use --free-space cloud)");
  const bool cloud_obstacles = use_octomap && config.cloud_obstacles && has_cloud;
  std::vector<Eigen::Vector3f> map_cloud;
  if (cloud || (free_space && !use_octomap) || cloud_obstacles) map_cloud = store.load_map_cloud();
  if (use_octomap) {
    site.free_space = free_space_from_octomap(store.octomap_path(), site.trajectory, config);
    if (cloud_obstacles) {
      // The OctoMap clears glass (most beams pass through it); its few returns in the map cloud are walls.
      add_cloud_obstacles(site.free_space, map_cloud, site.trajectory, config);
      site.free_space.source = "octomap+map_cloud";
    }
  } else if (free_space) {
    site.free_space = free_space_from_cloud(map_cloud, site.trajectory, config);
  }
  if (cloud || (free_space && !use_octomap)) site.map_cloud = std::move(map_cloud);
  if (free_space && config.reachable_only) keep_reachable_free_space(site.free_space, site.trajectory);
  return site;
}

ViewResult render_heatmap(const maps::Store& store, const HeatmapOptions& o, const std::string& png_path) {
  return render_heatmap(site_from_store(store, true, o.style.draw_cloud, o.free_space, o.free_space_config), o,
                        png_path);
}

ViewResult render_coverage_gaps(const maps::Store& store, const GapOptions& o, const std::string& png_path) {
  return render_coverage_gaps(site_from_store(store, true, o.style.draw_cloud, o.free_space, o.free_space_config), o,
                              png_path);
}

ViewResult render_3d_view(const maps::Store& store, const View3DOptions& o, const std::string& png_path) {
  FreeSpaceConfig fc;
  fc.resolution_m = o.rssi_resolution_m;
  return render_3d_view(site_from_store(store, o.color == ColorBy::Rssi, true, FreeSpaceSource::Auto, fc), o, png_path);
}

ViewResult render_query_overlay(const maps::Store& store, const std::string& query_json, const std::string& png_path,
                                const OverlayOptions& o) {
  return render_query_overlay(site_from_store(store, true, o.style.draw_cloud), query_json, png_path, o);
}

ViewResult render_eval_trajectory(const maps::Store& store, const std::string& eval_json, const std::string& png_path,
                                  const OverlayOptions& o) {
  return render_eval_trajectory(site_from_store(store, true, o.style.draw_cloud), eval_json, png_path, o);
}

ViewResult render_channel_chart(const maps::Store& store, const std::string& png_path) {
  SiteData site;
  site.name = std::filesystem::path(store.dir()).filename().string();
  site.fingerprints = store.fingerprints();
  return render_channel_chart(site, png_path);
}

ViewResult render_correlation_matrix(const maps::Store& store, const WifiScan& query, std::size_t fingerprint_index,
                                     const CorrelationOptions& o, const std::string& png_path) {
  const auto& fps = store.fingerprints();
  if (fingerprint_index >= fps.size())
    throw UsageError("correlation: fingerprint " + std::to_string(fingerprint_index) + " out of range (the store has " +
                     std::to_string(fps.size()) + ")");
  return render_correlation_matrix(query, fps[fingerprint_index], o, png_path);
}

}  // namespace radiomap::render
