// The per-vertex implicit contact solve of the neural steppers' momentum step.
#include <gtest/gtest.h>

#include "contact/penalty_contact_system.hpp"
#include "scenes/scene_builder.hpp"

namespace impulse::testing {
namespace {

TEST(MomentumStepContact, EachVertexReachesItsOwnContactOptimum) {
  nlohmann::json scene = {
      {"time", {{"dt", 0.01}, {"steps", 1}}},
      {"bodies",
       {{{"type", "solid"},
         {"mesh", {{"primitive", "box"}, {"size", {0.2, 0.2, 0.2}}, {"resolution", 0.1}}},
         {"transform", {{"translation", {0, 0.1, 0}}}}}}},
      {"colliders", {{{"type", "plane"}, {"friction", 0.5}}}}};
  const BuiltScene s = build_scene(parse_scene(scene, "t.json"));
  const Model& m = s.model;
  const auto& contact = dynamic_cast<const PenaltyContactSystem&>(*m.contact());
  auto projector = contact.make_momentum_step_contact(m);
  State start = s.initial;
  start.v.setZero();
  start.v.col(0).setConstant(0.5);  // sliding along x while resting on the ground
  Positions x_tilde = start.x + m.dt() * start.v;
  x_tilde.col(1).array() -= 0.02;  // the momentum step pushes the bottom 2 cm into the ground
  Positions x = x_tilde;
  std::vector<char> pinned(m.vertex_count(), 0);
  pinned[3] = 1;
  projector->project(start, m.dt(), pinned, &x);
  EXPECT_EQ((x.row(3) - x_tilde.row(3)).norm(), 0.0) << "pinned vertices are left alone";
  // Optimality of each vertex: m/dt^2 (x - x_tilde) + grad(E_contact + D_friction) = 0.
  const auto terms = contact.make_step_terms(m);
  for (const auto& t : terms) const_cast<StepTerm&>(*t).begin_step(start, m.dt());
  Eigen::VectorXd g = Eigen::VectorXd::Zero(3 * m.vertex_count());
  for (const auto& t : terms) g += t->energy().gradient(x);
  int lifted = 0;
  for (int i = 0; i < m.vertex_count(); ++i) {
    if (pinned[i]) continue;
    const Vec3 r = m.masses()[i] / (m.dt() * m.dt()) * (x.row(i) - x_tilde.row(i)).transpose() +
                   g.segment<3>(3 * i);
    const double scale = m.masses()[i] / (m.dt() * m.dt()) * 0.02;
    EXPECT_LT(r.norm(), 1e-7 * scale) << "vertex " << i;
    if (x_tilde(i, 1) < 0.0) {
      ++lifted;
      EXPECT_GT(x(i, 1), x_tilde(i, 1) + 0.01) << "a penetrating vertex is pushed out";
      EXPECT_LT(x(i, 0) - start.x(i, 0), x_tilde(i, 0) - start.x(i, 0)) << "friction slows it";
    } else if (x_tilde(i, 1) > 0.01) {
      EXPECT_EQ((x.row(i) - x_tilde.row(i)).norm(), 0.0) << "no contact, no change";
    }
  }
  EXPECT_GT(lifted, 0);
}

}  // namespace
}  // namespace impulse::testing
