#include "scene_format/stepper_settings.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace impulse {
namespace {

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, sep);) out.push_back(item);
  if (!s.empty() && s.back() == sep) out.push_back("");
  return out;
}

nlohmann::json parse_value(const std::string& text) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error&) {
    return text;  // a bare word: a string
  }
}

std::string value_text(const nlohmann::json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

/// Every combination of the keys' values, the first key varying slowest.
void expand(const std::string& name, const std::vector<std::pair<std::string, std::vector<nlohmann::json>>>& keys,
            size_t k, nlohmann::json options, std::string label, std::vector<SettingSpec>* out) {
  if (k == keys.size()) {
    out->push_back({name, label, options});
    return;
  }
  for (const nlohmann::json& v : keys[k].second) {
    nlohmann::json o = options;
    o[keys[k].first] = v;
    expand(name, keys, k + 1, o, label + " " + keys[k].first + "=" + value_text(v), out);
  }
}

}  // namespace

std::vector<SettingSpec> parse_stepper_settings(const std::string& list, const std::vector<std::string>& steppers) {
  std::vector<SettingSpec> out;
  for (const std::string& entry : split(list, ',')) {
    if (entry.empty()) continue;
    const std::vector<std::string> parts = split(entry, ':');
    const std::string& name = parts[0];
    if (std::find(steppers.begin(), steppers.end(), name) == steppers.end()) {
      std::string valid;
      for (const auto& v : steppers) valid += (valid.empty() ? "" : ", ") + v;
      throw std::invalid_argument("unknown stepper '" + name + "' (valid: " + valid + ")");
    }
    std::vector<std::pair<std::string, std::vector<nlohmann::json>>> keys;
    for (size_t i = 1; i < parts.size(); ++i) {
      const auto eq = parts[i].find('=');
      if (eq == std::string::npos || eq == 0)
        throw std::invalid_argument("'" + entry + "': expected KEY=VALUE[|VALUE...] after ':', got '" + parts[i] + "'");
      const std::string key = parts[i].substr(0, eq);
      for (const auto& [k, unused] : keys)
        if (k == key) throw std::invalid_argument("'" + entry + "': option '" + key + "' given twice");
      std::vector<nlohmann::json> values;
      for (const std::string& v : split(parts[i].substr(eq + 1), '|')) {
        if (v.empty()) throw std::invalid_argument("'" + entry + "': option '" + key + "' has an empty value");
        values.push_back(parse_value(v));
      }
      keys.push_back({key, values});
    }
    expand(name, keys, 0, nlohmann::json::object(), name, &out);
  }
  return out;
}

}  // namespace impulse
