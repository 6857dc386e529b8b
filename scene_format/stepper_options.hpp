#pragma once
// The options of each stepper (docs/cli.md, docs/scene-format.md "Steppers"):
// a JSON object (the scene file's `steppers.<name>` section, a compare
// setting, or the command line) read into the stepper's options struct.
// Unknown names and unknown or mistyped options are errors that name the
// JSON path and list what is valid. Reading options needs neither weights nor
// the mesher; scenes/stepper_factory.hpp builds the steppers from them.
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "neural/neural_stepper.hpp"
#include "sim/constrained_implicit_euler_stepper.hpp"
#include "sim/newton_solver.hpp"
#include "sim/quasi_newton_solver.hpp"

namespace impulse {

class StepperConfigError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Names of the steppers this build provides.
std::vector<std::string> stepper_names();
/// Whether `name` is one of the network steppers (momentum-gnn, mgn, mgn-vp).
bool is_network_stepper(const std::string& name);
/// The error for a stepper name that is none of stepper_names().
StepperConfigError unknown_stepper(const std::string& name);

/// Each stepper's options; `path` (e.g. "steppers.ie") prefixes error messages.
NewtonOptions newton_options(const nlohmann::json& options, const std::string& path);             ///< ie
QuasiNewtonOptions quasi_newton_options(const nlohmann::json& options, const std::string& path);  ///< ie-qn
ConstrainedOptions constrained_options(const nlohmann::json& options, const std::string& path);   ///< ie-constrained
/// momentum-gnn, mgn, mgn-vp (`name`); `weights` gets the weights file ("" if not given).
NeuralOptions neural_options(const std::string& name, const nlohmann::json& options, const std::string& path,
                             std::string& weights);

/// Checks a scene's `steppers.<name>` options (names, types, and that a weights
/// file, when one is given, exists) without reading weights: the command that
/// builds the stepper reads them once (`impulse validate` builds every network
/// stepper a scene configures, so a broken file is still found there).
void validate_stepper_options(const std::string& name, const nlohmann::json& options,
                              const std::string& json_path);

}  // namespace impulse
