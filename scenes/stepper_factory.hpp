#pragma once
// Maps stepper names to steppers (docs/design.md: `ie`, `momentum-gnn`, `mgn`,
// `mgn-vp`, `ie-constrained`). Options come as a JSON object (the scene file's
// `steppers.<name>` section or the command line); unknown names and unknown or
// mistyped options are errors that list what is valid.
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/stepper.hpp"

namespace impulse {

class StepperConfigError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// The shipped weights a network stepper uses by default for a model's bodies
/// (assets/weights/{momentum_gnn,mgn}_{solid,cloth}.h5), or "" when none ship.
std::string default_weights(const std::string& stepper, const Model& model);

/// The options a scene gives stepper `name` (its `steppers.<name>` section) with
/// the weights filled in: `weights_override` when not empty, else the scene's
/// own, else the shipped default (for the network steppers).
nlohmann::json scene_stepper_options(const nlohmann::json& scene_stepper_options, const Model& model,
                                     const std::string& name, const std::string& weights_override = "");
/// Checks a scene's `steppers.<name>` options (names, types, and the weights
/// file when one is given) without needing weights for a network stepper: those
/// may come from the command line or the shipped defaults.
void validate_stepper_options(const std::string& name, const nlohmann::json& options,
                              const std::string& json_path);
/// Names of the steppers this build provides.
std::vector<std::string> stepper_names();

/// Creates a stepper. `json_path` prefixes error messages (e.g. "steppers.ie").
std::unique_ptr<Stepper> make_stepper(const std::string& name,
                                      const nlohmann::json& options = nlohmann::json::object(),
                                      const std::string& json_path = "");

}  // namespace impulse
