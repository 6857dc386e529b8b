#include "scenes/stepper_factory.hpp"

#include <filesystem>

#include "io/install_layout.hpp"
#include "io/weights_file.hpp"
#include "neural/matrix_product.hpp"
#include "neural/mesh_graph_net_stepper.hpp"
#include "neural/momentum_gnn_stepper.hpp"
#include "sim/constrained_implicit_euler_stepper.hpp"
#include "sim/implicit_euler_stepper.hpp"
#include "sim/quasi_newton_stepper.hpp"

namespace impulse {
namespace {

std::string at(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::unique_ptr<Stepper> neural_stepper(const std::string& name, const nlohmann::json& options,
                                        const std::string& path, WeightsCache* cache) {
  start_matrix_kernel_setup();  // behind the weights' read and the model's binding
  std::string weights;
  const NeuralOptions o = neural_options(name, options, path, weights);
  if (weights.empty())
    throw StepperConfigError(
        "the " + name + " stepper needs weights: pass --weights FILE or set " + at(path, "weights") +
        " (make untrained ones with `impulse weights init`, or train them: docs/training.md)");
  const NetworkKind kind = name == "momentum-gnn" ? NetworkKind::MomentumGnn : NetworkKind::MeshGraphNet;
  try {
    WeightsCache own;
    const auto w = (cache ? cache : &own)->get(weights, kind);
    if (kind == NetworkKind::MomentumGnn) return std::make_unique<MomentumGnnStepper>(w, o);
    return std::make_unique<MeshGraphNetStepper>(w, o);
  } catch (const std::invalid_argument& e) {
    throw StepperConfigError(at(path, "weights") + ": " + e.what());
  }
}

}  // namespace

std::shared_ptr<const NetworkWeights> WeightsCache::get(const std::string& file, NetworkKind kind) {
  auto& slot = loaded_[{file, kind}];
  if (!slot) {
    ++reads_;
    try {
      slot = std::make_shared<const NetworkWeights>(read_weights(file, kind));
    } catch (...) {
      loaded_.erase({file, kind});
      throw;
    }
  }
  return slot;
}

std::string default_weights(const std::string& stepper, const Model& model) {
  if (stepper == "ie" || stepper == "ie-qn" || stepper == "ie-constrained" || model.bodies().empty()) return "";
  const std::string net = stepper == "momentum-gnn" ? "momentum_gnn" : "mgn";
  const std::string body = model.bodies()[0].kind == BodyKind::Solid ? "solid" : "cloth";
  const std::filesystem::path p = shipped_weights_dir() / (net + "_" + body + ".h5");
  std::error_code ec;
  return std::filesystem::is_regular_file(p, ec) ? p.string() : "";
}

nlohmann::json scene_stepper_options(const nlohmann::json& scene_stepper_options, const Model& model,
                                     const std::string& name, const std::string& weights_override) {
  nlohmann::json options = scene_stepper_options.value(name, nlohmann::json::object());
  if (!weights_override.empty()) options["weights"] = weights_override;
  if (!options.contains("weights")) {
    const std::string shipped = default_weights(name, model);
    if (!shipped.empty()) options["weights"] = shipped;
  }
  return options;
}

std::unique_ptr<Stepper> make_stepper(const std::string& name, const nlohmann::json& options,
                                      const std::string& json_path, WeightsCache* weights) {
  if (!options.is_object())
    throw StepperConfigError((json_path.empty() ? "stepper options" : json_path) +
                             ": expected an object, got " + options.dump());
  if (name == "ie") return std::make_unique<ImplicitEulerStepper>(newton_options(options, json_path));
  if (name == "ie-qn") return std::make_unique<QuasiNewtonStepper>(quasi_newton_options(options, json_path));
  if (name == "ie-constrained")
    return std::make_unique<ConstrainedImplicitEulerStepper>(constrained_options(options, json_path));
  if (is_network_stepper(name)) return neural_stepper(name, options, json_path, weights);
  throw unknown_stepper(name);
}

}  // namespace impulse
