#pragma once
// The stepper settings of `impulse compare --steppers`: a comma-separated list
// of NAME[:KEY=V1|V2|...[:KEY=...]], each entry a family of settings of one
// stepper, one setting per combination of the listed option values, e.g.
//
//   ie,ie-qn:iterations=1|2|5|10,momentum-gnn:refine_iterations=0|1|2|5
//
// Values are JSON (numbers, true/false, "strings"; a bare word is a string).
// The options are merged over the scene's options for that stepper and checked
// by the stepper factory (errors name the setting). docs/cli.md.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace impulse {

struct SettingSpec {
  std::string name;        ///< the stepper, e.g. "ie-qn"
  std::string label;       ///< e.g. "ie-qn iterations=5", or the name alone without options
  nlohmann::json options;  ///< the option values of this setting (merged over the scene's later)
};

/// Parses the --steppers list. Throws std::invalid_argument naming the entry
/// for an unknown stepper, a malformed KEY=VALUES, an empty value or a repeated key.
std::vector<SettingSpec> parse_stepper_settings(const std::string& list, const std::vector<std::string>& steppers);

}  // namespace impulse
