// Hard starts the reference stepper must survive without NaN: inverted
// elements, a cube squashed to 10% of its volume, and a 0.1 s step.
#include <gtest/gtest.h>

#include "sim/diagnostics.hpp"
#include "sim/implicit_euler_stepper.hpp"
#include "sim/materials/neo_hookean.hpp"
#include "tests/support/test_meshes.hpp"

namespace impulse::testing {
namespace {

int inverted_count(const Model& model, const Positions& x) {
  std::vector<char> marks;
  model.internal_energies()[0]->mark_inverted(x, &marks);
  return static_cast<int>(std::count(marks.begin(), marks.end(), 1));
}

double volume(const Model& model, const Positions& x) {
  const Body& b = model.bodies()[0];
  double v = 0.0;
  for (int t = 0; t < b.tets.rows(); ++t) {
    Mat3 D;
    for (int k = 0; k < 3; ++k) D.col(k) = (x.row(b.tets(t, k + 1)) - x.row(b.tets(t, 0))).transpose();
    v += D.determinant() / 6.0;
  }
  return v;
}

State run(const Model& model, State s, int steps, ImplicitEulerStepper* ie, bool* all_converged) {
  State next;
  *all_converged = true;
  for (int n = 0; n < steps; ++n) {
    ie->step(model, s, &next);  // throws SimulationError on a non-finite state
    *all_converged = *all_converged && ie->last_stats().converged;
    std::swap(s, next);
  }
  return s;
}

TEST(HardStarts, InvertedElementsRecover) {
  const Model model = cube_model(3, 0.3, {1e5, 0.4, 1000.0}, 1.0 / 60.0, Vec3::Zero());
  State s = model.rest_state();
  // Mirror the top layer of vertices through the middle plane: inverts the top layer's tets.
  for (int i = 0; i < s.x.rows(); ++i)
    if (s.x(i, 1) > 0.25) s.x(i, 1) = 0.3 - s.x(i, 1) + 0.02;
  const int inverted0 = inverted_count(model, s.x);
  ASSERT_GT(inverted0, 0);
  ImplicitEulerStepper ie;
  bool converged;
  const State end = run(model, s, 150, &ie, &converged);
  EXPECT_TRUE(end.x.allFinite());
  EXPECT_EQ(inverted_count(model, end.x), 0) << "started with " << inverted0 << " inverted tets";
}

TEST(HardStarts, SquashedCubeRecoversVolume) {
  const Model model = cube_model(3, 0.3, {1e5, 0.4, 1000.0}, 1.0 / 60.0, Vec3::Zero());
  State s = model.rest_state();
  for (int i = 0; i < s.x.rows(); ++i) s.x(i, 1) *= 0.1;
  const double v_rest = volume(model, model.rest_positions());
  ASSERT_NEAR(volume(model, s.x), 0.1 * v_rest, 1e-12);
  ImplicitEulerStepper ie;
  bool converged;
  const State end = run(model, s, 120, &ie, &converged);
  EXPECT_TRUE(end.x.allFinite());
  EXPECT_GT(volume(model, end.x), 0.7 * v_rest);
  EXPECT_EQ(inverted_count(model, end.x), 0);
}

TEST(HardStarts, LargeStepOnSoftCubeConverges) {
  const Model model = cube_model(3, 0.3, {1e4, 0.45, 1000.0}, 0.1, Vec3(0, -9.81, 0));
  State s = model.rest_state();
  for (int i = 0; i < s.v.rows(); ++i) s.v.row(i) << 0.0, 0.0, 3.0 * s.x(i, 1);  // shear
  ImplicitEulerStepper ie;
  bool converged;
  const State end = run(model, s, 10, &ie, &converged);
  EXPECT_TRUE(converged);
  EXPECT_TRUE(end.x.allFinite());
}

}  // namespace
}  // namespace impulse::testing
