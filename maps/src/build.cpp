// The map-authoring pipeline: build_store() (maps/build.hpp), the named stages of stages.hpp in order.
#include "radiomap/maps/build.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "inputs.hpp"
#include "layers.hpp"
#include "manifest.hpp"
#include "manifest_schema.hpp"
#include "radiomap/error.hpp"
#include "radiomap/io/cloud.hpp"
#include "radiomap/io/text.hpp"
#include "radiomap/io/tum.hpp"
#include "radiomap/maps/store.hpp"
#include "radiomap/maps/store_lock.hpp"
#include "radiomap/version.hpp"
#include "stages.hpp"
#include "store_writer.hpp"

namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;

namespace radiomap::maps {
namespace {

using namespace detail;

std::string numbered(const char* pattern, unsigned long a, unsigned long b = 0) {
  char buf[64];
  std::snprintf(buf, sizeof buf, pattern, a, b);
  return buf;
}

/// Where the build goes and what it starts from: the output, the previous version (append) and the parameters.
struct BuildPlan {
  fs::path out;
  std::optional<Store> previous;
  std::optional<Manifest> previous_manifest;
  BuildConfig config;
  std::uint32_t session = 0;
  int store_version = 1;
};

fs::path output_of(const BuildRequest& req) {
  const fs::path out = fs::path(req.out_dir.empty() ? req.append_to : req.out_dir).lexically_normal();
  if (out.empty() || out.filename().empty()) throw UsageError("build: no output store directory (--out)");
  return out;
}

/// What a publish would replace: "" when nothing is there, else the manifest's bytes (or a marker without one).
std::string store_state(const fs::path& out) {
  std::error_code ec;
  if (!fs::exists(out, ec)) return "";
  const fs::path m = out / "manifest.json";
  if (!fs::is_regular_file(m, ec)) return "<no manifest>";
  return "manifest:" + io::read_file(m.string());
}

BuildPlan plan_build(const BuildRequest& req) {
  BuildPlan p;
  const bool append = !req.append_to.empty();
  p.out = output_of(req);
  p.config = req.config;
  if (append) {
    p.previous = Store::open(req.append_to);
    p.previous_manifest = read_manifest(p.previous->manifest_json(), req.append_to + "/manifest.json");
    // A store written before a build-config key existed is extended as it was built (manifest_schema.hpp).
    p.config = BuildConfig::from_json(
        detail::with_later_parameters(nlohmann::json::parse(p.previous_manifest->parameters_json)).dump(),
        req.append_to + "/manifest.json");
    p.session = static_cast<std::uint32_t>(p.previous_manifest->sessions_json.size());
    p.store_version = p.previous->store_version() + 1;
  }
  std::error_code ec;
  const bool in_place = append && fs::exists(p.out, ec) && fs::equivalent(p.out, req.append_to, ec);
  if (fs::exists(p.out, ec) && !in_place) {
    if (!req.force) throw UsageError(p.out.string() + ": already exists (use --force to replace it)");
    const bool is_store = fs::is_regular_file(p.out / "manifest.json", ec);
    const bool is_empty_dir = fs::is_directory(p.out, ec) && fs::is_empty(p.out, ec);
    if (!is_store && !is_empty_dir)
      throw UsageError(p.out.string() + ": exists and is not a radiomap store; refusing to replace it");
  }
  return p;
}

/// The survey's LiDAR model: given, else from a run.json beside the scans, else the store's (append); an append
/// must keep the store's.
std::optional<LidarModel> lidar_model_of(const SurveyInput& in, const SessionInputs& inputs, const Store* previous) {
  std::optional<LidarModel> model = in.lidar_model;
  const bool store_has_model = previous && !previous->lidar_model().name.empty();
  if (inputs.has_lidar && !model) model = model_from_run_json(in.scans_dir);
  if (inputs.has_lidar && !model && store_has_model) model = previous->lidar_model();
  if (inputs.has_lidar && !model)
    throw UsageError(
        "no LiDAR model: give --lidar-model NAME or put a run.json with \"lidar_model\" next to the scans");
  if (store_has_model && model && lidar_model_to_json(*model) != lidar_model_to_json(previous->lidar_model()))
    throw UsageError("--append: the survey's LiDAR model '" + model->name + "' differs from the store's '" +
                     previous->lidar_model().name + "'");
  if (!model && store_has_model) model = previous->lidar_model();
  return model;
}

/// What the LiDAR stages accumulate over the whole store (the previous version's, then this session's).
struct LidarLayers {
  std::vector<Keyframe> keyframes;
  std::vector<Descriptor> descriptors;
  std::size_t keyframes_added = 0;
};

/// One keyframe's work on the keyframe lane (run_lidar_frames): its cloud file, its descriptor, its OctoMap rays,
/// whose cells then go to the OctoMap lane. Holds by value all but what outlives the lanes.
struct KeyframeWork {
  MapBuilder* map;
  StageClock* clock;
  LidarLayers* out;
  SerialLane* octomap_lane;
  const DescriptorStage* descriptors;
  std::uint64_t octomap_order;  ///< the order key of its OctoMap task
  std::shared_ptr<const LidarScan> scan;
  std::shared_ptr<const std::vector<Eigen::Vector3f>> points_map;
  std::string cloud_path;
  Eigen::Vector3d origin_map;
  void operator()() const {
    {
      ScopedTimer t{*clock, "keyframe_clouds"};
      io::write_pcd_binary(cloud_path, *scan);
    }
    if (descriptors) {
      ScopedTimer t{*clock, "descriptors"};
      out->descriptors.push_back(descriptors->extract(*scan));
    }
    auto cells = std::make_shared<ScanInserter::Cells>();
    map->keyframe_cells(*points_map, origin_map, *cells);
    octomap_lane->post(octomap_order, [m = map, cells] { m->add_keyframe_cells(*cells); });
  }
};

/// Stages 1-4 over one run's LiDAR frames, streamed: frame poses, keyframe selection, map accumulation, keyframe
/// cloud, descriptor, OctoMap insertion. Only frames that are keyframes or on the map stride are read.
///
/// `pipelined`: four stages side by side, each in frame order (SerialLane): this thread reads the frames, selects
/// the keyframes and moves the points to the map frame; one lane adds every frame to the map's voxel grid; one
/// writes each keyframe's cloud, extracts its descriptor and casts its OctoMap rays; the last updates the OctoMap
/// by those rays' cells. Each stage sees what it
/// would see with one thread, in the same order, so the store is the same bytes; a failure is the one the
/// one-thread build meets first (the lowest frame; at one frame: read, then map, then keyframe).
void run_lidar_frames(const Run& run, const BuildConfig& cfg, std::uint32_t session, MapBuilder& map,
                      const DescriptorStage* descriptors, StoreWriter& writer, LidarLayers& out, BuildResult& result,
                      StageClock& clock, const ProgressFn& progress, bool pipelined) {
  const FramePoses::Result poses = FramePoses::of(run);
  result.frames_total += poses.total;
  result.frames_outside_span += poses.outside_span;
  result.frames_in_span += poses.in_span.size();
  io::CloudReadOptions read_opt;
  read_opt.allow_empty = cfg.skip_empty_scans;
  for (const char* stage :
       {"read_scans", "map_accumulate", "keyframe_clouds", "descriptors", "octomap_rays", "octomap_insert"})
    clock.add(stage, 0.0);  // the manifest's order of the stages, whichever lane starts first
  KeyframeSelector selector{cfg.keyframes};
  constexpr std::size_t kWaiting = 8;            // frames queued per lane (memory: a few MB)
  SerialLane octomap_lane(pipelined, kWaiting);  // fed by keyframe_lane: declared first, so destroyed after it
  SerialLane map_lane(pipelined, kWaiting), keyframe_lane(pipelined, kWaiting);
  SerialLane::Failure read_failure;
  for (std::size_t k = 0; k < poses.in_span.size(); ++k) {
    if (map_lane.failed() || keyframe_lane.failed() || octomap_lane.failed()) break;
    const FramePoses::Frame& f = poses.in_span[k];
    report_progress(progress, "frames", f.index, run.scans.size());
    const bool keyframe = selector.offer(f.T_map_robot);
    if (!keyframe && !map.on_stride(k)) continue;
    auto scan = std::make_shared<LidarScan>();
    try {
      ScopedTimer t{clock, "read_scans"};
      *scan = io::read_scan(f.file->path, read_opt);
      scan->stamp = f.file->stamp;
    } catch (...) {
      read_failure = {4 * k, std::current_exception()};
      break;
    }
    if (scan->points.empty()) {
      ++result.frames_empty_skipped;
      continue;
    }
    const Eigen::Isometry3f T = f.T_map_robot.cast<float>();
    auto points_map = std::make_shared<std::vector<Eigen::Vector3f>>(scan->points.size());
    for (std::size_t i = 0; i < scan->points.size(); ++i) (*points_map)[i] = T * scan->points[i];
    map_lane.post(4 * k + 1, [&map, &cfg, points_map, path = f.file->path] {
      try {
        map.add_frame(*points_map);
      } catch (const UsageError& e) {  // the grid's range refused a point: this scan's (or the voxel size's) fault
        throw InputError(path, std::string(e.what()) + " (a map-frame point of this scan; map.voxel_m = " +
                                   std::to_string(cfg.map.voxel_m) + " m keys reach +-" +
                                   std::to_string(cfg.map.voxel_m * (1 << 20)) + " m)");
      }
    });
    if (!keyframe) continue;
    selector.accept(f.T_map_robot);
    Keyframe kf;
    kf.id = static_cast<std::uint32_t>(out.keyframes.size());
    kf.stamp = f.file->stamp;
    kf.T_map_robot = f.T_map_robot;
    kf.session = session;
    kf.cloud_file = numbered("keyframes/%06lu.pcd", kf.id);
    keyframe_lane.post(4 * k + 2, KeyframeWork{&map, &clock, &out, &octomap_lane, descriptors, 4 * k + 3, scan,
                                               points_map, writer.path(kf.cloud_file), f.T_map_robot.translation()});
    out.keyframes.push_back(std::move(kf));
    ++out.keyframes_added;
  }
  map_lane.finish();
  keyframe_lane.finish();  // before the lane it feeds
  octomap_lane.finish();
  SerialLane::Failure first = read_failure;
  for (const SerialLane::Failure& f : {map_lane.failure(), keyframe_lane.failure(), octomap_lane.failure()})
    if (f.error && (!first.error || f.order < first.order)) first = f;
  if (first.error) std::rethrow_exception(first.error);
  report_progress(progress, "frames", run.scans.size(), run.scans.size());
}

ojson input_json(const InputRecord& r) {
  ojson j;
  j["role"] = r.role;
  j["path"] = r.path;
  j["sha256"] = r.sha256;
  j["bytes"] = r.bytes;
  if (r.role == "scans") j["files"] = r.files;
  return j;
}

/// This session's entry of the manifest: its inputs with checksums, its runs and what the build counted.
std::string session_json(std::uint32_t session, const SessionInputs& inputs, const ojson& runs, const BuildResult& r) {
  ojson sj;
  sj["session"] = session;
  sj["inputs"] = ojson::array();
  for (const auto& rec : inputs.records) sj["inputs"].push_back(input_json(rec));
  if (!inputs.scans_times_source.empty()) sj["scan_times_from"] = inputs.scans_times_source;
  sj["runs"] = runs;
  ojson& c = sj["counts"];
  c["frames"] = r.frames_total;
  c["frames_in_span"] = r.frames_in_span;
  c["frames_outside_span"] = r.frames_outside_span;
  c["frames_empty_skipped"] = r.frames_empty_skipped;
  c["non_monotonic_skipped"] = r.non_monotonic_skipped;
  c["keyframes"] = r.keyframes_added;
  c["wifi_scans"] = r.wifi_scans_total;
  c["wifi_scans_in_span"] = r.wifi_scans_in_span;
  c["wifi_scans_outside_span"] = r.wifi_scans_outside_span;
  c["wifi_stale_readings_dropped"] = r.wifi_stale_readings_dropped;
  return sj.dump();
}

void add_notes(BuildResult& r) {
  if (r.frames_outside_span)
    r.notes.push_back(std::to_string(r.frames_outside_span) +
                      " LiDAR frames outside the trajectory's time span were skipped (not extrapolated)");
  if (r.frames_empty_skipped)
    r.notes.push_back(std::to_string(r.frames_empty_skipped) + " empty LiDAR scans were skipped");
  if (r.non_monotonic_skipped)
    r.notes.push_back(std::to_string(r.non_monotonic_skipped) +
                      " poses / scan files with a non-increasing stamp were skipped");
  if (r.wifi_scans_outside_span)
    r.notes.push_back(std::to_string(r.wifi_scans_outside_span) +
                      " Wi-Fi scans outside the trajectory's time span were skipped (not extrapolated)");
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------------

BuildResult build_store(const BuildRequest& req) {
  BuildResult result;
  StageClock clock(result.stage_seconds);
  // One writer at a time (store_lock.hpp), from before the previous version is read until it is replaced.
  const fs::path out = output_of(req);
  std::error_code ec;
  if (!out.parent_path().empty()) fs::create_directories(out.parent_path(), ec);
  const StoreLock lock = StoreLock::acquire(out.string(), req.lock);
  const std::string state_at_start = store_state(out);
  const BuildPlan plan = plan_build(req);
  const Store* previous = plan.previous ? &*plan.previous : nullptr;
  const BuildConfig& cfg = plan.config;
  result.session = plan.session;
  result.store_version = plan.store_version;

  // 0. Read and check every input before writing anything.
  clock.reset();
  report_progress(req.progress, "read inputs", 0, 0);
  const int threads =
      req.threads > 0 ? req.threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const SessionInputs inputs = read_inputs(req.input, cfg, req.progress, threads);
  clock.lap("read_inputs");
  const std::optional<LidarModel> model = lidar_model_of(req.input, inputs, previous);
  result.runs = inputs.runs.size();

  // The store writer's temporary directory; the previous version's immutable layers and small layers carried.
  StoreWriter writer(plan.out);
  LidarLayers lidar;
  std::vector<Fingerprint> fingerprints;
  if (previous) {
    writer.carry_layers(*previous);
    lidar.keyframes = previous->keyframes();
    lidar.descriptors = previous->descriptors();
    fingerprints = previous->fingerprints();
  }
  clock.lap("carry_previous");

  // 1.-4. The LiDAR frames: poses, keyframes, the map (voxel grid + OctoMap), descriptors.
  std::optional<DescriptorStage> descriptors;
  if (model && inputs.has_lidar) descriptors.emplace(DescriptorStage::config_for(cfg.descriptors, previous), *model);
  std::string extractor_name = descriptors ? descriptors->name : std::string();
  std::string extractor_params = descriptors ? descriptors->params_json : std::string();
  if (previous && !previous->extractor_name().empty() && extractor_name.empty()) {
    extractor_name = previous->extractor_name();
    extractor_params = previous->extractor_params_json();
  }
  const bool any_lidar = inputs.has_lidar || (previous && !previous->keyframes().empty());
  std::optional<MapBuilder> map;
  // More than one thread: the LiDAR stages side by side (run_lidar_frames), the OctoMap's rays on one of them.
  const bool pipelined = threads > 1;
  if (any_lidar) map.emplace(MapBuilder::Config{cfg.map, cfg.octomap, pipelined ? 1 : threads}, previous, clock);
  fs::create_directories(writer.path("keyframes"));
  if (map)
    for (const Run& run : inputs.runs)
      run_lidar_frames(run, cfg, plan.session, *map, descriptors ? &*descriptors : nullptr, writer, lidar, result,
                       clock, req.progress, pipelined);
  result.keyframes_added = lidar.keyframes_added;
  if (inputs.has_lidar && result.frames_in_span == 0)
    throw InputError(req.input.scans_dir, "no LiDAR frame inside the trajectory's time span [" +
                                              std::to_string(inputs.runs[0].trajectory.front().stamp) + ", " +
                                              std::to_string(inputs.runs[0].trajectory.back().stamp) + "] s");
  if (inputs.has_lidar && result.keyframes_added == 0)
    throw InputError(req.input.scans_dir, "every LiDAR frame inside the trajectory's span is empty");
  clock.reset();

  // 5. The radio layer.
  const RadioLayer::Result radio = RadioLayer::build(inputs.runs, plan.session, cfg.radio, fingerprints);
  result.wifi_scans_total = radio.scans_total;
  result.wifi_scans_in_span = radio.scans_in_span;
  result.wifi_scans_outside_span = radio.scans_outside_span;
  result.wifi_stale_readings_dropped = inputs.stale_dropped;
  result.non_monotonic_skipped = inputs.non_monotonic_skipped;
  clock.lap("radio");

  // 6. The store writer: layers, checksums, manifest, publish.
  fs::create_directories(writer.path("trajectory"));
  std::size_t poses = previous ? previous->trajectory().size() : 0;
  ojson runs_json = ojson::array();
  for (std::size_t r = 0; r < inputs.runs.size(); ++r) {
    const std::string file = numbered("trajectory/s%02lu_r%02lu.tum", plan.session, r);
    io::write_tum(writer.path(file), inputs.runs[r].trajectory,
                  "radiomap trajectory, session " + std::to_string(plan.session) + " run " + std::to_string(r) +
                      " (T_map_robot), from " + inputs.runs[r].trajectory_source);
    writer.add_layer(fs::path(file).replace_extension().string(), file);
    poses += inputs.runs[r].trajectory.size();
    ojson rj;
    rj["run"] = r;
    rj["trajectory"] = file;
    rj["trajectory_source"] = inputs.runs[r].trajectory_source;
    rj["poses"] = inputs.runs[r].trajectory.size();
    runs_json.push_back(rj);
  }
  const std::vector<Keyframe>& keyframes = lidar.keyframes;
  for (std::size_t k = keyframes.size() - lidar.keyframes_added; k < keyframes.size(); ++k)
    writer.add_layer("keyframe_cloud/" + fs::path(keyframes[k].cloud_file).stem().string(), keyframes[k].cloud_file);
  if (!keyframes.empty() || any_lidar) {
    write_keyframes_csv(writer.path("keyframes.csv"), keyframes);
    writer.add_layer("keyframes", "keyframes.csv");
  }
  const bool has_descriptors = !extractor_name.empty() && !keyframes.empty();
  if (has_descriptors) {
    if (lidar.descriptors.size() != keyframes.size())
      throw UsageError("internal: " + std::to_string(lidar.descriptors.size()) + " descriptors for " +
                       std::to_string(keyframes.size()) + " keyframes");
    write_descriptors_npy(writer.path("descriptors.npy"), lidar.descriptors);
    writer.add_layer("descriptors", "descriptors.npy");
    // A two-stage extractor's second-stage data (fourier's sector profile, Scan Context's matrix), so that a query
    // does not extract every keyframe cloud again; written only when every keyframe has a code of one length (a
    // store extended from one without codes has none, and its binding extracts them: eval/store_binding.hpp).
    if (all_codes(lidar.descriptors)) {
      write_descriptor_codes_npy(writer.path("descriptor_codes.npy"), lidar.descriptors);
      writer.add_layer("descriptor_codes", "descriptor_codes.npy");
    }
    result.descriptors_written = true;
    result.extractor_name = extractor_name;
  }
  if (map) {
    const auto centroids = map->map_cloud();
    result.map_points = centroids.size();
    io::write_pcd_binary(writer.path("map_cloud.pcd"), centroids);
    writer.add_layer("map_cloud", "map_cloud.pcd");
    clock.lap("map_cloud_write");
    result.octomap_leaves = map->write_octomap(writer.path("octomap.bt"));
    writer.add_layer("octomap", "octomap.bt");
    clock.lap("octomap_write");
  }
  write_fingerprints_csv(writer.path("fingerprints.csv"), fingerprints);
  writer.add_layer("fingerprints", "fingerprints.csv");
  write_aps_csv(writer.path("aps.csv"), radio.aps);
  writer.add_layer("aps", "aps.csv");
  clock.lap("layers_write");
  writer.checksum_layers(req.progress);
  clock.lap("checksums");

  result.keyframes_total = keyframes.size();
  result.fingerprints_total = fingerprints.size();
  result.aps_total = radio.aps.size();
  result.aps_with_position = radio.aps_with_position;
  result.notes.insert(result.notes.end(), inputs.notes.begin(), inputs.notes.end());
  add_notes(result);

  // The manifest: everything but "timing" is a function of the inputs.
  Manifest m;
  m.tool_version = kVersion;
  m.store_version = result.store_version;
  m.parameters_json = cfg.to_json();
  m.lidar_model = model;
  if (has_descriptors) {
    m.extractor_name = extractor_name;
    m.extractor_params_json = extractor_params;
  }
  if (plan.previous_manifest) m.sessions_json = plan.previous_manifest->sessions_json;
  m.sessions_json.push_back(session_json(plan.session, inputs, runs_json, result));
  m.counts = {poses,
              keyframes.size(),
              fingerprints.size(),
              radio.aps.size(),
              result.aps_with_position,
              result.map_points,
              result.octomap_leaves};
  clock.lap("manifest");
  if (plan.previous_manifest) m.timing_json = plan.previous_manifest->timing_json;
  ojson st = ojson::object();
  for (const auto& [name, s] : result.stage_seconds) st[name] = s;
  m.timing_json.emplace_back("session_" + std::to_string(plan.session), st.dump());
  writer.write_manifest(std::move(m));

  writer.sync();  // on the device before it is published (and any late write error seen)
  // The version this build replaces must be the one it started from (a writer that ignored the lock).
  if (store_state(plan.out) != state_at_start)
    throw IoError(plan.out.string() +
                  ": the store changed while this build ran (another writer that does not take its "
                  "lock?); nothing was published: run the build again");
  if (const std::string note = writer.publish(); !note.empty()) result.notes.push_back(note);
  result.store_dir = plan.out.string();
  return result;
}

}  // namespace radiomap::maps
