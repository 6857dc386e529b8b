#include "io/json_reader.hpp"
#include "io/input_file.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

namespace impulse {
namespace {

std::string type_name(const nlohmann::json& v) {
  if (v.is_number()) return "a number";
  if (v.is_string()) return "a string";
  if (v.is_boolean()) return "a boolean";
  if (v.is_null()) return "null";
  if (v.is_array()) return "an array";
  return "an object";
}

std::string shown(const nlohmann::json& v) {
  std::string s = v.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return type_name(v) + " " + s;
}

std::string format_number(double x) {
  std::ostringstream os;
  os << x;
  return os.str();
}

}  // namespace

JsonObject::JsonObject(const nlohmann::json& value, std::string path, std::string file)
    : value_(value), path_(std::move(path)), file_(std::move(file)) {
  if (!value_.is_object())
    throw SceneError((file_.empty() ? "" : file_ + ": ") + (path_.empty() ? "the document" : path_) +
                     ": expected an object, got " + shown(value_));
}

std::string JsonObject::path_of(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

bool JsonObject::has(const std::string& key) const { return value_.contains(key); }

void JsonObject::fail(const std::string& key, const std::string& message) const {
  throw SceneError((file_.empty() ? "" : file_ + ": ") + (key.empty() ? path_ : path_of(key)) + ": " + message);
}

const nlohmann::json& JsonObject::at(const std::string& key) {
  used_.insert(key);
  if (!value_.contains(key)) fail(key, "missing (required)");
  return value_.at(key);
}

const nlohmann::json& JsonObject::raw(const std::string& key) { return at(key); }

JsonObject JsonObject::object(const std::string& key) {
  const nlohmann::json& v = at(key);
  if (!v.is_object()) fail(key, "expected an object, got " + shown(v));
  return JsonObject(v, path_of(key), file_);
}

std::optional<JsonObject> JsonObject::optional_object(const std::string& key) {
  if (!has(key)) {
    used_.insert(key);  // a valid key all the same (finish() lists it)
    return std::nullopt;
  }
  return object(key);
}

std::vector<JsonObject> JsonObject::objects(const std::string& key) {
  const nlohmann::json& v = at(key);
  if (!v.is_array()) fail(key, "expected an array of objects, got " + shown(v));
  std::vector<JsonObject> out;
  for (size_t i = 0; i < v.size(); ++i) {
    const std::string p = path_of(key) + "[" + std::to_string(i) + "]";
    if (!v[i].is_object())
      throw SceneError(file_ + ": " + p + ": expected an object, got " + shown(v[i]));
    out.emplace_back(v[i], p, file_);
  }
  return out;
}

double JsonObject::as_number(const nlohmann::json& v, const std::string& key) const {
  if (!v.is_number()) fail(key, "expected a number, got " + shown(v));
  const double x = v.get<double>();
  if (!std::isfinite(x)) fail(key, "expected a finite number, got " + v.dump());
  return x;
}

double JsonObject::number(const std::string& key) { return as_number(at(key), key); }

double JsonObject::number(const std::string& key, double fallback) {
  return has(key) ? number(key) : (used_.insert(key), fallback);
}

double JsonObject::number_in(const std::string& key, double fallback, double lo, double hi,
                             bool open_lo, bool open_hi) {
  const double x = number(key, fallback);
  const bool ok = (open_lo ? x > lo : x >= lo) && (open_hi ? x < hi : x <= hi);
  if (!ok)
    fail(key, "expected a number in " + std::string(open_lo ? "(" : "[") + format_number(lo) +
                  ", " + format_number(hi) + (open_hi ? ")" : "]") + ", got " + format_number(x));
  return x;
}

double JsonObject::positive(const std::string& key, double fallback) {
  return number_in(key, fallback, 0.0, std::numeric_limits<double>::infinity(), true, true);
}

int JsonObject::integer(const std::string& key, int fallback, int lo, int hi) {
  if (!has(key)) {
    used_.insert(key);
    return fallback;
  }
  const nlohmann::json& v = at(key);
  if (!v.is_number_integer()) fail(key, "expected an integer, got " + shown(v));
  const long long x = v.get<long long>();
  if (x < lo || x > hi)
    fail(key, "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                  "], got " + std::to_string(x));
  return static_cast<int>(x);
}

bool JsonObject::boolean(const std::string& key, bool fallback) {
  if (!has(key)) {
    used_.insert(key);
    return fallback;
  }
  const nlohmann::json& v = at(key);
  if (!v.is_boolean()) fail(key, "expected true or false, got " + shown(v));
  return v.get<bool>();
}

std::string JsonObject::string(const std::string& key) {
  const nlohmann::json& v = at(key);
  if (!v.is_string()) fail(key, "expected a string, got " + shown(v));
  return v.get<std::string>();
}

std::string JsonObject::string(const std::string& key, const std::string& fallback) {
  if (!has(key)) {
    used_.insert(key);
    return fallback;
  }
  return string(key);
}

std::string JsonObject::choice(const std::string& key, const std::string& fallback,
                               const std::vector<std::string>& choices) {
  const std::string s = string(key, fallback);
  for (const auto& c : choices)
    if (c == s) return s;
  std::string valid;
  for (const auto& c : choices) valid += (valid.empty() ? "\"" : ", \"") + c + "\"";
  fail(key, "expected one of " + valid + ", got \"" + s + "\"");
}

std::vector<double> JsonObject::numbers(const std::string& key, size_t count) {
  const nlohmann::json& v = at(key);
  if (!v.is_array() || v.size() != count)
    fail(key, "expected an array of " + std::to_string(count) + " numbers, got " + shown(v));
  std::vector<double> out;
  for (size_t i = 0; i < count; ++i) {
    if (!v[i].is_number() || !std::isfinite(v[i].get<double>()))
      fail(key, "element " + std::to_string(i) + ": expected a finite number, got " + shown(v[i]));
    out.push_back(v[i].get<double>());
  }
  return out;
}

Vec3 JsonObject::vec3(const std::string& key) {
  const auto n = numbers(key, 3);
  return Vec3(n[0], n[1], n[2]);
}

Vec3 JsonObject::vec3(const std::string& key, const Vec3& fallback) {
  if (!has(key)) {
    used_.insert(key);
    return fallback;
  }
  return vec3(key);
}

std::vector<int> JsonObject::integers(const std::string& key) {
  const nlohmann::json& v = at(key);
  if (!v.is_array()) fail(key, "expected an array of integers, got " + shown(v));
  std::vector<int> out;
  for (size_t i = 0; i < v.size(); ++i) {
    if (!v[i].is_number_integer() || v[i].get<long long>() < 0 ||
        v[i].get<long long>() > std::numeric_limits<int>::max())
      fail(key, "element " + std::to_string(i) + ": expected a non-negative integer, got " +
                    shown(v[i]));
    out.push_back(v[i].get<int>());
  }
  return out;
}

std::vector<Vec3> JsonObject::vec3_list(const std::string& key) {
  const nlohmann::json& v = at(key);
  if (!v.is_array()) fail(key, "expected an array of [x, y, z] points, got " + shown(v));
  std::vector<Vec3> out;
  for (size_t i = 0; i < v.size(); ++i) {
    const nlohmann::json& p = v[i];
    bool ok = p.is_array() && p.size() == 3;
    for (size_t c = 0; ok && c < 3; ++c) ok = p[c].is_number() && std::isfinite(p[c].get<double>());
    if (!ok) fail(key, "element " + std::to_string(i) + ": expected [x, y, z], got " + shown(p));
    out.emplace_back(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
  }
  return out;
}

void JsonObject::finish(const std::string& what) const {
  for (const auto& [key, v] : value_.items()) {
    if (used_.count(key)) continue;
    std::string valid;
    for (const auto& k : used_) valid += (valid.empty() ? "" : ", ") + k;
    fail(key, "unknown " + what + " (valid here: " + valid + ")");
  }
}

nlohmann::json read_json_file(const std::string& path) {
  if (const std::string why = input_file_problem(path, "cannot open the file: it does not exist"); !why.empty())
    throw SceneError(path + ": " + why);
  std::ifstream in(path);
  if (!in) throw SceneError(path + ": cannot open the file");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // Nesting deeper than any scene needs is refused (it could only be an
  // attack on the recursive destructor or a corrupt file).
  constexpr int kMaxDepth = 64;
  auto depth_guard = [&](int depth, nlohmann::json::parse_event_t, nlohmann::json&) {
    if (depth > kMaxDepth)
      throw SceneError(path + ": JSON nested deeper than " + std::to_string(kMaxDepth) +
                       " levels");
    return true;
  };
  try {
    return nlohmann::json::parse(text, depth_guard);
  } catch (const nlohmann::json::parse_error& e) {
    // Locate the byte offset as line:column.
    size_t line = 1, col = 1;
    for (size_t i = 0; i < e.byte && i < text.size(); ++i) {
      if (text[i] == '\n') {
        ++line;
        col = 1;
      } else {
        ++col;
      }
    }
    std::string what = e.what();
    const auto colon = what.find(": ");
    throw SceneError(path + ":" + std::to_string(line) + ":" + std::to_string(col) +
                     ": invalid JSON (" + (colon == std::string::npos ? what : what.substr(colon + 2)) +
                     ")");
  } catch (const nlohmann::json::exception& e) {
    // e.g. out_of_range 406, "number overflow parsing '1e400'" (no byte offset).
    std::string what = e.what();
    const auto bracket = what.find("] ");
    throw SceneError(path + ": invalid JSON (" + (bracket == std::string::npos ? what : what.substr(bracket + 2)) + ")");
  }
}

}  // namespace impulse
