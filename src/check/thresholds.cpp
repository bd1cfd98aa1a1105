#include "radiomap/check/thresholds.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "radiomap/error.hpp"
#include "radiomap/io/text.hpp"

namespace radiomap::check {
namespace {

bool is_mode(const std::string& m) {
  for (const char* k : kModes)
    if (m == k) return true;
  return false;
}

double number(const nlohmann::json& v, const std::string& source, const std::string& key, double lo, double hi) {
  if (!v.is_number()) throw InputError(source, 0, key, "expected a number, got " + v.dump());
  const double d = v.get<double>();
  if (!std::isfinite(d) || d < lo || d > hi)
    throw InputError(source, 0, key,
                     "out of range (" + v.dump() + "; expected " + std::to_string(lo) + " .. " +
                         (std::isinf(hi) ? std::string("inf") : std::to_string(hi)) + ")");
  return d;
}

std::map<std::string, double> per_mode(const nlohmann::json& v, const std::string& source, const std::string& key,
                                       double lo, double hi) {
  if (!v.is_object())
    throw InputError(source, 0, key, "expected an object {\"lidar\"|\"wifi\"|\"fused\": number}, got " + v.dump());
  std::map<std::string, double> out;
  for (auto it = v.begin(); it != v.end(); ++it) {
    const std::string sub = key + "." + it.key();
    if (!is_mode(it.key())) throw InputError(source, 0, sub, "unknown mode (expected lidar, wifi or fused)");
    out[it.key()] = number(it.value(), source, sub, lo, hi);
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
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(json_text);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(source, std::string("not valid JSON: ") + e.what());
  }
  if (!doc.is_object()) throw InputError(source, "expected a JSON object of thresholds");
  const double inf = INFINITY;
  Thresholds t;
  for (auto it = doc.begin(); it != doc.end(); ++it) {
    const std::string& key = it.key();
    const auto& v = it.value();
    if (key == "description") {
      if (!v.is_string()) throw InputError(source, 0, key, "expected a string");
      t.description = v.get<std::string>();
    } else if (key == "min_recall_at_1") {
      t.min_recall_at_1 = per_mode(v, source, key, 0.0, 1.0);
    } else if (key == "max_mean_error_m") {
      t.max_mean_error_m = per_mode(v, source, key, 0.0, inf);
    } else if (key == "max_registration_error_m") {
      t.max_registration_error_m = number(v, source, key, 0.0, inf);
    } else if (key == "max_registration_yaw_deg") {
      t.max_registration_yaw_deg = number(v, source, key, 0.0, 360.0);
    } else if (key == "min_converged_fraction") {
      t.min_converged_fraction = number(v, source, key, 0.0, 1.0);
    } else if (key == "max_query_time_ms") {
      t.max_query_time_ms = number(v, source, key, 0.0, inf);
    } else if (key == "max_median_query_time_ms") {
      t.max_median_query_time_ms = number(v, source, key, 0.0, inf);
    } else {
      throw InputError(source, 0, key,
                       "unknown key (known: description, min_recall_at_1, max_mean_error_m, "
                       "max_registration_error_m, max_registration_yaw_deg, min_converged_fraction, "
                       "max_query_time_ms, max_median_query_time_ms)");
    }
  }
  return t;
}

Thresholds load_thresholds(const std::string& path) { return parse_thresholds(io::read_file(path), path); }

}  // namespace radiomap::check
