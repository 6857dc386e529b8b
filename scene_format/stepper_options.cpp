#include "scene_format/stepper_options.hpp"

#include <limits>

#include "io/input_file.hpp"
#include "io/json_reader.hpp"
#include "neural/matrix_product.hpp"

namespace impulse {
namespace {

constexpr int kNoLimit = std::numeric_limits<int>::max();

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

std::string at(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

/// read(JsonObject) on `options` at `path`; the JsonObject's errors (the one
/// reading style of scene files, io/json_reader.hpp) as StepperConfigError.
template <typename Read>
auto read_options(const nlohmann::json& options, const std::string& path, Read read) {
  try {
    return read(JsonObject(options, path, ""));
  } catch (const SceneError& e) {
    throw StepperConfigError(e.what());
  }
}

NewtonOptions read_newton(JsonObject c) {
  NewtonOptions o;
  o.tolerance = c.positive("tolerance", o.tolerance);
  o.max_iterations = c.integer("max_iterations", o.max_iterations, 1, kNoLimit);
  const std::string p = c.choice("projection", "adaptive", {"always", "adaptive", "never", "shifted"});
  o.projection = p == "always"  ? HessianProjection::Always
                 : p == "never" ? HessianProjection::Never
                 : p == "shifted" ? HessianProjection::Shifted
                                  : HessianProjection::Adaptive;
  c.finish("option for the ie stepper");
  return o;
}

QuasiNewtonOptions read_quasi_newton(JsonObject c) {
  QuasiNewtonOptions o;
  if (c.has("iterations") && (c.has("tolerance") || c.has("max_iterations")))
    c.fail("iterations", "a fixed iteration count excludes tolerance and max_iterations (give one or the other)");
  o.iterations = c.integer("iterations", o.iterations, 1, 100000);
  o.tolerance = c.positive("tolerance", o.tolerance);
  o.max_iterations = c.integer("max_iterations", o.max_iterations, 1, 100000);
  o.window = c.integer("window", o.window, 0, 100);
  c.finish("option for the ie-qn stepper");
  return o;
}

ConstrainedOptions read_constrained(JsonObject c) {
  ConstrainedOptions o;
  o.tolerance = c.positive("tolerance", o.tolerance);
  o.max_iterations = c.integer("max_iterations", o.max_iterations, 1, kNoLimit);
  o.print_level = c.integer("print_level", o.print_level, 0, 12);
  o.linear_solver = c.string("linear_solver", o.linear_solver);
  if (auto ie = c.optional_object("ie")) o.warm_start = read_newton(std::move(*ie));
  c.finish("option for the ie-constrained stepper");
  return o;
}

NeuralOptions read_neural(const std::string& name, JsonObject c, std::string* weights) {
  NeuralOptions o;
  *weights = c.string("weights", "");
  o.velocity_projection = c.boolean("velocity_projection", name != "mgn");
  o.allow_out_of_range = c.boolean("allow_out_of_range", o.allow_out_of_range);
  o.contact_after_network = c.boolean("contact_after_network", o.contact_after_network);
  o.contact_iterations = c.integer("contact_iterations", o.contact_iterations, 1, 1000);
  o.contact_compliance = c.boolean("contact_compliance", o.contact_compliance);
  if (const std::string conflict = contact_compliance_conflict(o); !conflict.empty())
    c.fail("contact_compliance", conflict);
  o.contact_spread_rings = c.integer("contact_spread_rings", o.contact_spread_rings, 0, 20);
  o.refine_iterations = c.integer("refine_iterations", o.refine_iterations, 0, 100000);
  o.line_search = c.boolean("line_search", o.line_search);
  o.bf16 = c.boolean("bf16", o.bf16);
  o.skip_at_rest = c.boolean("skip_at_rest", o.skip_at_rest);
  if (o.bf16 && !bf16_products_supported())
    c.fail("bf16", "this CPU has no AVX-512 BF16, which the bf16 products need");
  c.finish("option for the " + name + " stepper");
  return o;
}

}  // namespace

NewtonOptions newton_options(const nlohmann::json& options, const std::string& path) {
  return read_options(options, path, read_newton);
}

QuasiNewtonOptions quasi_newton_options(const nlohmann::json& options, const std::string& path) {
  return read_options(options, path, read_quasi_newton);
}

ConstrainedOptions constrained_options(const nlohmann::json& options, const std::string& path) {
  return read_options(options, path, read_constrained);
}

NeuralOptions neural_options(const std::string& name, const nlohmann::json& options, const std::string& path,
                             std::string& weights) {
  return read_options(options, path, [&](JsonObject c) { return read_neural(name, std::move(c), &weights); });
}

StepperConfigError unknown_stepper(const std::string& name) {
  return StepperConfigError("unknown stepper '" + name + "' (valid: " + joined(stepper_names()) + ")");
}

void validate_stepper_options(const std::string& name, const nlohmann::json& options,
                              const std::string& json_path) {
  const bool network = is_network_stepper(name);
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

bool is_network_stepper(const std::string& name) {
  return name == "momentum-gnn" || name == "mgn" || name == "mgn-vp";
}

std::vector<std::string> stepper_names() { return {"ie", "ie-qn", "momentum-gnn", "mgn", "mgn-vp", "ie-constrained"}; }

}  // namespace impulse
