#include "scenes/stepper_factory.hpp"

#include <filesystem>

#include "io/input_file.hpp"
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

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

std::string at(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

double positive_number(const nlohmann::json& v, const std::string& where) {
  if (!v.is_number() || !(v.get<double>() > 0.0))
    throw StepperConfigError(where + ": expected a positive number, got " + v.dump());
  return v.get<double>();
}

NewtonOptions newton_options(const nlohmann::json& options, const std::string& path) {
  NewtonOptions o;
  for (const auto& [key, value] : options.items()) {
    const std::string where = at(path, key);
    if (key == "tolerance") {
      o.tolerance = positive_number(value, where);
    } else if (key == "max_iterations") {
      if (!value.is_number_integer() || value.get<int>() < 1)
        throw StepperConfigError(where + ": expected a positive integer, got " + value.dump());
      o.max_iterations = value.get<int>();
    } else if (key == "projection") {
      const std::string p = value.is_string() ? value.get<std::string>() : "";
      if (p == "always") o.projection = HessianProjection::Always;
      else if (p == "never") o.projection = HessianProjection::Never;
      else if (p == "adaptive") o.projection = HessianProjection::Adaptive;
      else if (p == "shifted") o.projection = HessianProjection::Shifted;
      else
        throw StepperConfigError(where + ": expected \"always\", \"adaptive\", \"never\" or \"shifted\", got " +
                                 value.dump());
    } else {
      throw StepperConfigError(where + ": unknown option for the ie stepper (valid: tolerance, "
                               "max_iterations, projection)");
    }
  }
  return o;
}

int integer_in(const nlohmann::json& v, const std::string& where, int lo, int hi) {
  if (!v.is_number_integer() || v.get<int64_t>() < lo || v.get<int64_t>() > hi)
    throw StepperConfigError(where + ": expected an integer from " + std::to_string(lo) + " to " +
                             std::to_string(hi) + ", got " + v.dump());
  return v.get<int>();
}

QuasiNewtonOptions quasi_newton_options(const nlohmann::json& options, const std::string& path) {
  QuasiNewtonOptions o;
  for (const auto& [key, value] : options.items()) {
    const std::string where = at(path, key);
    if (key == "iterations") o.iterations = integer_in(value, where, 1, 100000);
    else if (key == "tolerance") o.tolerance = positive_number(value, where);
    else if (key == "max_iterations") o.max_iterations = integer_in(value, where, 1, 100000);
    else if (key == "window") o.window = integer_in(value, where, 0, 100);
    else
      throw StepperConfigError(where + ": unknown option for the ie-qn stepper (valid: iterations, tolerance, "
                               "max_iterations, window)");
  }
  if (options.contains("iterations") && (options.contains("tolerance") || options.contains("max_iterations")))
    throw StepperConfigError(at(path, "iterations") +
                             ": a fixed iteration count excludes tolerance and max_iterations (give one or the other)");
  return o;
}

ConstrainedOptions constrained_options(const nlohmann::json& options, const std::string& path) {
  ConstrainedOptions o;
  for (const auto& [key, value] : options.items()) {
    const std::string where = at(path, key);
    if (key == "tolerance") {
      o.tolerance = positive_number(value, where);
    } else if (key == "max_iterations" || key == "print_level") {
      if (!value.is_number_integer() || value.get<int>() < (key == "print_level" ? 0 : 1))
        throw StepperConfigError(where + ": expected a " + (key == "print_level" ? "non-negative" : "positive") +
                                 " integer, got " + value.dump());
      (key == "print_level" ? o.print_level : o.max_iterations) = value.get<int>();
    } else if (key == "linear_solver") {
      if (!value.is_string()) throw StepperConfigError(where + ": expected a string (Debian's Ipopt has \"mumps\")");
      o.linear_solver = value.get<std::string>();
    } else if (key == "ie") {
      if (!value.is_object()) throw StepperConfigError(where + ": expected the warm-start ie options");
      o.warm_start = newton_options(value, where);
    } else {
      throw StepperConfigError(where + ": unknown option for the ie-constrained stepper (valid: tolerance, "
                               "max_iterations, linear_solver, print_level, ie)");
    }
  }
  return o;
}

/// Parses a network stepper's options; `weights` gets the weights file ("" if not given).
NeuralOptions neural_options(const std::string& name, const nlohmann::json& options, const std::string& path,
                             std::string& weights) {
  NeuralOptions o;
  o.velocity_projection = name != "mgn";
  weights.clear();
  for (const auto& [key, value] : options.items()) {
    const std::string where = at(path, key);
    if (key == "weights") {
      if (!value.is_string()) throw StepperConfigError(where + ": expected a file name, got " + value.dump());
      weights = value.get<std::string>();
    } else if (key == "velocity_projection") {
      if (!value.is_boolean()) throw StepperConfigError(where + ": expected true or false");
      o.velocity_projection = value.get<bool>();
    } else if (key == "allow_out_of_range") {
      if (!value.is_boolean()) throw StepperConfigError(where + ": expected true or false");
      o.allow_out_of_range = value.get<bool>();
    } else if (key == "contact_after_network") {
      if (!value.is_boolean()) throw StepperConfigError(where + ": expected true or false");
      o.contact_after_network = value.get<bool>();
    } else if (key == "contact_iterations") {
      if (!value.is_number_integer() || value.get<int64_t>() < 1 || value.get<int64_t>() > 1000)
        throw StepperConfigError(where + ": expected an integer from 1 to 1000, got " + value.dump());
      o.contact_iterations = value.get<int>();
    } else if (key == "contact_spread_rings") {
      if (!value.is_number_integer() || value.get<int64_t>() < 0 || value.get<int64_t>() > 20)
        throw StepperConfigError(where + ": expected an integer from 0 to 20, got " + value.dump());
      o.contact_spread_rings = value.get<int>();
    } else if (key == "refine_iterations") {
      o.refine_iterations = integer_in(value, where, 0, 100000);
    } else if (key == "bf16") {
      if (!value.is_boolean()) throw StepperConfigError(where + ": expected true or false");
      o.bf16 = value.get<bool>();
      if (o.bf16 && !bf16_products_supported())
        throw StepperConfigError(where + ": this CPU has no AVX-512 BF16, which the bf16 products need");
    } else {
      throw StepperConfigError(where + ": unknown option for the " + name +
                               " stepper (valid: weights, velocity_projection, allow_out_of_range, "
                               "contact_after_network, contact_iterations, contact_spread_rings, refine_iterations, bf16)");
    }
  }
  return o;
}

std::unique_ptr<Stepper> neural_stepper(const std::string& name, const nlohmann::json& options,
                                        const std::string& path, WeightsCache* cache) {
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

void validate_stepper_options(const std::string& name, const nlohmann::json& options,
                              const std::string& json_path) {
  const bool network = name == "momentum-gnn" || name == "mgn" || name == "mgn-vp";
  if (!network || !options.is_object()) {  // make_stepper refuses options that are not an object
    make_stepper(name, options, json_path);
    return;
  }
  std::string weights;
  neural_options(name, options, json_path, weights);
  if (weights.empty()) return;  // the weights come later (the command line or the shipped ones)
  if (const std::string why = input_file_problem(weights, "no such weights file"); !why.empty())
    throw StepperConfigError(at(json_path, "weights") + ": " + weights + ": " + why);
}

std::vector<std::string> stepper_names() { return {"ie", "ie-qn", "momentum-gnn", "mgn", "mgn-vp", "ie-constrained"}; }

std::unique_ptr<Stepper> make_stepper(const std::string& name, const nlohmann::json& options,
                                      const std::string& json_path, WeightsCache* weights) {
  if (!options.is_object())
    throw StepperConfigError((json_path.empty() ? "stepper options" : json_path) +
                             ": expected an object, got " + options.dump());
  if (name == "ie") return std::make_unique<ImplicitEulerStepper>(newton_options(options, json_path));
  if (name == "ie-qn") return std::make_unique<QuasiNewtonStepper>(quasi_newton_options(options, json_path));
  if (name == "ie-constrained")
    return std::make_unique<ConstrainedImplicitEulerStepper>(constrained_options(options, json_path));
  if (name == "momentum-gnn" || name == "mgn" || name == "mgn-vp")
    return neural_stepper(name, options, json_path, weights);
  throw StepperConfigError("unknown stepper '" + name + "' (valid: " + joined(stepper_names()) +
                           ")");
}

}  // namespace impulse
