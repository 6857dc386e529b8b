#include "scene_format/stepper_options.hpp"

#include "io/input_file.hpp"
#include "neural/matrix_product.hpp"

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

}  // namespace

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

namespace {

int integer_in(const nlohmann::json& v, const std::string& where, int lo, int hi) {
  if (!v.is_number_integer() || v.get<int64_t>() < lo || v.get<int64_t>() > hi)
    throw StepperConfigError(where + ": expected an integer from " + std::to_string(lo) + " to " +
                             std::to_string(hi) + ", got " + v.dump());
  return v.get<int>();
}

}  // namespace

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

StepperConfigError unknown_stepper(const std::string& name) {
  return StepperConfigError("unknown stepper '" + name + "' (valid: " + joined(stepper_names()) + ")");
}

void validate_stepper_options(const std::string& name, const nlohmann::json& options,
                              const std::string& json_path) {
  const bool network = name == "momentum-gnn" || name == "mgn" || name == "mgn-vp";
  if (!options.is_object())
    throw StepperConfigError((json_path.empty() ? "stepper options" : json_path) + ": expected an object, got " +
                             options.dump());
  if (name == "ie") newton_options(options, json_path);
  else if (name == "ie-qn") quasi_newton_options(options, json_path);
  else if (name == "ie-constrained") constrained_options(options, json_path);
  else if (!network) throw unknown_stepper(name);
  if (!network) return;
  std::string weights;
  neural_options(name, options, json_path, weights);
  if (weights.empty()) return;  // the weights come later (the command line or the shipped ones)
  if (const std::string why = input_file_problem(weights, "no such weights file"); !why.empty())
    throw StepperConfigError(at(json_path, "weights") + ": " + weights + ": " + why);
}

std::vector<std::string> stepper_names() { return {"ie", "ie-qn", "momentum-gnn", "mgn", "mgn-vp", "ie-constrained"}; }

}  // namespace impulse
