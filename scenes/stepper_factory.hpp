#pragma once
// Maps stepper names to steppers (docs/design.md: `ie`, `ie-qn`, `momentum-gnn`,
// `mgn`, `mgn-vp`, `ie-constrained`), their options read by
// scene_format/stepper_options.hpp, and the network weights they load.
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "neural/network_weights.hpp"
#include "scene_format/stepper_options.hpp"  // StepperConfigError, stepper_names, the option readers
#include "sim/stepper.hpp"

namespace impulse {

/// The network weights one command has read, by file and network kind, so that
/// each weights file is read (and checked) once per command, however many
/// steppers, settings and checks use it (`impulse compare` builds a family's
/// settings from one file). Owned by the command and passed to make_stepper;
/// nothing else keeps it.
class WeightsCache {
 public:
  /// The weights in `file` for a `kind` network, read on first use; read errors
  /// are read_weights' (io/weights_file.hpp) and are not cached.
  std::shared_ptr<const NetworkWeights> get(const std::string& file, NetworkKind kind);
  /// How many files were read (for the tests).
  int reads() const { return reads_; }

 private:
  std::map<std::pair<std::string, NetworkKind>, std::shared_ptr<const NetworkWeights>> loaded_;
  int reads_ = 0;
};

/// The shipped weights a network stepper uses by default for a model's bodies
/// (assets/weights/{momentum_gnn,mgn}_{solid,cloth}.h5), or "" when none ship.
std::string default_weights(const std::string& stepper, const Model& model);

/// The options a scene gives stepper `name` (its `steppers.<name>` section) with
/// the weights filled in: `weights_override` when not empty, else the scene's
/// own, else the shipped default (for the network steppers).
nlohmann::json scene_stepper_options(const nlohmann::json& scene_stepper_options, const Model& model,
                                     const std::string& name, const std::string& weights_override = "");
/// Creates a stepper. `json_path` prefixes error messages (e.g. "steppers.ie").
/// Network weights come from `weights` when given (read there once), else
/// from the file directly.
std::unique_ptr<Stepper> make_stepper(const std::string& name,
                                      const nlohmann::json& options = nlohmann::json::object(),
                                      const std::string& json_path = "", WeightsCache* weights = nullptr);

}  // namespace impulse
