#include "tests/scenes/paper_scene_rollout.hpp"

#include "scenes/stepper_factory.hpp"
#include "sim/diagnostics.hpp"

namespace impulse::testing {

Vec3 SceneRollout::com(size_t k) const {
  return center_of_mass(scene.model.masses(), states[k].x, first_vertex, vertex_end);
}

Vec3 SceneRollout::linear_momentum(size_t k) const {
  return impulse::linear_momentum(scene.model.masses(), states[k].v, first_vertex, vertex_end);
}

Vec3 SceneRollout::angular_momentum(size_t k) const {
  return impulse::angular_momentum(scene.model.masses(), states[k].x, states[k].v, com(k), first_vertex,
                                   vertex_end);
}

double SceneRollout::kinetic(size_t k) const {
  double e = 0.0;
  for (int i = first_vertex; i < vertex_end; ++i)
    e += 0.5 * scene.model.masses()[i] * states[k].v.row(i).squaredNorm();
  return e;
}

double SceneRollout::penetration(size_t k) const {
  return scene.model.contact() ? scene.model.contact()->statistics(states[k].x, states[k].t).max_penetration : 0.0;
}

SceneRollout roll_out(const std::filesystem::path& scene_file, const std::string& stepper_name, int steps) {
  SceneRollout r{load_scene(scene_file), {}, 0, 0};
  r.vertex_end = r.scene.model.bodies()[0].vertex_count;
  auto options = scene_stepper_options(r.scene.spec.stepper_options, r.scene.model, stepper_name);
#ifdef IMPULSE_PAPER_BF16
  // The bf16 variant (label "bf16"): the network steppers' products in
  // bfloat16 (NeuralOptions::bf16); `ie` is not a network and stays as it is.
  if (stepper_name != "ie") options["bf16"] = true;
#endif
  const auto stepper = make_stepper(stepper_name, options, "steppers." + stepper_name);
  stepper->prepare(r.scene.model);
  const int n = steps > 0 ? steps : r.scene.spec.steps;
  r.states.reserve(n + 1);
  r.states.push_back(r.scene.initial);
  State next;
  for (int k = 0; k < n; ++k) {
    stepper->step(r.scene.model, r.states.back(), &next);
    r.states.push_back(next);
  }
  return r;
}

}  // namespace impulse::testing
