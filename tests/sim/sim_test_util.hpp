#pragma once
// Helpers shared by the simulator's tests.
#include <nlohmann/json.hpp>
#include <string>

#include "radiomap/error.hpp"
#include "radiomap/sim/site.hpp"

namespace radiomap::sim::test {

/// The InputError message of parsing `j` as "site.json", or "" when it parses.
inline std::string error_of(const nlohmann::json& j) {
  try {
    parse_site(j.dump(), "site.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

/// A LiDAR without range noise, dropouts or grazing-angle losses.
inline LidarNoiseConfig no_noise() {
  LidarNoiseConfig n;
  n.range_sigma_m = 0.0;
  n.dropout_p = 0.0;
  n.grazing_limit_deg = 90.0;
  return n;
}

}  // namespace radiomap::sim::test
