// skip_at_rest: a rest-anchored MomentumGNN whose inputs at the momentum step
// are bitwise those of its rest pass (a body in free flight, undeformed)
// returns x_m without running the network, bit for bit what running it gives;
// on a deformed body the network runs as before.
#include <gtest/gtest.h>

#include "neural/momentum_gnn_stepper.hpp"
#include "tests/support/test_meshes.hpp"

namespace impulse::testing {
namespace {

constexpr int kLayers = 3;

std::unique_ptr<MomentumGnnStepper> anchored_gnn(NetworkBody body, bool skip_at_rest) {
  NetworkWeights w = random_weights(NetworkKind::MomentumGnn, body, 16, kLayers, 11, 0.05);
  w.rest_anchored = true;
  // Trained normalizations have nonzero means (the strains' about 1e-3), so a
  // strain of rounding size (1e-16) normalizes to the rest value's float; with
  // random_weights' zero means it would stay 1e-16 and never match the rest.
  w.edge_mean.setConstant(1e-3f);
  NeuralOptions o;
  o.skip_at_rest = skip_at_rest;
  return std::make_unique<MomentumGnnStepper>(std::make_shared<const NetworkWeights>(std::move(w)), o);
}

/// Steps `start` n times with the skip on and off; both must agree bit for
/// bit. Returns the layers the skipping stepper ran in each step.
std::vector<int> layers_run_with_skip(const Model& model, NetworkBody body, const State& start, int n) {
  auto skipping = anchored_gnn(body, true), running = anchored_gnn(body, false);
  State a = start, b = start, na, nb;
  std::vector<int> layers;
  for (int step = 0; step < n; ++step) {
    skipping->step(model, a, &na);
    running->step(model, b, &nb);
    EXPECT_TRUE(na.x == nb.x && na.v == nb.v) << "step " << step << " differs";
    EXPECT_EQ(running->last_stats().iterations, kLayers) << "the option off must run the network";
    layers.push_back(skipping->last_stats().iterations);
    std::swap(a, na);
    std::swap(b, nb);
  }
  return layers;
}

State translating(const Model& model) {
  State s = model.rest_state();
  for (int i = 0; i < s.v.rows(); ++i) s.v.row(i) << 0.4, 1.5, -0.2;
  return s;
}

TEST(SkipAtRest, AFallingUndeformedCubeIsSteppedWithoutTheNetwork) {
  const Model cube = cube_model(3, 0.3, {1e5, 0.3, 1000.0}, 0.01, Vec3(0.0, -9.81, 0.0));
  EXPECT_EQ(layers_run_with_skip(cube, NetworkBody::Solid, translating(cube), 5), std::vector<int>(5, 0));
}

TEST(SkipAtRest, AFlyingUndeformedSheetIsSteppedWithoutTheNetwork) {
  const Model sheet = sheet_model(6, 6, 0.5, 0.5);
  EXPECT_EQ(layers_run_with_skip(sheet, NetworkBody::Shell, translating(sheet), 5), std::vector<int>(5, 0));
}

// A skipped step leaves x = x_m, where v = (x - x_n) / dt already has the
// projection's target momenta: the projection is not run and moves no bit.
TEST(SkipAtRest, ASkippedStepKeepsTheMomentumStepsVelocitiesBitForBit) {
  const Model sheet = sheet_model(6, 6, 0.5, 0.5);
  auto skipping = anchored_gnn(NetworkBody::Shell, true);
  const State start = translating(sheet);
  State next;
  skipping->step(sheet, start, &next);
  ASSERT_EQ(skipping->last_stats().iterations, 0);
  const Positions v = (next.x - start.x) / sheet.dt();
  EXPECT_TRUE(next.v == v);
  EXPECT_GT(v.cwiseAbs().maxCoeff(), 0.1);
}

TEST(SkipAtRest, ADeformedBodyRunsTheNetwork) {
  const Model cube = cube_model(3, 0.3, {1e5, 0.3, 1000.0}, 0.01, Vec3::Zero());
  const State stretched = stretched_spinning(cube, 1.05);
  EXPECT_EQ(layers_run_with_skip(cube, NetworkBody::Solid, stretched, 3), std::vector<int>(3, kLayers));
}

}  // namespace
}  // namespace impulse::testing
