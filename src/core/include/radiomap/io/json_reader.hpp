#pragma once
/// @file json_reader.hpp
/// The one validating reader of radiomap's JSON inputs (site files, build configs, LiDAR models, thresholds,
/// extractor parameters, eval.json): every error is an InputError that names the file and the field's dotted path
/// and says what is wrong, "site.json: field 'runs[0].speed_mps': expected a number, found a string".
///
/// A JsonReader only carries the name of the document; the path of each value is passed along, so one reader
/// serves a whole document. Paths: join("runs", "name") = "runs.name", index("runs", 0) = "runs[0]".
#include <Eigen/Core>
#include <cstdint>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>

namespace radiomap::io {

/// Parses JSON text. Throws InputError(source, "not valid JSON: <the parser's message>").
nlohmann::json parse_json(const std::string& text, const std::string& source);
/// The same, and the document must be an object: InputError(source, "expected a JSON object" + what).
nlohmann::json parse_json_object(const std::string& text, const std::string& source, const std::string& what = "");

class JsonReader {
 public:
  using json = nlohmann::json;
  explicit JsonReader(std::string source) : source_(std::move(source)) {}
  const std::string& source() const { return source_; }

  [[noreturn]] void fail(const std::string& path, const std::string& problem) const;
  static std::string join(const std::string& path, const std::string& key);
  static std::string index(const std::string& path, std::size_t i);
  /// "null", "a boolean", "a number", "a string", "an array", "an object".
  static std::string type_name(const json& j);

  // ---- shapes
  const json& object(const json& j, const std::string& path) const;  ///< "expected an object, found ..."
  const json& array(const json& j, const std::string& path) const;   ///< "expected an array, found ..."
  /// obj[key], or fail(join(path, key), "missing").
  const json& required(const json& obj, const std::string& key, const std::string& path) const;
  /// &obj[key], or nullptr when absent.
  static const json* optional(const json& obj, const std::string& key);
  /// Refuses a key not in `known` (catches typos such as "widht_m"): fail(join(path, key), "unknown key").
  void known_keys(const json& obj, std::initializer_list<const char*> known, const std::string& path) const;

  // ---- values at `path`
  double number(const json& j, const std::string& path) const;  ///< a finite number
  /// A finite number in [lo, hi]: "out of range (<value>; expected <lo> .. <hi>)".
  double number_in(const json& j, const std::string& path, double lo, double hi) const;
  /// An integer in [lo, hi] ("expected an integer, found ..." / "out of range (...)").
  long long integer(const json& j, const std::string& path, long long lo, long long hi) const;
  /// An integer in [0, hi] (the full unsigned 64-bit range by default).
  unsigned long long unsigned_integer(const json& j, const std::string& path, unsigned long long hi = ~0ull) const;
  bool boolean(const json& j, const std::string& path) const;
  std::string string(const json& j, const std::string& path) const;
  /// [x, y, z]; with allow_2d also [x, y] (z = 0). Finite numbers.
  Eigen::Vector3d point3(const json& j, const std::string& path, bool allow_2d = false) const;
  Eigen::Vector2d point2(const json& j, const std::string& path) const;  ///< [x, y]

  // ---- optional members: obj[key] read as above, `fallback` when absent
  double number(const json& obj, const std::string& key, const std::string& path, double fallback) const;
  double positive(const json& obj, const std::string& key, const std::string& path, double fallback) const;
  double non_negative(const json& obj, const std::string& key, const std::string& path, double fallback) const;
  double probability(const json& obj, const std::string& key, const std::string& path, double fallback) const;
  bool boolean(const json& obj, const std::string& key, const std::string& path, bool fallback) const;
  std::string string(const json& obj, const std::string& key, const std::string& path,
                     const std::string& fallback) const;
  /// Assigns obj[key] to `out` when present (double, int, bool or string); leaves it otherwise.
  void read_into(const json& obj, const std::string& key, const std::string& path, double& out) const;
  void read_into(const json& obj, const std::string& key, const std::string& path, int& out) const;
  void read_into(const json& obj, const std::string& key, const std::string& path, bool& out) const;
  void read_into(const json& obj, const std::string& key, const std::string& path, std::string& out) const;

 private:
  std::string source_;
};

}  // namespace radiomap::io
