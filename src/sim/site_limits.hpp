#pragma once
// The numeric limits of a site file beyond "finite" and "positive" (issue 15): values a survey can physically have,
// so that no site makes the simulator hang (a start time where 0.1 s no longer adds up, a corridor 1e308 m wide),
// run out of memory (a speed of 1e-9 m/s: a run of 1e12 frames) or crash (an infinite path loss cast to dBm).
#include <cstddef>
#include <string>

#include "radiomap/sim/site.hpp"

namespace radiomap::sim::detail {

/// At most this many obstacles in a site, every copy of every grid counted (checked while the grids are expanded,
/// before they are allocated: a 1000 x 1000 grid is 10^6 obstacles, ~0.9 GB and half a minute per entry).
inline constexpr std::size_t kMaxObstacles = 20000;

/// Throws InputError(source, field path, problem) for the first value outside its limit (docs/simulator.md).
/// Covers the geometry (obstacles included), the radio and LiDAR models and the runs (called before the runs' paths
/// are sampled).
void check_site_limits(const Site& site, const std::string& source);
/// The access point at JSON path `field` (its position).
void check_access_point_limits(const AccessPoint& ap, const std::string& field, const std::string& source);

}  // namespace radiomap::sim::detail
