#pragma once
/// @file site.hpp
/// A simulated survey site, as read from a site file (JSON, format documented in docs/simulator.md):
/// geometry (corridors, rooms and tunnels as free-space pieces whose boundaries become walls; explicit walls;
/// every wall with a material that sets its radio attenuation and LiDAR behaviour), Wi-Fi access points and the
/// runs (traversals) to simulate.
///
/// Frames and units: the site is drawn in the `map` frame, x/y in metres on the floor plane, z up (floor at
/// floor_z_m). Angles in the file are degrees, times seconds, powers dBm, losses dB.
/// Parsing throws radiomap::InputError whose message names the file and the JSON field path
/// ("corridors.json: field 'runs[1].speed_mps': expected a number, found string").
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "radiomap/lidar_model.hpp"
#include "radiomap/types.hpp"

namespace radiomap::sim {

/// What a wall is made of: its radio loss and how a LiDAR beam sees it.
struct Material {
  std::string name;
  double attenuation_db = 5.0;   ///< [dB] radio loss of one crossing of this wall (2.4 GHz)
  double reflectivity = 0.5;     ///< [0, 1] LiDAR reflectivity (intensity scale)
  bool glass = false;            ///< LiDAR: transparent pane (returns, drops out or passes through)
  double glass_return_p = 0.1;   ///< [0, 1] glass only: probability that a beam returns from the pane
  double glass_dropout_p = 0.6;  ///< [0, 1] glass only: probability that a beam is lost; else it passes through
};

/// The built-in materials (concrete, drywall, brick, glass, door, metal, rock); a site file may override or add.
std::vector<Material> default_materials();

/// A regularly repeated wall feature along a corridor side: a door (recessed panel), a window (flush glass), a
/// pilaster (protrusion into the corridor). Positions are measured along the corridor segment from its start.
struct WallFeature {
  double every_m = 6.0;   ///< [m] spacing of consecutive features along the segment (> 0)
  double offset_m = 2.0;  ///< [m] position of the first feature's start along the segment
  double width_m = 1.0;   ///< [m] length of the feature along the wall (> 0)
  double depth_m = 0.0;   ///< [m] > 0: recessed into the wall by this much; < 0: protrudes into the corridor
  int material = -1;      ///< index into Site::materials of the feature's surface (door panel, glass pane)
  bool left = true;       ///< on the left side (seen looking along the segment)
  bool right = true;      ///< on the right side
};

/// Deterministic wall roughness of a space (tunnels): each wall is displaced outwards by a smooth value-noise
/// profile in [0, amplitude], tapered to zero at the wall's ends so that pieces stay connected.
struct Roughness {
  double amplitude_m = 0.0;   ///< [m] maximum outward displacement (0 = smooth walls)
  double wavelength_m = 3.0;  ///< [m] distance between noise knots
  double step_m = 0.5;        ///< [m] length of the straight pieces the wall is cut into
};

/// A free-space piece. A corridor (or tunnel) is a polyline centre line with a width: each segment becomes a
/// rectangle extended by half the width at both ends (so that corners close). A room is an axis-aligned box.
/// The walls of the site are the boundary of the union of all spaces.
struct Space {
  std::string name;
  bool is_room = false;
  std::vector<Eigen::Vector2d> path;  ///< corridor: centre line [m], >= 2 points
  double width_m = 2.4;               ///< [m] corridor width
  Eigen::Vector2d min = Eigen::Vector2d::Zero(), max = Eigen::Vector2d::Zero();  ///< room corners [m]
  int wall_material = 0;                                                         ///< index into Site::materials
  int side_material[4] = {-1, -1, -1, -1};  ///< room only: south, east, north, west side's material (-1 = wall)
  std::vector<WallFeature> features;        ///< corridor only
  Roughness roughness;
};

/// An explicit wall segment (extruded from floor to ceiling).
struct WallSpec {
  Eigen::Vector2d from = Eigen::Vector2d::Zero(), to = Eigen::Vector2d::Zero();  ///< [m]
  int material = 0;
};

/// A free-standing solid inside (or beside) the free space: a pillar, a rack, a parked car, a desk, a mullion.
/// Its footprint is a convex polygon extruded from the floor to `top_z_m` (to the ceiling by default); a lower
/// one has a flat top that LiDAR beams coming from above can hit. Obstacles with `runs` are there only in those
/// runs (parked cars, staged pallets): the LiDAR sees them in those runs only, and the radio model ignores them.
struct Obstacle {
  std::string name;                        ///< the name of its entry in the site file (may be "")
  int group = -1;                          ///< index of its entry in geometry.obstacles (one entry, many copies)
  std::vector<Eigen::Vector2d> footprint;  ///< [m] convex polygon, counter-clockwise, map frame
  double top_z_m = 0.0;                    ///< [m] height of its top (the ceiling for a full-height one)
  bool full_height = true;                 ///< reaches the ceiling (no top face)
  int material = 0;                        ///< index into Site::materials
  std::vector<std::string> runs;           ///< runs in which it is there; empty = all
  bool present_in(const std::string& run) const;
};

/// A Wi-Fi access point (2.4 GHz).
struct AccessPoint {
  Mac mac = 0;
  std::string ssid;                                    ///< the network name; reported as "" when hidden
  bool hidden = false;                                 ///< hidden SSID: the scanner reports an empty SSID
  int channel = 1;                                     ///< 1-13
  double tx_power_dbm = 18.0;                          ///< [dBm] transmit power (EIRP)
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< [m] map frame
  std::vector<std::string> runs;  ///< runs in which the AP is on; empty = all (temporary APs list theirs)
  bool present_in(const std::string& run) const;
  std::string reported_ssid() const { return hidden ? std::string() : ssid; }
};

/// Radio propagation and ESP32 receiver parameters (site file "radio").
struct RadioConfig {
  double d0_m = 1.0;                     ///< [m] reference distance of the log-distance model
  double pl_d0_db = 40.05;               ///< [dB] path loss at d0 (free space at 2.44 GHz, 1 m)
  double path_loss_exponent = 2.2;       ///< n in PL(d) = PL(d0) + 10 n log10(d / d0)
  double shadowing_sigma_db = 4.0;       ///< [dB] std of the spatially correlated shadowing field
  double shadowing_correlation_m = 5.0;  ///< [m] correlation length of the shadowing field (Gaussian kernel)
  double noise_sigma_db = 2.0;           ///< [dB] std of the per-scan (white) measurement noise
  double sensitivity_dbm = -95.0;        ///< [dBm] receiver floor: weaker signals are never reported
  double miss_base_p = 0.03;             ///< [0, 1] probability of missing a strong AP in one scan
  double miss_knee_db = 6.0;             ///< [dB] above the floor where the detection probability is half
  double miss_width_db = 2.0;            ///< [dB] width of the detection probability's logistic ramp
  double rssi_max_dbm = -10.0;           ///< [dBm] the scanner saturates here
};

/// LiDAR measurement model (site file "lidar_noise").
struct LidarNoiseConfig {
  double range_sigma_m = 0.02;        ///< [m] std of the Gaussian range noise
  double dropout_p = 0.002;           ///< [0, 1] probability that any beam returns nothing
  double grazing_limit_deg = 85.0;    ///< [deg] beams hitting a surface more obliquely than this return nothing
  double floor_reflectivity = 0.35;   ///< [0, 1]
  double ceiling_reflectivity = 0.5;  ///< [0, 1]
};

/// Drift of the DLO-like trajectory estimate (run "drift"): odometry increments are perturbed and integrated.
struct DriftConfig {
  double scale_error_sigma = 0.002;            ///< std of the run's constant odometry scale error (0.002 = 0.2 %)
  double yaw_random_walk_rad_sqrt_m = 1e-4;    ///< [rad/sqrt(m)] yaw error random walk per travelled distance
  double z_random_walk_m_sqrt_m = 1e-3;        ///< [m/sqrt(m)] vertical error random walk
  double lateral_random_walk_m_sqrt_m = 1e-3;  ///< [m/sqrt(m)] position error random walk (both axes in plane)
};

/// Body motion on top of the planned path (gait of a legged robot, bumps of a vehicle).
struct MotionConfig {
  double bounce_amplitude_m = 0.0;   ///< [m] vertical oscillation amplitude
  double bounce_frequency_hz = 2.0;  ///< [Hz] step / bump frequency
  double roll_amplitude_deg = 0.0;   ///< [deg]
  double pitch_amplitude_deg = 0.0;  ///< [deg]
  double max_yaw_rate_deg_s = 60.0;  ///< [deg/s] turns (and turns in place) are not faster than this
  double corner_radius_m = 1.0;      ///< [m] corners of the waypoint path are rounded with this radius (at most)
};

/// One traversal of the site.
struct RunSpec {
  std::string name;
  std::vector<Eigen::Vector2d> waypoints;  ///< [m] the path, >= 2 points, inside the free space
  double speed_mps = 1.39;                 ///< [m/s] along the path
  double sensor_height_m = 0.6;            ///< [m] LiDAR (= robot frame) above the floor
  LidarModel lidar;                        ///< vlp16-hires, os1-32 or planar-<beams>[-<fov>[-<range>]]
  double start_time_s = 0.0;               ///< [s] survey clock at the first frame
  double wifi_start_offset_s = 0.1;        ///< [s] first Wi-Fi scan starts this long after the first frame
  std::string platform = "legged";         ///< "legged" or "vehicle" (sets MotionConfig defaults)
  MotionConfig motion;
  DriftConfig drift;
};

struct Site {
  std::string name;
  std::string description;
  double floor_z_m = 0.0;    ///< [m]
  double ceiling_z_m = 3.0;  ///< [m] > floor
  std::vector<Material> materials;
  std::vector<Space> spaces;
  std::vector<WallSpec> walls;
  std::vector<Obstacle> obstacles;  ///< every instance of every group of geometry.obstacles, in file order
  std::vector<AccessPoint> access_points;
  RadioConfig radio;
  LidarNoiseConfig lidar_noise;
  std::vector<RunSpec> runs;
  std::string source_path;  ///< the file it was read from ("" when parsed from text)
  std::string source_text;  ///< the file's exact bytes (copied to the survey as site.json)

  /// Index of a run by name, or -1.
  int run_index(const std::string& name) const;
  /// Index of a material by name, or -1.
  int material_index(const std::string& name) const;
};

/// Parses a site from JSON text; `source_name` is used in error messages. Validates every field (types,
/// ranges, unique run names and MACs, known materials and LiDAR models, waypoints inside the free space) and
/// throws InputError naming the field.
Site parse_site(const std::string& json_text, const std::string& source_name);
/// Reads and parses a site file. Throws InputError (missing file, bad JSON, bad field).
Site load_site(const std::string& path);

/// Distance [m] from a 2-D point to an obstacle's footprint (0 inside it).
double distance_to_footprint(const Obstacle& obstacle, const Eigen::Vector2d& p);

/// True when the 2-D point lies inside the union of the site's spaces (the free space).
bool in_free_space(const Site& site, const Eigen::Vector2d& p);

}  // namespace radiomap::sim
