#pragma once
// Strict reading of a JSON object tree with JSON paths in every error
// (`bodies[1].material.poisson_ratio: expected a number in (-1, 0.5), got 0.7`).
// Each JsonObject records the keys it was asked for; finish() rejects the rest
// as unknown keys, listing the valid ones.
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/types.hpp"

namespace impulse {

/// An invalid scene, config or option file; the message starts with the file
/// and JSON path.
class SceneError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

class JsonObject {
 public:
  /// `path` is the JSON path of `value` ("" for the root); `file` prefixes
  /// errors ("" for options that come from no file: a command line).
  JsonObject(const nlohmann::json& value, std::string path, std::string file);

  const std::string& path() const { return path_; }
  const std::string& file() const { return file_; }
  std::string path_of(const std::string& key) const;
  bool has(const std::string& key) const;
  const nlohmann::json& raw(const std::string& key);
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;

  JsonObject object(const std::string& key);
  std::optional<JsonObject> optional_object(const std::string& key);
  /// Elements of an array of objects.
  std::vector<JsonObject> objects(const std::string& key);

  double number(const std::string& key);
  double number(const std::string& key, double fallback);
  /// A number in (lo, hi) (open) or [lo, hi] (closed); infinities allowed as bounds.
  double number_in(const std::string& key, double fallback, double lo, double hi,
                   bool open_lo, bool open_hi);
  double positive(const std::string& key, double fallback);
  int integer(const std::string& key, int fallback, int lo, int hi);
  bool boolean(const std::string& key, bool fallback);
  std::string string(const std::string& key);
  std::string string(const std::string& key, const std::string& fallback);
  std::string choice(const std::string& key, const std::string& fallback,
                     const std::vector<std::string>& choices);
  Vec3 vec3(const std::string& key, const Vec3& fallback);
  Vec3 vec3(const std::string& key);
  std::vector<double> numbers(const std::string& key, size_t count);
  std::vector<int> integers(const std::string& key);
  std::vector<Vec3> vec3_list(const std::string& key);

  /// Rejects keys that were never asked for: "unknown key (valid here: ...)",
  /// or with `what` (e.g. "option for the ie stepper"), "unknown WHAT (valid here: ...)".
  void finish(const std::string& what = "key") const;

 private:
  const nlohmann::json& at(const std::string& key);
  double as_number(const nlohmann::json& v, const std::string& key) const;

  const nlohmann::json& value_;
  std::string path_, file_;
  std::set<std::string> used_;
};

/// Parses a JSON file; syntax errors name the file, line and column.
nlohmann::json read_json_file(const std::string& path);

}  // namespace impulse
