// The one validating JSON reader (json_reader.hpp).
#include "radiomap/io/json_reader.hpp"

#include <cmath>
#include <limits>

#include "radiomap/error.hpp"

namespace radiomap::io {
namespace {

std::string num_text(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return std::to_string(v);
}

}  // namespace

nlohmann::json parse_json(const std::string& text, const std::string& source) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // a syntax error, or a number beyond double (1e400)
    throw InputError(source, std::string("not valid JSON: ") + e.what());
  }
}

nlohmann::json parse_json_object(const std::string& text, const std::string& source, const std::string& what) {
  nlohmann::json j = parse_json(text, source);
  if (!j.is_object()) throw InputError(source, "expected a JSON object" + what);
  return j;
}

void JsonReader::fail(const std::string& path, const std::string& problem) const {
  throw InputError(source_, 0, path.empty() ? "(document)" : path, problem);
}

std::string JsonReader::join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string JsonReader::index(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

std::string JsonReader::type_name(const json& j) {
  switch (j.type()) {
    case json::value_t::null:
      return "null";
    case json::value_t::boolean:
      return "a boolean";
    case json::value_t::string:
      return "a string";
    case json::value_t::array:
      return "an array";
    case json::value_t::object:
      return "an object";
    default:
      return "a number";
  }
}

const nlohmann::json& JsonReader::object(const json& j, const std::string& path) const {
  if (!j.is_object()) fail(path, "expected an object, found " + type_name(j));
  return j;
}

const nlohmann::json& JsonReader::array(const json& j, const std::string& path) const {
  if (!j.is_array()) fail(path, "expected an array, found " + type_name(j));
  return j;
}

const nlohmann::json& JsonReader::required(const json& obj, const std::string& key, const std::string& path) const {
  const auto it = obj.find(key);
  if (it == obj.end()) fail(join(path, key), "missing");
  return *it;
}

const nlohmann::json* JsonReader::optional(const json& obj, const std::string& key) {
  const auto it = obj.find(key);
  return it == obj.end() ? nullptr : &*it;
}

void JsonReader::known_keys(const json& obj, std::initializer_list<const char*> known, const std::string& path) const {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    bool ok = false;
    for (const char* k : known) ok = ok || it.key() == k;
    if (!ok) fail(join(path, it.key()), "unknown key");
  }
}

double JsonReader::number(const json& j, const std::string& path) const {
  if (!j.is_number()) fail(path, "expected a number, found " + type_name(j));
  const double v = j.get<double>();
  if (!std::isfinite(v)) fail(path, "not finite");
  return v;
}

double JsonReader::number_in(const json& j, const std::string& path, double lo, double hi) const {
  const double v = number(j, path);
  if (v < lo || v > hi)
    fail(path, "out of range (" + j.dump() + "; expected " + num_text(lo) + " .. " + num_text(hi) + ")");
  return v;
}

long long JsonReader::integer(const json& j, const std::string& path, long long lo, long long hi) const {
  if (!j.is_number_integer()) fail(path, "expected an integer, found " + (j.is_number() ? j.dump() : type_name(j)));
  if (j.is_number_unsigned() && j.get<unsigned long long>() > static_cast<unsigned long long>(hi))
    fail(path, "out of range (" + j.dump() + "; expected " + std::to_string(lo) + " .. " + std::to_string(hi) + ")");
  const long long v = j.get<long long>();
  if (v < lo || v > hi)
    fail(path, "out of range (" + j.dump() + "; expected " + std::to_string(lo) + " .. " + std::to_string(hi) + ")");
  return v;
}

unsigned long long JsonReader::unsigned_integer(const json& j, const std::string& path, unsigned long long hi) const {
  if (!j.is_number_integer()) fail(path, "expected an integer, found " + (j.is_number() ? j.dump() : type_name(j)));
  const bool negative = !j.is_number_unsigned() && j.get<long long>() < 0;
  if (negative || j.get<unsigned long long>() > hi)
    fail(path, "out of range (" + j.dump() + "; expected 0 .. " + std::to_string(hi) + ")");
  return j.get<unsigned long long>();
}

bool JsonReader::boolean(const json& j, const std::string& path) const {
  if (!j.is_boolean()) fail(path, "expected a boolean, found " + type_name(j));
  return j.get<bool>();
}

std::string JsonReader::string(const json& j, const std::string& path) const {
  if (!j.is_string()) fail(path, "expected a string, found " + type_name(j));
  return j.get<std::string>();
}

Eigen::Vector3d JsonReader::point3(const json& j, const std::string& path, bool allow_2d) const {
  if (!j.is_array() || !(j.size() == 3 || (allow_2d && j.size() == 2)))
    fail(path, allow_2d ? "expected a point [x, y, z] or [x, y]" : "expected a point [x, y, z] in metres");
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < j.size(); ++k) v[static_cast<Eigen::Index>(k)] = number(j[k], index(path, k));
  return v;
}

Eigen::Vector2d JsonReader::point2(const json& j, const std::string& path) const {
  if (!j.is_array() || j.size() != 2) fail(path, "expected a point [x, y] in metres");
  return {number(j[0], index(path, 0)), number(j[1], index(path, 1))};
}

double JsonReader::number(const json& obj, const std::string& key, const std::string& path, double fallback) const {
  const json* j = optional(obj, key);
  return j ? number(*j, join(path, key)) : fallback;
}

double JsonReader::positive(const json& obj, const std::string& key, const std::string& path, double fallback) const {
  const double v = number(obj, key, path, fallback);
  if (!(v > 0)) fail(join(path, key), "must be > 0 (" + std::to_string(v) + ")");
  return v;
}

double JsonReader::non_negative(const json& obj, const std::string& key, const std::string& path,
                                double fallback) const {
  const double v = number(obj, key, path, fallback);
  if (v < 0) fail(join(path, key), "must be >= 0 (" + std::to_string(v) + ")");
  return v;
}

double JsonReader::probability(const json& obj, const std::string& key, const std::string& path,
                               double fallback) const {
  const double v = number(obj, key, path, fallback);
  if (v < 0 || v > 1) fail(join(path, key), "must be a probability in [0, 1] (" + std::to_string(v) + ")");
  return v;
}

bool JsonReader::boolean(const json& obj, const std::string& key, const std::string& path, bool fallback) const {
  const json* j = optional(obj, key);
  return j ? boolean(*j, join(path, key)) : fallback;
}

std::string JsonReader::string(const json& obj, const std::string& key, const std::string& path,
                               const std::string& fallback) const {
  const json* j = optional(obj, key);
  return j ? string(*j, join(path, key)) : fallback;
}

void JsonReader::read_into(const json& obj, const std::string& key, const std::string& path, double& out) const {
  out = number(obj, key, path, out);
}
void JsonReader::read_into(const json& obj, const std::string& key, const std::string& path, int& out) const {
  if (const json* j = optional(obj, key))
    out = static_cast<int>(
        integer(*j, join(path, key), std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
}
void JsonReader::read_into(const json& obj, const std::string& key, const std::string& path, bool& out) const {
  out = boolean(obj, key, path, out);
}
void JsonReader::read_into(const json& obj, const std::string& key, const std::string& path, std::string& out) const {
  out = string(obj, key, path, out);
}

}  // namespace radiomap::io
