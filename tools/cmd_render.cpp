// radiomap render <kind>: off-screen views of a store (argument parsing only; radiomap::render draws).
#include <cstdio>
#include <memory>

#include "cli.hpp"
#include "radiomap/error.hpp"
#include "radiomap/io/esp32_log.hpp"
#include "radiomap/maps/store.hpp"
#include "radiomap/render/views.hpp"

namespace radiomap::cli {
namespace {

using namespace radiomap::render;

struct Common {
  std::string store, out, title;
};

struct RadioArgs {
  std::string method = "idw";
  double reach_m = InterpolationConfig{}.max_distance_m;
  double idw_power = InterpolationConfig{}.idw_power;
  double gp_length_m = InterpolationConfig{}.gp_length_scale_m;
  double gp_sigma_db = InterpolationConfig{}.gp_signal_sigma_db;
  double gp_noise_db = InterpolationConfig{}.gp_noise_sigma_db;
  double missing_dbm = InterpolationConfig{}.missing_rssi_dbm;
  double resolution_m = FreeSpaceConfig{}.resolution_m;
  std::string free_space = "auto";
  bool all_free_space = false;
  bool no_cache = false;
  std::size_t min_heard = 1;

  void add(CLI::App* s) {
    s->add_option("--method", method, "Interpolation: idw (inverse-distance weighting) or gp (Gaussian process)")
        ->check(CLI::IsMember({"idw", "gp"}))
        ->capture_default_str();
    s->add_option("--resolution", resolution_m, "Cell size of the free-space grid and the heatmap [m/px]")
        ->capture_default_str();
    s->add_option("--reach", reach_m, "Geodesic reach of one fingerprint through free space [m]")
        ->capture_default_str();
    s->add_option("--idw-power", idw_power, "IDW exponent p")->capture_default_str();
    s->add_option("--gp-length", gp_length_m, "GP squared-exponential length scale [m]")->capture_default_str();
    s->add_option("--gp-sigma", gp_sigma_db, "GP signal standard deviation [dB]")->capture_default_str();
    s->add_option("--gp-noise", gp_noise_db, "GP noise standard deviation [dB]")->capture_default_str();
    s->add_option("--missing", missing_dbm, "RSSI assumed where a fingerprint did not hear an AP [dBm]")
        ->capture_default_str();
    s->add_option("--free-space", free_space, "Free space from: auto (OctoMap when the store has one), octomap, cloud")
        ->check(CLI::IsMember({"auto", "octomap", "cloud"}))
        ->capture_default_str();
    s->add_flag("--all-free-space", all_free_space,
                "Keep free space the survey cannot reach (seen through glass) and, with the OctoMap, do not take the "
                "map cloud's returns as walls");
    s->add_flag("--no-cache", no_cache,
                "Compute the free-space grid even when the store's cache (STORE/cache) holds it, and do not cache it");
    s->add_option("--min-heard", min_heard, "strongest/second/count: ignore APs heard in fewer fingerprints")
        ->capture_default_str();
  }
  InterpolationConfig interpolation() const {
    InterpolationConfig c;
    c.method = interpolation_method_from_string(method);
    c.max_distance_m = reach_m;
    c.idw_power = idw_power;
    c.gp_length_scale_m = gp_length_m;
    c.gp_signal_sigma_db = gp_sigma_db;
    c.gp_noise_sigma_db = gp_noise_db;
    c.missing_rssi_dbm = missing_dbm;
    return c;
  }
  FreeSpaceSource source() const {
    return free_space == "octomap" ? FreeSpaceSource::Octomap
                                   : (free_space == "cloud" ? FreeSpaceSource::MapCloud : FreeSpaceSource::Auto);
  }
  FreeSpaceConfig free_space_config() const {
    FreeSpaceConfig c;
    c.resolution_m = resolution_m;
    c.cloud_obstacles = !all_free_space;
    c.reachable_only = !all_free_space;
    return c;
  }
};

// "voice" = -67 dBm, "data" = -75 dBm, or a number.
double parse_threshold(const std::string& s, const std::string& option) {
  if (s == "voice") return -67.0;
  if (s == "data") return -75.0;
  try {
    std::size_t used = 0;
    const double v = std::stod(s, &used);
    if (used == s.size()) return v;
  } catch (const std::exception&) {
  }
  throw UsageError(option + " '" + s + "': expected a number of dBm, voice (-67) or data (-75)");
}

/// The look of a top-down map, apart from its computing cell.
struct StyleArgs {
  double px_per_m = 0.0;
  int width = 0;
  bool no_trajectory = false, no_fingerprints = false, no_aps = false;
  void add(CLI::App* s, bool survey = true) {
    s->add_option("--px-per-m", px_per_m,
                  "Output scale [px per metre] (default: 16 px/m, the map's longer side within 720..4096 px); "
                  "independent of --resolution, the computing cell");
    s->add_option("--width", width, "Output image width [px] (overrides --px-per-m)");
    if (survey) {
      s->add_flag("--no-trajectory", no_trajectory, "Do not draw the survey trajectory");
      s->add_flag("--no-fingerprints", no_fingerprints, "Do not draw the fingerprints (Wi-Fi scan positions)");
    }
    s->add_flag("--no-aps", no_aps, "Do not draw the AP icons and labels");
  }
  void apply(MapStyle& st) const {
    if (px_per_m < 0) throw UsageError("--px-per-m must be > 0");
    if (width < 0) throw UsageError("--width must be > 0");
    st.px_per_m = px_per_m;
    st.width_px = width;
    st.draw_trajectory = !no_trajectory;
    st.draw_fingerprints = !no_fingerprints;
    st.draw_aps = !no_aps;
  }
};

void add_store_out(CLI::App* s, Common& c) {
  s->add_option("store", c.store, "The map store directory")->required();
  s->add_option("--out", c.out, "Output image (.png); the sidecar JSON is written beside it")->required();
  s->add_option("--title", c.title, "Title (default: names the kind and the site)");
}

void report(const ViewResult& r, bool quiet = true) {
  std::printf("%s: %s (%dx%d), sidecar %s\n", r.kind.c_str(), r.png_path.c_str(), r.width, r.height,
              r.sidecar_path.c_str());
  if (!quiet && r.free_space_cache.rfind("not stored", 0) == 0)
    std::fprintf(stderr, "note: the free-space grid was computed and %s\n", r.free_space_cache.c_str());
}

void register_heatmap(CLI::App* render, Registry& reg) {
  auto* s = render->add_subcommand(
      "heatmap",
      "Radio heatmap over the map's top-down free space (walls dark, unmapped white, trajectory and fingerprints "
      "drawn): RSSI of one AP (--ap MAC|SSID), the strongest AP (default), the second strongest (roaming), the "
      "number of APs at or above --threshold, a coverage mask at --threshold, or the co-channel overlap (--mode "
      "cochannel: APs on 2.4 GHz channels overlapping the strongest one's). Interpolation never crosses walls "
      "or leaves the mapped free space (geodesic reach). Example: radiomap render heatmap site.store --mode coverage "
      "--threshold voice --out cov.png");
  auto c = std::make_shared<Common>();
  auto r = std::make_shared<RadioArgs>();
  auto mode = std::make_shared<std::string>("strongest");
  auto ap = std::make_shared<std::string>();
  auto thr = std::make_shared<std::string>("-67");
  auto range = std::make_shared<std::vector<double>>(std::vector<double>{-95, -35});
  add_store_out(s, *c);
  s->add_option("--mode", *mode,
                "strongest, second, count, coverage, cochannel (APs at or above --threshold on 2.4 GHz channels "
                "overlapping the strongest 2.4 GHz AP's; try --threshold -82, 802.11's CCA level) or ap")
      ->check(CLI::IsMember({"strongest", "second", "count", "coverage", "cochannel", "ap"}))
      ->capture_default_str();
  s->add_option("--ap", *ap, "One AP by MAC (aa:bb:cc:dd:ee:ff) or SSID (its strongest MAC); implies --mode ap");
  s->add_option("--threshold", *thr, "count/coverage level [dBm]: a number, voice (-67) or data (-75)")
      ->capture_default_str();
  s->add_option("--color-range", *range, "Colour scale of RSSI layers: MIN MAX [dBm]")->expected(2);
  auto scale = std::make_shared<std::string>("continuous");
  auto levels = std::make_shared<std::vector<double>>(std::vector<double>{-67, -75});
  s->add_option("--scale", *scale,
                "RSSI colours: continuous (viridis, -67/-75 marked on the bar) or requirement (good >= -67 dBm "
                "bluish green, fair to -75 orange, poor below vermillion, grey = not measured)")
      ->check(CLI::IsMember({"continuous", "requirement"}))
      ->capture_default_str();
  s->add_option("--levels", *levels, "--scale requirement: GOOD FAIR thresholds [dBm]")->expected(2);
  auto st = std::make_shared<StyleArgs>();
  st->add(s);
  r->add(s);
  reg.add(s, [c, r, mode, ap, thr, range, scale, levels, st, &reg]() {
    HeatmapOptions o;
    o.layer.mode = ap->empty() ? heatmap_mode_from_string(*mode) : HeatmapMode::Ap;
    o.layer.ap = *ap;
    if (o.layer.mode == HeatmapMode::Ap && ap->empty()) throw UsageError("--mode ap needs --ap MAC|SSID");
    o.layer.threshold_dbm = parse_threshold(*thr, "--threshold");
    o.layer.min_times_heard = r->min_heard;
    o.layer.interpolation = r->interpolation();
    o.free_space = r->source();
    o.free_space_config = r->free_space_config();
    o.cache_free_space = !r->no_cache;
    o.color_min_dbm = (*range)[0];
    o.color_max_dbm = (*range)[1];
    o.scale = rssi_scale_from_string(*scale);
    o.good_dbm = (*levels)[0];
    o.fair_dbm = (*levels)[1];
    st->apply(o.style);
    o.style.title = c->title;
    report(render_heatmap(maps::Store::open(c->store), o, c->out), reg.quiet);
    return kOk;
  });
}

void register_gaps(CLI::App* render, Registry& reg) {
  auto* s = render->add_subcommand(
      "gaps",
      "Coverage gaps: free space farther than --max-distance from any fingerprint, or whose strongest RSSI is "
      "below --min-rssi, or heard by fewer than --min-aps APs at --count-rssi. Drawn, and listed in the sidecar "
      "(area m^2, centroid, bounding box), largest first.");
  auto c = std::make_shared<Common>();
  auto r = std::make_shared<RadioArgs>();
  auto g = std::make_shared<GapConfig>();
  auto min_rssi = std::make_shared<std::string>("-75");
  add_store_out(s, *c);
  s->add_option("--max-distance", g->max_fingerprint_distance_m,
                "[m] geodesic distance to the nearest fingerprint (0 = off)")
      ->capture_default_str();
  s->add_option("--min-rssi", *min_rssi, "[dBm] strongest-AP level: a number, voice, data, or off")
      ->capture_default_str();
  s->add_option("--min-aps", g->min_aps, "Fewest APs a cell must hear at --count-rssi (0 = off)")
      ->capture_default_str();
  s->add_option("--count-rssi", g->count_rssi_dbm, "[dBm] level an AP must reach to count for --min-aps")
      ->capture_default_str();
  s->add_option("--min-area", g->min_area_m2, "[m^2] smaller gaps are not listed")->capture_default_str();
  auto st = std::make_shared<StyleArgs>();
  st->add(s);
  r->add(s);
  reg.add(s, [c, r, g, min_rssi, st, &reg]() {
    GapOptions o;
    o.gaps = *g;
    o.gaps.min_rssi_dbm = *min_rssi == "off" ? NAN : parse_threshold(*min_rssi, "--min-rssi");
    o.gaps.radio.interpolation = r->interpolation();
    o.gaps.radio.min_times_heard = r->min_heard;
    o.free_space = r->source();
    o.free_space_config = r->free_space_config();
    o.cache_free_space = !r->no_cache;
    st->apply(o.style);
    o.style.title = c->title;
    report(render_coverage_gaps(maps::Store::open(c->store), o, c->out), reg.quiet);
    return kOk;
  });
}

void register_view3d(CLI::App* render, Registry& reg) {
  auto* s = render->add_subcommand(
      "view3d",
      "3D view (VTK, off-screen): the map cloud coloured by height or by RSSI (--ap, or the strongest AP), the "
      "trajectory coloured by the strongest RSSI, estimated AP positions (fixed vermillion, temporary orange) with "
      "labels that never overlap, metric axes, colour "
      "bar and an axis marker. Camera presets: top, oblique, follow (behind the robot at --follow-at).");
  auto c = std::make_shared<Common>();
  auto o = std::make_shared<View3DOptions>();
  auto preset = std::make_shared<std::string>("oblique");
  auto color = std::make_shared<std::string>("height");
  auto size = std::make_shared<std::string>("1280x720");
  add_store_out(s, *c);
  s->add_option("--preset", *preset, "top, oblique or follow")
      ->check(CLI::IsMember({"top", "oblique", "follow"}))
      ->capture_default_str();
  s->add_option("--color", *color, "height or rssi")->check(CLI::IsMember({"height", "rssi"}))->capture_default_str();
  s->add_option("--ap", o->ap, "--color rssi: one AP by MAC or SSID (default: the strongest AP at each point)");
  s->add_option("--size", *size, "Image size WxH [px]")->capture_default_str();
  s->add_option("--follow-at", o->follow_at, "follow: position on the trajectory, 0 (start) .. 1 (end)")
      ->capture_default_str();
  s->add_option("--point-size", o->point_size_px, "Point size [px]")->capture_default_str();
  reg.add(s, [c, o, preset, color, size]() {
    View3DOptions v = *o;
    v.preset = camera_preset_from_string(*preset);
    v.color = color_by_from_string(*color);
    const auto x = size->find('x');
    try {
      if (x == std::string::npos) throw std::invalid_argument("x");
      v.width = std::stoi(size->substr(0, x));
      v.height = std::stoi(size->substr(x + 1));
    } catch (const std::exception&) {
      throw UsageError("--size '" + *size + "': expected WxH, e.g. 1920x1080");
    }
    v.title = c->title;
    report(render_3d_view(maps::Store::open(c->store), v, c->out));
    return kOk;
  });
}

void register_overlay(CLI::App* render, Registry& reg) {
  auto* s = render->add_subcommand(
      "overlay",
      "Relocalization of one query over the map: ground truth (with the 3 m circle), LiDAR top-k, Wi-Fi top-k, the "
      "fused choice and the query scan registered by T_map_robot. --query-json is one element of eval.json "
      "\"queries\" or the output of `radiomap query --json`.");
  auto c = std::make_shared<Common>();
  auto q = std::make_shared<std::string>();
  auto o = std::make_shared<OverlayOptions>();
  add_store_out(s, *c);
  s->add_option("--query-json", *q, "The query document (file)")->required();
  s->add_option("--top-k", o->top_k, "Candidates drawn per branch")->capture_default_str();
  s->add_option("--margin", o->margin_m, "[m] view around the drawn items (0 = the whole site)")->capture_default_str();
  auto st = std::make_shared<StyleArgs>();
  st->add(s, false);
  reg.add(s, [c, q, o, st]() {
    OverlayOptions v = *o;
    st->apply(v.style);
    v.style.title = c->title;
    report(render_query_overlay(maps::Store::open(c->store), *q, c->out, v));
    return kOk;
  });
}

void register_trajectory(CLI::App* render, Registry& reg) {
  auto* s = render->add_subcommand(
      "trajectory",
      "A whole evaluation over the map: each query at its ground truth, a green circle when the fused top-1 is "
      "correct (within the radius), a vermillion X when wrong (the paper's trajectory figure); or, with --color-by "
      "error, the query trajectory coloured by the error of the estimate.");
  auto c = std::make_shared<Common>();
  auto e = std::make_shared<std::string>();
  add_store_out(s, *c);
  s->add_option("--eval-json", *e, "eval.json written by `radiomap eval`")->required();
  auto colour = std::make_shared<std::string>("correct");
  s->add_option("--color-by", *colour,
                "correct (green circle / vermillion X: fused top-1 within the radius) or error (the estimate's "
                "error on a 0..radius colour scale, as evo_ape)")
      ->check(CLI::IsMember({"correct", "error"}))
      ->capture_default_str();
  auto st = std::make_shared<StyleArgs>();
  st->add(s, false);
  reg.add(s, [c, e, colour, st]() {
    OverlayOptions v;
    st->apply(v.style);
    v.colour_by = trajectory_colour_from_string(*colour);
    v.style.title = c->title;
    report(render_eval_trajectory(maps::Store::open(c->store), *e, c->out, v));
    return kOk;
  });
}

void register_chart(CLI::App* render, Registry& reg, const std::string& name, const std::string& help, bool recall) {
  auto* s = render->add_subcommand(name, help);
  auto e = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  s->add_option("--eval-json", *e, "eval.json written by `radiomap eval`")->required();
  s->add_option("--out", *out, "Output image (.png); the sidecar JSON is written beside it")->required();
  reg.add(s, [e, out, recall]() {
    report(recall ? render_recall_chart(*e, *out) : render_error_chart(*e, *out));
    return kOk;
  });
}

void register_channels(CLI::App* render, Registry& reg) {
  auto* s = render->add_subcommand(
      "channels",
      "Wi-Fi channel usage: APs per 2.4 GHz channel (with each AP's 22 MHz span, so overlaps show) and per "
      "5 GHz channel in use");
  auto c = std::make_shared<Common>();
  add_store_out(s, *c);
  reg.add(s, [c]() {
    report(render_channel_chart(maps::Store::open(c->store), c->out));
    return kOk;
  });
}

void register_correlation(CLI::App* render, Registry& reg) {
  auto* s = render->add_subcommand(
      "correlation",
      "The paper's Wi-Fi correlation matrix C_ij = log2(-S_t,i - S_k,j) (equal MACs, else 0) between one query "
      "scan of an ESP32 log and a store fingerprint (default: the fingerprint with the largest H = sum C_ij).");
  auto c = std::make_shared<Common>();
  auto wifi = std::make_shared<std::string>();
  auto scan = std::make_shared<std::size_t>(0);
  auto fp = std::make_shared<long>(-1);
  auto o = std::make_shared<CorrelationOptions>();
  add_store_out(s, *c);
  s->add_option("--wifi", *wifi, "ESP32 log holding the query scan")->required();
  s->add_option("--scan", *scan, "Index of the query scan in the log")->capture_default_str();
  s->add_option("--fingerprint", *fp, "Store fingerprint index (default: the best-matching one)");
  s->add_option("--max-aps", o->max_aps, "Strongest APs kept per scan")->capture_default_str();
  reg.add(s, [c, wifi, scan, fp, o]() {
    const auto scans = io::read_esp32_log(*wifi);
    if (*scan >= scans.size())
      throw UsageError("--scan " + std::to_string(*scan) + ": the log has " + std::to_string(scans.size()) + " scans");
    const auto store = maps::Store::open(c->store);
    const std::size_t k = *fp >= 0 ? static_cast<std::size_t>(*fp)
                                   : best_correlated_fingerprint(scans[*scan], store.fingerprints(), o->max_aps);
    CorrelationOptions v = *o;
    v.title = c->title;
    report(render_correlation_matrix(store, scans[*scan], k, v, c->out));
    return kOk;
  });
}

}  // namespace

void register_render(CLI::App& app, Registry& reg) {
  auto* render = app.add_subcommand(
      "render",
      "Off-screen views (PNG + sidecar JSON, byte-identical for the same inputs; no X server): heatmap, gaps, "
      "view3d, overlay, trajectory, recall, errors, channels, correlation. 'radiomap render <kind> --help' for "
      "each.");
  render->require_subcommand(1);
  register_heatmap(render, reg);
  register_gaps(render, reg);
  register_view3d(render, reg);
  register_overlay(render, reg);
  register_trajectory(render, reg);
  register_chart(render, reg, "recall", "recall@N curves (N = 1..25) of the LiDAR, Wi-Fi and fused modes", true);
  register_chart(render, reg, "errors",
                 "Mean distance to the ground truth per candidate rank with min/max bars, for the three modes", false);
  register_channels(render, reg);
  register_correlation(render, reg);
}

}  // namespace radiomap::cli
