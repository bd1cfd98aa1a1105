// radiomap query: relocalize one LiDAR scan + one Wi-Fi scan against a store (argument parsing only).
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <memory>
#include <string>

#include "cli.hpp"
#include "engine_options.hpp"
#include "radiomap/angles.hpp"
#include "radiomap/error.hpp"
#include "radiomap/eval/eval_json.hpp"
#include "radiomap/eval/store_binding.hpp"
#include "radiomap/io/cloud.hpp"
#include "radiomap/io/esp32_log.hpp"
#include "radiomap/maps/store.hpp"
#include "radiomap/reloc/relocalizer.hpp"
#include "wifi_options.hpp"

namespace radiomap::cli {
namespace {

/// "map radio 3.0 dB off (x0.95)", or "no map radio near" where the term had nothing to compare.
std::string local_radio_text(const reloc::VerificationResult::Entry& e) {
  if (!e.local_radio_db) return "no map radio near";
  char buf[64];
  std::snprintf(buf, sizeof buf, "map radio %.1f dB off (x%.2f)", *e.local_radio_db, e.local_radio_factor);
  return buf;
}

/// Appends "stamp x y z qx qy qz qw" (io::write_tum's format) with one write(2) on an O_APPEND descriptor, so that
/// concurrent queries appending to one file never interleave inside a line.
void append_tum_line(const std::string& path, double stamp, const Eigen::Isometry3d& T) {
  const Eigen::Quaterniond q(T.rotation());
  const Eigen::Vector3d p = T.translation();
  char line[256];
  const int n = std::snprintf(line, sizeof line, "%.9f %.6f %.6f %.6f %.9f %.9f %.9f %.9f\n", stamp, p.x(), p.y(),
                              p.z(), q.x(), q.y(), q.z(), q.w());
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (fd < 0) throw IoError(path + ": cannot open for appending");
  std::string text(line, static_cast<std::size_t>(n));
  struct stat st {};
  if (::fstat(fd, &st) == 0 && st.st_size == 0)
    text = "# radiomap query: T_map_robot\n# timestamp x y z qx qy qz qw\n" + text;
  const bool ok = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
  if (::close(fd) != 0 || !ok) throw IoError(path + ": append failed");
}

}  // namespace

void register_query(CLI::App& app, Registry& reg) {
  auto* sub = app.add_subcommand(
      "query",
      "Relocalize one LiDAR scan + one Wi-Fi scan against a store: the pose, each modality's candidates, the branch "
      "taken and why, the registration, stage times. Without --wifi, a LiDAR-only query (a robot without radio, e.g. "
      "on a store of a real 2-D log from 'radiomap import lidar2d'); without --scan, a Wi-Fi-only query: the place "
      "where the radio alone puts the scan (no heading, no pose), e.g. on a Wi-Fi-only store from 'radiomap import "
      "ilc'.");
  struct Opts {
    std::string store, scan, wifi, tum;
    double stamp = -1;
    WifiOptions wifi_opts;
    std::size_t wifi_index = 0;
    bool json = false;
    int top = 5;
    reloc::RelocConfig cfg;
    EngineSwitches engine;
  };
  auto o = std::make_shared<Opts>();
  sub->add_option("STORE", o->store, "Map store directory")->required();
  sub->add_option("--scan", o->scan,
                  "LiDAR scan (.pcd, .ply or KITTI .bin), sensor = robot frame; without it the query is Wi-Fi only "
                  "(a place from the radio alone: neither verified nor registered)");
  auto* wifi_opt = sub->add_option("--wifi", o->wifi,
                                   "Wi-Fi scan: an ESP32 log (radiomap-esp32-log v1); without it the query is LiDAR "
                                   "only (verified and registered as any other)");
  sub->add_option("--wifi-index", o->wifi_index, "Which scan of the log to use (0 = first)")
      ->capture_default_str()
      ->needs(wifi_opt);
  add_wifi_options(sub, o->wifi_opts);
  sub->add_option("--top", o->top, "Candidates printed per modality (text output)")->capture_default_str();
  sub->add_option("--tum", o->tum,
                  "Append the pose as one TUM line 'stamp x y z qx qy qz qw' to this file (created with a header "
                  "comment; nothing is appended when there is no pose, as for a Wi-Fi-only query)");
  sub->add_option("--stamp", o->stamp,
                  "Stamp of the TUM line [s] (default: the Wi-Fi scan's stamp; a LiDAR-only query with --tum needs "
                  "it)");
  sub->add_flag("--json", o->json, "Print the result as JSON (one element of eval.json's \"queries\")");
  add_engine_options(sub, o->engine, o->cfg);
  reg.add(sub, [o]() {
    if (o->scan.empty() && o->wifi.empty()) throw UsageError("give --scan, --wifi or both: there is nothing to query");
    const bool wifi_only = o->scan.empty(), lidar_only = o->wifi.empty();
    if (lidar_only && !o->tum.empty() && o->stamp < 0)
      throw UsageError("--tum without --wifi needs --stamp (the stamp of the TUM line comes from the Wi-Fi scan)");
    const maps::Store store = maps::Store::open(o->store);
    const LidarScan scan = wifi_only ? LidarScan{} : io::read_scan(o->scan);
    const auto scans = lidar_only ? std::vector<WifiScan>(1) : io::read_esp32_log(o->wifi);
    if (o->wifi_index >= scans.size())
      throw UsageError("--wifi-index " + std::to_string(o->wifi_index) + ": the log has " +
                       std::to_string(scans.size()) + " scans");
    reloc::RelocConfig cfg = o->cfg;
    o->engine.apply(cfg);
    apply_wifi_options(o->wifi_opts, cfg);
    const reloc::Relocalizer engine(eval::map_data_from_store(store), cfg);
    const reloc::QueryResult r =
        wifi_only ? engine.query_wifi(scans[o->wifi_index]) : engine.query(scan, scans[o->wifi_index]);
    if (!o->tum.empty() && r.has_pose) {
      const double t = o->stamp >= 0 ? o->stamp : scans[o->wifi_index].stamp;
      append_tum_line(o->tum, t, r.registration.T_map_robot);
    }
    if (o->json) {
      std::printf("%s\n", eval::query_to_json(r).c_str());
      return kOk;
    }
    const std::size_t top = static_cast<std::size_t>(std::max(0, o->top));
    const auto print_wifi_candidates = [&r, top] {
      for (std::size_t i = 0; i < r.wifi.size() && i < top; ++i)
        std::printf("  wifi  #%zu fingerprint %zu at (%.2f, %.2f, %.2f) score %.4f (%d shared APs)\n", i + 1,
                    r.wifi[i].fingerprint, r.wifi[i].position_map.x(), r.wifi[i].position_map.y(),
                    r.wifi[i].position_map.z(), r.wifi[i].score, r.wifi[i].shared_aps);
    };
    if (!r.has_lidar) {
      // A place, not a pose: the Wi-Fi position estimate (the Wi-Fi row's rank 1), then the radio's candidates.
      if (!r.wifi_position.valid) {
        std::printf("no place: no fingerprint of the map shares an AP with the scan\n");
        return kOk;
      }
      const Eigen::Vector3d& p = r.wifi_position.position;
      std::printf(
          "place (Wi-Fi only, no heading): x %.3f y %.3f z %.3f (%s over %zu matches, the best weighing "
          "%.0f %%)\n",
          p.x(), p.y(), p.z(), reloc::to_string(cfg.wifi_position.method).c_str(), r.wifi_position.matches_used,
          100.0 * r.wifi_position.best_weight_fraction);
      std::printf("branch: %s (%s); Wi-Fi %s%s\n", reloc::branch_name(r.selection.branch), r.selection.reason.c_str(),
                  r.weak.weak ? "weak: " : "ok", r.weak.reason.c_str());
      print_wifi_candidates();
      std::printf("time [ms]: wifi search %.3f, selection %.3f, total %.2f\n", r.time_ms.wifi_search,
                  r.time_ms.selection, r.time_ms.total);
      return kOk;
    }
    if (!r.has_pose) {
      std::printf("no pose: %s\n", r.selection.reason.c_str());
      return kOk;
    }
    const Eigen::Isometry3d& T = r.registration.T_map_robot;
    const Eigen::Vector3d x = T.linear().col(0);
    std::printf(
        "pose T_map_robot: x %.3f y %.3f z %.3f yaw %.2f deg (registration %s, fitness %.4f m^2, overlap %.2f, %d "
        "it%s%s)\n",
        T.translation().x(), T.translation().y(), T.translation().z(), rad_to_deg(std::atan2(x.y(), x.x())),
        r.registration.converged ? "converged" : "not converged", r.registration.fitness_m2, r.registration.overlap,
        r.registration.iterations, r.registration.reason.empty() ? "" : ": ", r.registration.reason.c_str());
    std::printf("branch: %s (%s)\n", reloc::branch_name(r.selection.branch), r.selection.reason.c_str());
    if (lidar_only)
      std::printf("LiDAR noise variance %.3g (%s); no Wi-Fi (a LiDAR-only query)\n", r.noise.variance,
                  r.noise.noisy ? "noisy" : "ok");
    else
      std::printf("LiDAR noise variance %.3g (%s); Wi-Fi %s%s\n", r.noise.variance, r.noise.noisy ? "noisy" : "ok",
                  r.weak.weak ? "weak: " : "ok", r.weak.reason.c_str());
    for (std::size_t i = 0; i < r.lidar.size() && i < top; ++i)
      std::printf("  lidar #%zu keyframe %zu at (%.2f, %.2f, %.2f) distance %.4f\n", i + 1, r.lidar[i].keyframe,
                  r.lidar[i].position_map.x(), r.lidar[i].position_map.y(), r.lidar[i].position_map.z(),
                  r.lidar[i].distance);
    print_wifi_candidates();
    for (std::size_t i = 0; i < r.selection.candidates.size() && i < top; ++i) {
      const auto& c = r.selection.candidates[i];
      auto rank = [](long k) { return k < 0 ? std::string("-") : std::to_string(k + 1); };
      std::printf("  fused #%zu at (%.2f, %.2f, %.2f) lidar rank %s wifi rank %s", i + 1, c.position_map.x(),
                  c.position_map.y(), c.position_map.z(), rank(c.lidar_rank).c_str(), rank(c.wifi_rank).c_str());
      if (c.verify_score >= 0) std::printf(" scan-match score %.3f", c.verify_score);
      std::printf("\n");
    }
    if (r.verification.attempted) {
      std::printf("verification: %zu candidates scan-matched (%zu query points, %zu poses scored)",
                  r.verification.entries.size(), r.verification.query_points, r.verification.poses_scored);
      if (r.verification.wifi_floor < 1.0)
        std::printf(", ordered by score x (%.2f + %.2f x Wi-Fi support)%s", r.verification.wifi_floor,
                    1.0 - r.verification.wifi_floor,
                    r.selection.branch == reloc::Branch::kLidarOnly ? " (weak radio)" : "");
      if (r.verification.local_radio_db_min)
        std::printf("%s x the map radio's factor", r.verification.wifi_floor < 1.0 ? "" : ", ordered by score");
      std::printf("\n");
      for (const auto& e : r.verification.entries)
        std::printf(
            "  %s #%zu (%.2f, %.2f) -> (%.2f, %.2f): score %.3f = scan %.3f x map %.3f%s, Wi-Fi support "
            "%.2f, %s\n",
            e.cover ? "map-covering seed" : (e.extra ? "extra seed" : "selection"), e.selection_rank + 1,
            e.seed_position.x(), e.seed_position.y(), e.match.T_map_robot.translation().x(),
            e.match.T_map_robot.translation().y(), e.match.score, e.match.scan_score, e.match.map_score,
            e.match.flipped         ? ", heading flipped"
            : e.match.other_heading ? ", another heading"
                                    : "",
            e.wifi_support, local_radio_text(e).c_str());
    } else {
      std::printf("verification: not done (%s)\n", r.verification.reason.c_str());
    }
    if (r.profile_check.attempted) {
      std::printf(
          "profile check (noisy scan): %zu candidates, %zu returns near the horizon in %zu azimuth "
          "bins, noise sigma %.1f m\n",
          r.profile_check.entries.size(), r.profile_check.returns, r.profile_check.bins, r.profile_check.sigma_m);
      for (const auto& e : r.profile_check.entries)
        std::printf(
            "  candidate #%zu (%.2f, %.2f) -> (%.2f, %.2f) heading %.0f deg: log-likelihood %.1f, log prior %.1f\n",
            e.input_rank + 1, e.seed_position.x(), e.seed_position.y(), e.position.x(), e.position.y(),
            rad_to_deg(e.yaw_rad), e.log_likelihood, e.log_prior);
    } else if (!r.profile_check.reason.empty()) {
      std::printf("profile check: not done (%s)\n", r.profile_check.reason.c_str());
    }
    std::printf(
        "time [ms]: descriptor %.2f, lidar search %.3f, wifi search %.3f, selection %.3f, verification %.2f, "
        "registration %.2f, total %.2f\n",
        r.time_ms.descriptor, r.time_ms.lidar_search, r.time_ms.wifi_search, r.time_ms.selection,
        r.time_ms.verification, r.time_ms.registration, r.time_ms.total);
    return kOk;
  });
}

}  // namespace radiomap::cli
