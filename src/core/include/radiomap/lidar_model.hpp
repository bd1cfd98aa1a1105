#pragma once
/// @file lidar_model.hpp
/// The geometry of a spinning LiDAR: what the simulator casts and what the range-image projection bins by.
///
/// Rings are numbered from the lowest elevation up (ring 0 = lowest), the convention of LidarScan::ring. Their
/// elevations are either evenly spaced from elevation_min_deg to elevation_max_deg (`ring_elevations_deg` empty:
/// the VLP-16 and the nominal Ouster models) or given one by one in `ring_elevations_deg` (strictly increasing:
/// an HDL-64E or VLP-32C calibration, Ouster's measured beam_altitude_angles sorted upwards), whose first and last
/// values then equal elevation_min_deg and elevation_max_deg.
#include <string>
#include <vector>

namespace radiomap {

struct LidarModel {
  std::string name;                ///< "vlp16-hires", "os1-32", "hdl64e", "planar-180", ...
  int rings = 16;                  ///< number of lasers (rows of the range image)
  double elevation_min_deg = -10;  ///< [deg] lowest ring's elevation
  double elevation_max_deg = 10;   ///< [deg] highest ring's elevation (== min for a single ring)
  int azimuth_bins = 1024;         ///< columns per 360 deg revolution (horizontal resolution)
  double azimuth_fov_deg = 360;    ///< [deg] horizontal field of view, centred on +x
  double min_range_m = 0.3;        ///< [m] returns closer than this are dropped
  double max_range_m = 100;        ///< [m] returns farther than this are dropped
  double rate_hz = 10;             ///< [Hz] revolutions per second
  /// [deg] per-ring elevations, ring 0 first, strictly increasing, size == rings; empty = evenly spaced.
  std::vector<double> ring_elevations_deg;

  /// Elevation of ring r in degrees (the table's entry, or evenly spaced from min to max). Throws UsageError if r
  /// is out of range.
  double ring_elevation_deg(int r) const;
  /// Every ring's elevation, ring 0 first.
  std::vector<double> elevations_deg() const;
  /// The ring whose elevation is nearest to `elevation_deg`, or -1 when outside the FOV by more than half the
  /// spacing to the neighbouring ring (1 deg for a single ring).
  int ring_of_elevation(double elevation_deg) const;
  /// Throws UsageError naming the field when the model is inconsistent (rings < 1, a table of the wrong size, not
  /// increasing, or whose ends differ from elevation_min/max_deg, max range <= min range, azimuth_bins < 1).
  void validate() const;

  /// Velodyne Puck Hi-Res: 16 rings over 20 deg (-10..+10), 100 m.
  static LidarModel vlp16_hires();
  /// Ouster OS1-32: 32 rings over 45 deg (-22.5..+22.5), 120 m, 1024 columns.
  static LidarModel os1_32();
  /// A single-ring planar scanner (e.g. SICK LMS with 180 beams at 1 deg), `fov_deg` wide, ranges up to max.
  static LidarModel planar(int beams, double fov_deg, double max_range_m);
  /// The one resolver of LiDAR model names: the presets (preset_names()) and
  /// "planar-<beams>[-<fov_deg>[-<max_range_m>]]" (defaults: fov = beams degrees, i.e. 1 deg per beam; max range
  /// 80 m). Throws UsageError naming the known ones otherwise.
  static LidarModel by_name(const std::string& name);
  /// vlp16-hires, os1-32, vlp16, vlp32c, hdl32e, hdl64e, os1-64, os1-128 (docs/import.md lists their sources).
  static std::vector<std::string> preset_names();
};

/// The model as a JSON object (every field, in declaration order; what a store's manifest holds).
/// `ring_elevations_deg` is written only for a model that has a table, so even models keep their JSON.
std::string lidar_model_to_json(const LidarModel& model);
/// Back from JSON: a full object, or {"name": ...} alone (by_name()). Unknown keys are errors; "name", "rings",
/// the elevations and "azimuth_bins" are required; the model must validate(). Throws InputError(source,
/// "lidar_model.<field>", ...).
LidarModel lidar_model_from_json(const std::string& json_text, const std::string& source);

}  // namespace radiomap
