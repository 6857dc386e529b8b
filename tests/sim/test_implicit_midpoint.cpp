// The implicit midpoint rule, the integrator of compare's converged reference:
// it conserves linear and angular momentum, and it converges at second order.
#include <gtest/gtest.h>

#include "sim/diagnostics.hpp"
#include "sim/implicit_midpoint_stepper.hpp"
#include "sim/model_builder.hpp"
#include "tests/support/test_meshes.hpp"

namespace impulse::testing {
namespace {

Model free_cube(double dt) { return cube_model(3, 0.3, {5e4, 0.4, 1000.0}, dt, Vec3::Zero()); }

/// A cube stretched along y by 10 % and spinning: it oscillates and rotates.
State start(const Model& model) { return stretched_spinning(model, 1.1); }

State run(const Model& model, State s, int steps) {
  NewtonOptions o;
  o.tolerance = 1e-12;
  o.max_iterations = 100;
  ImplicitMidpointStepper stepper(o);
  State next;
  for (int n = 0; n < steps; ++n) {
    stepper.step(model, s, &next);
    EXPECT_TRUE(stepper.last_stats().converged) << "step " << n;
    std::swap(s, next);
  }
  return s;
}

TEST(ImplicitMidpoint, ConservesLinearAndAngularMomentum) {
  const Model model = free_cube(1.0 / 240.0);
  const State s0 = start(model);
  const int n = model.vertex_count();
  const Vec3 P0 = linear_momentum(model.masses(), s0.v, 0, n);
  const Vec3 L0 = angular_momentum(model.masses(), s0.x, s0.v, Vec3::Zero(), 0, n);
  const State s = run(model, s0, 120);
  const double dP = (linear_momentum(model.masses(), s.v, 0, n) - P0).norm() / P0.norm();
  const double dL = (angular_momentum(model.masses(), s.x, s.v, Vec3::Zero(), 0, n) - L0).norm() / L0.norm();
  std::cout << "  relative drift after 120 steps: P " << dP << ", L " << dL << "\n";
  EXPECT_LT(dP, 1e-10);
  EXPECT_LT(dL, 1e-8);  // to the Newton tolerance: angular momentum is kept by the exact midpoint step
  EXPECT_GT((s.x - s0.x).cwiseAbs().maxCoeff(), 0.05) << "the cube did not move: the test is trivial";
}

TEST(ImplicitMidpoint, ConvergesAtSecondOrder) {
  // Differences of successive halvings, |x(dt) - x(dt/2)|, fall 4x per halving at second order.
  const double T = 0.1;
  std::vector<Positions> ends;
  for (int n : {40, 80, 160, 320}) {  // from T/40: coarser steps under-resolve the cube's oscillation
    const Model model = free_cube(T / n);
    ends.push_back(run(model, start(model), n).x);
  }
  std::vector<double> differences;
  for (size_t k = 1; k < ends.size(); ++k) differences.push_back((ends[k - 1] - ends[k]).cwiseAbs().maxCoeff());
  for (size_t k = 1; k < differences.size(); ++k) {
    const double order = std::log2(differences[k - 1] / differences[k]);
    std::cout << "  |x(T/" << (40 << k) << ") - x(T/" << (80 << k) << ")| = " << differences[k]
              << " m, observed order " << order << "\n";
    EXPECT_GT(order, 1.8);
  }
}

}  // namespace
}  // namespace impulse::testing
