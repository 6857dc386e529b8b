// StepStats::neural, where a network step's time goes: every phase a step runs
// is timed, a phase it does not run stays zero, the parts fit inside the step's
// total (they are disjoint intervals of it), and they are reset every step.
#include <gtest/gtest.h>

#include <numeric>

#include "neural/mesh_graph_net_stepper.hpp"
#include "neural/momentum_gnn_stepper.hpp"
#include "scenes/scene_builder.hpp"
#include "sim/implicit_euler_stepper.hpp"

namespace impulse::testing {
namespace {

/// A box of tets falling onto the ground plane, in contact from the first step.
BuiltScene box_on_ground() {
  nlohmann::json scene = {
      {"time", {{"dt", 0.01}, {"steps", 5}}},
      {"bodies",
       {{{"type", "solid"},
         {"mesh", {{"primitive", "box"}, {"size", {0.2, 0.2, 0.2}}, {"resolution", 0.1}}},
         {"transform", {{"translation", {0, 0.1, 0}}}}}}},
      {"colliders", {{{"type", "plane"}}}}};
  return build_scene(parse_scene(scene, "t.json"));
}

double sum_of_phases(const NeuralPhaseTimes& t) {
  return t.momentum_step_ms + t.features_ms + t.network_ms() + t.impulse_ms + t.line_search_ms + t.contact_ms +
         t.refine_ms + t.projection_ms;
}

TEST(StepPhases, EveryPhaseOfAMomentumGnnStepIsTimedInsideItsTotal) {
  const BuiltScene scene = box_on_ground();
  const int layers = 3;
  auto w = std::make_shared<const NetworkWeights>(
      random_weights(NetworkKind::MomentumGnn, NetworkBody::Solid, 16, layers, 3, 0.01));
  NeuralOptions options;
  options.refine_iterations = 1;
  MomentumGnnStepper stepper(w, options);
  State s = scene.initial, next;
  for (int n = 0; n < 2; ++n) {
    stepper.step(scene.model, s, &next);
    std::swap(s, next);
    const StepStats& st = stepper.last_stats();
    const NeuralPhaseTimes& t = st.neural;
    for (const auto& [name, ms] : {std::pair{"momentum_step", t.momentum_step_ms}, {"features", t.features_ms},
                                   {"matmul", t.matmul_ms}, {"pointwise", t.pointwise_ms},
                                   {"gather_scatter", t.gather_scatter_ms}, {"impulse", t.impulse_ms},
                                   {"line_search", t.line_search_ms}, {"contact", t.contact_ms}, {"refine", t.refine_ms},
                                   {"projection", t.projection_ms}})
      EXPECT_GT(ms, 0.0) << name << " at step " << n;
    ASSERT_EQ(int(t.layer_ms.size()), layers) << "one entry per layer, not accumulated over steps";
    for (double ms : t.layer_ms) EXPECT_GT(ms, 0.0);
    EXPECT_LE(sum_of_phases(t), st.total_ms);
    EXPECT_LE(std::accumulate(t.layer_ms.begin(), t.layer_ms.end(), 0.0), st.total_ms);
  }
}

TEST(StepPhases, PhasesAStepDoesNotRunStayZero) {
  const BuiltScene scene = box_on_ground();
  auto w = std::make_shared<const NetworkWeights>(
      random_weights(NetworkKind::MeshGraphNet, NetworkBody::Solid, 16, 2, 3, 0.01));
  NeuralOptions options;
  options.contact_after_network = false;
  options.line_search = false;
  MeshGraphNetStepper mgn(w, options);
  State next;
  mgn.step(scene.model, scene.initial, &next);
  const NeuralPhaseTimes& t = mgn.last_stats().neural;
  EXPECT_EQ(t.contact_ms, 0.0);
  EXPECT_EQ(t.refine_ms, 0.0);
  EXPECT_EQ(t.line_search_ms, 0.0);
  EXPECT_GT(t.matmul_ms, 0.0);
  EXPECT_GT(t.features_ms, 0.0);
  EXPECT_LE(sum_of_phases(t), mgn.last_stats().total_ms);

  ImplicitEulerStepper ie;
  ie.step(scene.model, scene.initial, &next);
  EXPECT_EQ(sum_of_phases(ie.last_stats().neural), 0.0) << "not a network step";
  EXPECT_TRUE(ie.last_stats().neural.layer_ms.empty());
}

}  // namespace
}  // namespace impulse::testing
