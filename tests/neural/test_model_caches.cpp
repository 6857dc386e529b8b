// The steppers cache per-model work (potentials, factorization patterns, mesh
// graphs) keyed by Model::id(), not by the model's address: a model assigned
// new contents in place (the same address, as a new model allocated where a
// freed one was) is bound afresh, and steps as with a new stepper, bit for bit.
#include <gtest/gtest.h>

#include <functional>

#include "neural/momentum_gnn_stepper.hpp"
#include "sim/constrained_implicit_euler_stepper.hpp"
#include "sim/implicit_euler_stepper.hpp"
#include "sim/implicit_midpoint_stepper.hpp"
#include "sim/quasi_newton_stepper.hpp"
#include "tests/support/test_meshes.hpp"

namespace impulse::testing {
namespace {

TEST(ModelIdentity, EveryModelCopyAndAssignmentHasItsOwnId) {
  Model a = cube_model(2, 0.2, {1e5, 0.3, 1000.0}, 0.01, Vec3::Zero());
  const Model b = a;
  EXPECT_NE(a.id(), b.id());
  EXPECT_NE(a.id(), 0u);
  const auto before = a.id();
  a = b;
  EXPECT_NE(a.id(), before) << "new contents, new id";
  EXPECT_NE(a.id(), b.id());
}

using Factory = std::function<std::unique_ptr<Stepper>()>;

std::unique_ptr<Stepper> momentum_gnn() {
  static const auto w = std::make_shared<const NetworkWeights>(
      random_weights(NetworkKind::MomentumGnn, NetworkBody::Solid, 8, 2, 3, 0.01));
  return std::make_unique<MomentumGnnStepper>(w, NeuralOptions{});
}

class ModelCaches : public ::testing::TestWithParam<std::pair<const char*, Factory>> {};

TEST_P(ModelCaches, AModelGivenNewContentsInPlaceIsBoundAfresh) {
  const Factory& make = GetParam().second;
  Model model = cube_model(2, 0.2, {1e5, 0.3, 1000.0}, 0.01, Vec3(0, -9.81, 0));
  const std::unique_ptr<Stepper> reused = make();
  State next;
  reused->step(model, model.rest_state(), &next);
  // Same address, another mesh (27 -> 64 vertices) and material.
  model = cube_model(3, 0.3, {3e5, 0.4, 800.0}, 0.01, Vec3(0, -9.81, 0));
  State start = model.rest_state();
  start.v.col(0).setConstant(0.5);
  State from_reused, from_fresh;
  reused->step(model, start, &from_reused);
  make()->step(model, start, &from_fresh);
  ASSERT_EQ(from_reused.x.rows(), model.vertex_count());
  EXPECT_EQ(from_reused.x, from_fresh.x) << GetParam().first;
  EXPECT_EQ(from_reused.v, from_fresh.v) << GetParam().first;
}

INSTANTIATE_TEST_SUITE_P(
    Steppers, ModelCaches,
    ::testing::Values(
        std::pair<const char*, Factory>{"ie", [] { return std::make_unique<ImplicitEulerStepper>(); }},
        std::pair<const char*, Factory>{"ie_qn", [] { return std::make_unique<QuasiNewtonStepper>(); }},
        std::pair<const char*, Factory>{"midpoint", [] { return std::make_unique<ImplicitMidpointStepper>(); }},
        std::pair<const char*, Factory>{"ie_constrained",
                                        [] { return std::make_unique<ConstrainedImplicitEulerStepper>(); }},
        std::pair<const char*, Factory>{"momentum_gnn", momentum_gnn}),
    [](const auto& p) { return std::string(p.param.first); });

}  // namespace
}  // namespace impulse::testing
