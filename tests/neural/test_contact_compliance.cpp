// ContactCompliance (neural/contact_compliance.hpp): the contact forces after a
// network pass solve the penalty's complementarity problem through the body's
// rest-state linear response, and carry exactly the contact impulse.
#include <gtest/gtest.h>

#include "neural/contact_compliance.hpp"
#include "scenes/scene_builder.hpp"
#include "sim/model.hpp"
#include "sim/stepper.hpp"

namespace impulse::testing {
namespace {

BuiltScene block_on_the_ground(double youngs_modulus = 5e4) {
  const nlohmann::json scene = {
      {"time", {{"dt", 0.01}, {"steps", 1}}},
      {"contact", {{"stiffness", 1e6}, {"thickness", 0.005}}},
      {"bodies",
       {{{"type", "solid"},
         {"mesh", {{"primitive", "box"}, {"size", {0.2, 0.1, 0.2}}, {"resolution", 0.05}}},
         {"material", {{"youngs_modulus", youngs_modulus}, {"poisson_ratio", 0.35}, {"density", 1000}}},
         {"transform", {{"translation", {0, 0.05, 0}}}}}}},
      {"colliders", {{{"type", "plane"}}}}};
  return build_scene(parse_scene(scene, "t.json"));
}

TEST(ContactCompliance, ForcesSolveThePenaltyComplementarityAndCarryExactlyTheImpulse) {
  const BuiltScene s = block_on_the_ground();
  const Model& model = s.model;
  auto contact = model.contact()->make_momentum_step_contact(model);
  const double d_hat = contact->thickness(), kappa = contact->stiffness(), dt = model.dt();
  // As if a network had pressed the bottom 3 mm into the ground and tilted it.
  Positions x0 = model.rest_positions();
  x0.col(1).array() -= 0.003 + 0.01 * x0.col(0).array();
  const std::vector<char> pinned(size_t(model.vertex_count()), 0);
  Positions x = x0;
  ContactCompliance compliance(model);
  const Positions shift = compliance.correct(model, *contact, dt, pinned, &x);
  const Eigen::VectorXd& m = model.masses();
  int pushed = 0, top_lifted = 0;
  for (int i = 0; i < model.vertex_count(); ++i) {
    const double d = x(i, 1);  // the plane y = 0: distance is the height
    const double f = shift(i, 1) * m[i] / (dt * dt);
    EXPECT_GE(f, 0.0) << "vertex " << i << ": contact only pushes";
    EXPECT_NEAR(f, m[i] * kappa * std::max(0.0, d_hat - d), 1e-8 * m[i] * kappa * d_hat)
        << "vertex " << i << ": the penalty's force at the corrected height";
    EXPECT_EQ(shift(i, 0), 0.0);
    EXPECT_EQ(shift(i, 2), 0.0);
    pushed += f > 0.0;
    if (x0(i, 1) > 0.09) top_lifted += x(i, 1) > x0(i, 1) + 1e-4;
  }
  EXPECT_GT(pushed, 4) << "the bottom is held on several vertices";
  EXPECT_GT(top_lifted, 4) << "a push lifts the body, not only the vertex pushed";
  // H0 T = M T / dt^2 for a translation T: the correction's momentum is the impulse.
  const Eigen::RowVector3d moved = ((x - x0).array().colwise() * m.array()).colwise().sum();
  const Eigen::RowVector3d impulse = (shift.array().colwise() * m.array()).colwise().sum();
  EXPECT_GT(impulse.norm(), 0.0);
  EXPECT_LT((moved - impulse).norm(), 1e-9 * impulse.norm());
  EXPECT_GE(compliance.last_stats().rounds, 1);
  EXPECT_EQ(compliance.last_stats().contacts, pushed) << "the bottom is flat: every vertex in the solve is pushed";
}

TEST(ContactCompliance, LeavesABodyOutsideTheContactLayerAndPinsAlone) {
  const BuiltScene s = block_on_the_ground();
  const Model& model = s.model;
  auto contact = model.contact()->make_momentum_step_contact(model);
  ContactCompliance compliance(model);
  std::vector<char> pinned(size_t(model.vertex_count()), 0);
  Positions above = model.rest_positions();
  above.col(1).array() += 0.01;
  Positions x = above;
  const Positions none = compliance.correct(model, *contact, model.dt(), pinned, &x);
  EXPECT_EQ((x - above).norm(), 0.0);
  EXPECT_EQ(none.norm(), 0.0);
  EXPECT_EQ(compliance.last_stats().rounds, 0);
  // Pressed in, with one bottom vertex pinned: it stays; the others are pushed.
  Positions pressed = model.rest_positions();
  pressed.col(1).array() -= 0.003;
  int pin = -1;
  for (int i = 0; i < model.vertex_count() && pin < 0; ++i)
    if (pressed(i, 1) < 0.0) pin = i;
  ASSERT_GE(pin, 0);
  pinned[size_t(pin)] = 1;
  x = pressed;
  const Positions shift = compliance.correct(model, *contact, model.dt(), pinned, &x);
  EXPECT_EQ((x.row(pin) - pressed.row(pin)).norm(), 0.0);
  EXPECT_EQ(shift.row(pin).norm(), 0.0);
  EXPECT_GT(shift.col(1).maxCoeff(), 0.0);
}

TEST(ContactCompliance, VerticesTheCorrectionBringsIntoContactGetAnotherRoundOrAreReported) {
  const BuiltScene s = block_on_the_ground(5e8);  // stiff: within a step it turns nearly as a whole
  const Model& model = s.model;
  auto contact = model.contact()->make_momentum_step_contact(model);
  const std::vector<char> pinned(size_t(model.vertex_count()), 0);
  // Lifted 5.5 mm but for one edge row pressed 1 mm into the ground: pushing
  // that row up turns the block, and its far edge comes down into the layer.
  Positions stepped = model.rest_positions();
  stepped.col(1).array() += 0.0055;
  for (int i = 0; i < model.vertex_count(); ++i)
    if (stepped(i, 0) < -0.09) stepped(i, 1) -= 0.0065;
  Positions x = stepped;
  ContactCompliance one_round(model, ContactCompliance::kResponseBudgetBytes, 1);
  one_round.correct(model, *contact, model.dt(), pinned, &x);
  EXPECT_EQ(one_round.last_stats().rounds, 1);
  EXPECT_GT(one_round.last_stats().unresolved, 0) << "vertices entered after the only round";
  x = stepped;
  ContactCompliance rounds(model);
  rounds.correct(model, *contact, model.dt(), pinned, &x);
  EXPECT_GT(rounds.last_stats().rounds, 1);
  EXPECT_EQ(rounds.last_stats().unresolved, 0);
  for (int i = 0; i < model.vertex_count(); ++i) EXPECT_GT(x(i, 1), 0.0) << "vertex " << i << " below the ground";
}

TEST(ContactCompliance, ABudgetTooSmallForTheColumnsRecomputesThemOrStopsWithTheCount) {
  const BuiltScene s = block_on_the_ground();
  const Model& model = s.model;
  auto contact = model.contact()->make_momentum_step_contact(model);
  const std::vector<char> pinned(size_t(model.vertex_count()), 0);
  Positions pressed = model.rest_positions();
  pressed.col(1).array() -= 0.003;
  Positions expected = pressed;
  ContactCompliance unlimited(model);
  unlimited.correct(model, *contact, model.dt(), pinned, &expected);
  const int k = unlimited.last_stats().contacts;
  ASSERT_GT(k, 2);
  const double column_bytes = 3.0 * 3 * model.vertex_count() * sizeof(double);  // no pins: every dof free
  // Room for this contact set's columns and no more: after a tilted state
  // (another contact set) they no longer fit beside its columns, so they are
  // dropped and computed again, with the same result.
  ContactCompliance tight(model, k * column_bytes);
  Positions tilted = model.rest_positions();
  tilted.col(1).array() += 0.5 * tilted.col(0).array();  // only the low edge in contact
  Positions x = tilted;
  tight.correct(model, *contact, model.dt(), pinned, &x);
  ASSERT_LT(tight.last_stats().contacts, k);
  x = pressed;
  tight.correct(model, *contact, model.dt(), pinned, &x);
  EXPECT_GE(tight.last_stats().columns_computed, k) << "every column of the pressed set, computed again";
  EXPECT_EQ((x - expected).norm(), 0.0);
  unlimited.correct(model, *contact, model.dt(), pinned, &x);
  EXPECT_EQ(unlimited.last_stats().columns_computed, 0) << "kept from the first step";
  ContactCompliance too_small(model, (k - 1) * column_bytes);
  x = pressed;
  try {
    too_small.correct(model, *contact, model.dt(), pinned, &x);
    FAIL() << "expected a SimulationError";
  } catch (const SimulationError& e) {
    EXPECT_NE(std::string(e.what()).find(std::to_string(k) + " vertices in contact"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace impulse::testing
