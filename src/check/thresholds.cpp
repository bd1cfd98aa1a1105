#include "radiomap/check/thresholds.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "radiomap/io/json_reader.hpp"
#include "radiomap/io/text.hpp"

namespace radiomap::check {
namespace {

bool is_mode(const std::string& m) {
  for (const char* k : kModes)
    if (m == k) return true;
  return false;
}

std::map<std::string, double> per_mode(const io::JsonReader& r, const nlohmann::json& v, const std::string& key,
                                       double lo, double hi) {
  r.object(v, key);
  std::map<std::string, double> out;
  for (auto it = v.begin(); it != v.end(); ++it) {
    const std::string sub = io::JsonReader::join(key, it.key());
    if (!is_mode(it.key())) r.fail(sub, "unknown mode (expected lidar, wifi or fused)");
    out[it.key()] = r.number_in(it.value(), sub, lo, hi);
  }
  return out;
}

}  // namespace

std::size_t Thresholds::count() const {
  return min_recall_at_1.size() + max_mean_error_m.size() + (max_registration_error_m ? 1 : 0) +
         (max_registration_yaw_deg ? 1 : 0) + (min_converged_fraction ? 1 : 0) + (max_query_time_ms ? 1 : 0) +
         (max_median_query_time_ms ? 1 : 0);
}

Thresholds parse_thresholds(const std::string& json_text, const std::string& source) {
  const nlohmann::json doc = io::parse_json_object(json_text, source, " of thresholds");
  const io::JsonReader r(source);
  const double inf = INFINITY;
  Thresholds t;
  for (auto it = doc.begin(); it != doc.end(); ++it) {
    const std::string& key = it.key();
    const auto& v = it.value();
    if (key == "description") {
      t.description = r.string(v, key);
    } else if (key == "min_recall_at_1") {
      t.min_recall_at_1 = per_mode(r, v, key, 0.0, 1.0);
    } else if (key == "max_mean_error_m") {
      t.max_mean_error_m = per_mode(r, v, key, 0.0, inf);
    } else if (key == "max_registration_error_m") {
      t.max_registration_error_m = r.number_in(v, key, 0.0, inf);
    } else if (key == "max_registration_yaw_deg") {
      t.max_registration_yaw_deg = r.number_in(v, key, 0.0, 360.0);
    } else if (key == "min_converged_fraction") {
      t.min_converged_fraction = r.number_in(v, key, 0.0, 1.0);
    } else if (key == "max_query_time_ms") {
      t.max_query_time_ms = r.number_in(v, key, 0.0, inf);
    } else if (key == "max_median_query_time_ms") {
      t.max_median_query_time_ms = r.number_in(v, key, 0.0, inf);
    } else {
      r.fail(key,
             "unknown key (known: description, min_recall_at_1, max_mean_error_m, "
             "max_registration_error_m, max_registration_yaw_deg, min_converged_fraction, "
             "max_query_time_ms, max_median_query_time_ms)");
    }
  }
  return t;
}

Thresholds load_thresholds(const std::string& path) { return parse_thresholds(io::read_file(path), path); }

}  // namespace radiomap::check
