// ie-qn, implicit Euler by L-BFGS with the prefactored rest Hessian: it keeps a
// free body's linear momentum as exactly as the minimizer of eq. 9 does, and
// its iterates approach ie's solution as the iteration count grows.
#include <gtest/gtest.h>

#include "sim/diagnostics.hpp"
#include "sim/implicit_euler_stepper.hpp"
#include "sim/quasi_newton_stepper.hpp"
#include "tests/support/test_meshes.hpp"

namespace impulse::testing {
namespace {

/// A cube spinning and stretched along y by 20 %: far from IE's solution at the momentum step.
State stretched_spinning_cube(const Model& model) { return stretched_spinning(model, 1.2); }

double max_distance(const Positions& a, const Positions& b) { return (a - b).cwiseAbs().maxCoeff(); }

TEST(QuasiNewton, KeepsLinearMomentumOfAFreeBody) {
  const Model model = cube_model(3, 0.3, {5e4, 0.4, 1000.0}, 1.0 / 60.0, Vec3::Zero());
  QuasiNewtonOptions options;
  options.iterations = 3;  // far from converged: the property must hold at every iterate
  QuasiNewtonStepper qn(options);
  State s = stretched_spinning_cube(model), next;
  const Vec3 p0 = compute_diagnostics(model, s).linear_momentum;
  double worst = 0.0, moved = 0.0;
  for (int n = 0; n < 100; ++n) {
    qn.step(model, s, &next);
    moved = std::max(moved, max_distance(next.x, ImplicitEulerStepper::momentum_step(model, s)));
    std::swap(s, next);
    worst = std::max(worst, (compute_diagnostics(model, s).linear_momentum - p0).norm() / p0.norm());
  }
  std::cout << "  max relative linear momentum drift over 100 steps of 3 iterations: " << worst << "\n";
  EXPECT_LT(worst, 1e-12);
  EXPECT_GT(moved, 1e-4) << "the iterations did not move the momentum step: the test would be trivial";
}

TEST(QuasiNewton, ApproachesImplicitEulerAsIterationsGrow) {
  const Model model = cube_model(3, 0.3, {5e4, 0.4, 1000.0}, 1.0 / 60.0, Vec3::Zero());
  const State s = stretched_spinning_cube(model);
  NewtonOptions tight;
  tight.tolerance = 1e-10;
  ImplicitEulerStepper ie(tight);
  State reference;
  ie.step(model, s, &reference);
  ASSERT_TRUE(ie.last_stats().converged);

  double previous = max_distance(ImplicitEulerStepper::momentum_step(model, s), reference.x);
  const double start = previous;
  for (int k : {1, 2, 5, 10, 20, 40}) {
    QuasiNewtonOptions options;
    options.iterations = k;
    QuasiNewtonStepper qn(options);
    State next;
    qn.step(model, s, &next);
    const double error = max_distance(next.x, reference.x);
    std::cout << "  " << k << " iterations: max error " << error << " m (momentum step: " << start << ")\n";
    EXPECT_LE(error, previous) << "more iterations moved away from IE's solution at " << k;
    previous = error;
  }
  EXPECT_LT(previous, 1e-6 * start);
}

TEST(QuasiNewton, ToleranceModeConvergesAndFactorsOnce) {
  const Model model = cube_model(3, 0.3, {5e4, 0.4, 1000.0}, 1.0 / 60.0, Vec3::Zero());
  const State s = stretched_spinning_cube(model);
  QuasiNewtonOptions options;
  options.tolerance = 1e-8;
  QuasiNewtonStepper qn(options);
  State next;
  qn.step(model, s, &next);  // the first step factors H0
  qn.step(model, s, &next);
  const StepStats& st = qn.last_stats();
  EXPECT_TRUE(st.converged) << "stopped after " << st.iterations << " (" << stop_reason_name(st.stop_reason) << ")";
  EXPECT_EQ(st.factorization_ms, 0.0) << "H0 was factored again on a later step";
  EXPECT_GT(st.iterations, 1);
}

}  // namespace
}  // namespace impulse::testing
