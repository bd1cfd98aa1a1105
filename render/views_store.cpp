// The Store overloads of the views: read what a view needs from a map store, then draw from plain data.
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>

#include "radiomap/error.hpp"
#include "radiomap/maps/store.hpp"
#include "radiomap/maps/store_cache.hpp"
#include "radiomap/render/views.hpp"

namespace radiomap::render {

namespace {

// Everything the store's free-space grid is computed from: the computation's version, the source, the SHA-256 of
// each layer read (as the manifest records them) and every FreeSpaceConfig field (exact decimal round trip).
std::string free_space_key(const maps::Store& store, bool use_octomap, bool cloud_obstacles, const FreeSpaceConfig& c) {
  char num[64];
  auto f = [&](const char* name, double v) {
    std::snprintf(num, sizeof(num), "%.17g", v);
    return std::string(name) + "=" + num + "\n";
  };
  std::string key = "free_space " + std::to_string(radio::kFreeSpaceVersion) + "\n";
  key +=
      std::string("source ") + (use_octomap ? (cloud_obstacles ? "octomap+map_cloud" : "octomap") : "map_cloud") + "\n";
  for (const auto& l : store.layers())
    if ((l.name == "octomap" && use_octomap) || (l.name == "map_cloud" && (!use_octomap || cloud_obstacles)) ||
        l.name.rfind("trajectory/", 0) == 0)
      key += "layer " + l.name + " " + l.sha256 + "\n";
  key += f("resolution_m", c.resolution_m) + f("band_below_m", c.band_below_m) + f("band_above_m", c.band_above_m) +
         f("margin_m", c.margin_m) + f("max_range_m", c.max_range_m) + f("rays", c.rays) +
         f("pose_step_m", c.pose_step_m) + f("occupied_dilation", c.occupied_dilation) +
         f("cloud_obstacles", c.cloud_obstacles) + f("cloud_obstacle_dilation", c.cloud_obstacle_dilation) +
         f("reachable_only", c.reachable_only);
  return key;
}

}  // namespace

SiteData site_from_store(const maps::Store& store, bool free_space, bool cloud, FreeSpaceSource source,
                         const FreeSpaceConfig& config, bool use_cache) {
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

  // The free-space grid: from the store's cache when it holds one for exactly these layers and parameters.
  std::string key;
  bool cached = false;
  if (free_space && use_cache && (use_octomap || has_cloud)) {
    key = free_space_key(store, use_octomap, cloud_obstacles, config);
    if (const auto bytes = maps::read_store_cache(store, "free_space", key)) {
      try {
        site.free_space = radio::decode_free_space(*bytes, maps::store_cache_path(store, "free_space", key));
        cached = true;
        site.free_space_cache = "hit";
      } catch (const InputError&) {
        // checksummed but not a grid (another radiomap's format): computed again below and overwritten
      }
    }
  } else if (free_space) {
    site.free_space_cache = "off";
  }
  const bool compute = free_space && !cached;
  // A store without a map (Wi-Fi only): the surveyed area around its fingerprints, no walls, no cloud to draw.
  const bool survey = !has_octomap && !has_cloud && source == FreeSpaceSource::Auto;
  std::vector<Eigen::Vector3f> map_cloud;
  if (!survey && (cloud || (compute && !use_octomap) || (compute && cloud_obstacles)))
    map_cloud = store.load_map_cloud();
  if (compute && survey) {
    std::vector<Eigen::Vector3d> points;
    for (const auto& f : site.fingerprints) points.push_back(f.position_map);
    if (points.empty())
      throw InputError(store.dir(), 0, "layers", "the store has no map and no fingerprint: nothing to draw on");
    site.free_space = radio::free_space_from_survey(points, config);  // never cached (free_space_cache "off")
  } else if (compute && use_octomap) {
    site.free_space = free_space_from_octomap(store.octomap_path(), site.trajectory, config);
    if (cloud_obstacles) {
      // The OctoMap clears glass (most beams pass through it); its few returns in the map cloud are walls.
      add_cloud_obstacles(site.free_space, map_cloud, site.trajectory, config);
      site.free_space.source = "octomap+map_cloud";
    }
  } else if (compute) {
    site.free_space = free_space_from_cloud(map_cloud, site.trajectory, config);
  }
  if (compute && config.reachable_only && !survey) keep_reachable_free_space(site.free_space, site.trajectory);
  if (compute && !key.empty()) {
    const std::string why =
        maps::write_store_cache(store, "free_space", key, radio::encode_free_space(site.free_space));
    site.free_space_cache = why.empty() ? "stored" : "not stored: " + why;
  }
  if (cloud) site.map_cloud = std::move(map_cloud);
  return site;
}

ViewResult render_heatmap(const maps::Store& store, const HeatmapOptions& o, const std::string& png_path) {
  const SiteData site =
      site_from_store(store, true, o.style.draw_cloud, o.free_space, o.free_space_config, o.cache_free_space);
  ViewResult r = render_heatmap(site, o, png_path);
  r.free_space_cache = site.free_space_cache;
  return r;
}

ViewResult render_coverage_gaps(const maps::Store& store, const GapOptions& o, const std::string& png_path) {
  const SiteData site =
      site_from_store(store, true, o.style.draw_cloud, o.free_space, o.free_space_config, o.cache_free_space);
  ViewResult r = render_coverage_gaps(site, o, png_path);
  r.free_space_cache = site.free_space_cache;
  return r;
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
