#include "scenes/stepper_factory.hpp"

#include "sim/implicit_euler_stepper.hpp"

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
      else
        throw StepperConfigError(where + ": expected \"always\", \"adaptive\" or \"never\", got " +
                                 value.dump());
    } else {
      throw StepperConfigError(where + ": unknown option for the ie stepper (valid: tolerance, "
                               "max_iterations, projection)");
    }
  }
  return o;
}

}  // namespace

std::vector<std::string> stepper_names() { return {"ie"}; }

std::unique_ptr<Stepper> make_stepper(const std::string& name, const nlohmann::json& options,
                                      const std::string& json_path) {
  if (!options.is_object())
    throw StepperConfigError((json_path.empty() ? "stepper options" : json_path) +
                             ": expected an object, got " + options.dump());
  if (name == "ie") return std::make_unique<ImplicitEulerStepper>(newton_options(options, json_path));
  throw StepperConfigError("unknown stepper '" + name + "' (valid: " + joined(stepper_names()) +
                           ")");
}

}  // namespace impulse
