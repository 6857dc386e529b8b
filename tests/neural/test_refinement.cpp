// refine_iterations, the network steppers' speed-accuracy knob: k ie-qn
// iterations on the full step potential after the network. k = 0 is the
// stepper without the option bit for bit; with k >= 1 and the velocity
// projection, momentum stays exact, and the optimality gap falls with k.
#include <gtest/gtest.h>

#include "neural/momentum_gnn_stepper.hpp"
#include "eval/step_problem.hpp"
#include "sim/diagnostics.hpp"
#include "tests/support/test_meshes.hpp"

namespace impulse::testing {
namespace {

std::shared_ptr<const Model> free_cube() {
  return std::make_shared<const Model>(cube_model(3, 0.3, {1e5, 0.3, 1000.0}, 0.01, Vec3::Zero()));
}

State spinning(const Model& m) {
  State s = m.rest_state();
  const Vec3 c = center_of_mass(m.masses(), s.x, 0, m.vertex_count());
  const Vec3 v(0.3, -0.1, 0.2), w(1.0, 2.0, -1.5);
  for (int i = 0; i < s.x.rows(); ++i) s.v.row(i) = (v + w.cross(s.x.row(i).transpose() - c)).transpose();
  return s;
}

std::unique_ptr<NeuralStepper> gnn(int refine_iterations) {
  // Random weights: an inaccurate network, so refinement has work to do.
  static const auto w = std::make_shared<const NetworkWeights>(
      random_weights(NetworkKind::MomentumGnn, NetworkBody::Solid, 16, 3, 7, 0.05));
  NeuralOptions o;
  o.refine_iterations = refine_iterations;
  return std::make_unique<MomentumGnnStepper>(w, o);
}

TEST(Refinement, ZeroIterationsIsTheNetworkStepperBitForBit) {
  const auto m = free_cube();
  auto plain = std::make_unique<MomentumGnnStepper>(
      std::make_shared<const NetworkWeights>(random_weights(NetworkKind::MomentumGnn, NetworkBody::Solid, 16, 3, 7, 0.05)),
      NeuralOptions{});
  auto zero = gnn(0);
  State a = spinning(*m), b = a, na, nb;
  for (int n = 0; n < 10; ++n) {
    plain->step(*m, a, &na);
    zero->step(*m, b, &nb);
    ASSERT_TRUE(na.x == nb.x && na.v == nb.v) << "step " << n << " differs";
    std::swap(a, na);
    std::swap(b, nb);
  }
}

TEST(Refinement, KeepsMomentumExactWithTheProjection) {
  const auto m = free_cube();
  const int n = m->vertex_count();
  for (int k : {1, 3}) {
    auto stepper = gnn(k);
    State s = spinning(*m), next;
    const Vec3 P0 = linear_momentum(m->masses(), s.v, 0, n);
    const Vec3 L0 = angular_momentum(m->masses(), s.x, s.v, Vec3::Zero(), 0, n);
    double worst_P = 0, worst_L = 0;
    for (int step = 0; step < 50; ++step) {
      stepper->step(*m, s, &next);
      std::swap(s, next);
      worst_P = std::max(worst_P, (linear_momentum(m->masses(), s.v, 0, n) - P0).norm() / P0.norm());
      worst_L = std::max(worst_L, (angular_momentum(m->masses(), s.x, s.v, Vec3::Zero(), 0, n) - L0).norm() / L0.norm());
    }
    std::cout << "  k = " << k << ": worst relative drift P " << worst_P << ", L " << worst_L << "\n";
    EXPECT_LT(worst_P, 1e-12);
    EXPECT_LT(worst_L, 1e-12);
  }
}

TEST(Refinement, TheOptimalityGapFallsWithTheIterations) {
  const auto m = free_cube();
  StepProblem problem(m);
  // A deformed start state: the cube stretched along x by 15 % and spinning.
  State s0 = spinning(*m);
  for (int i = 0; i < s0.x.rows(); ++i) s0.x(i, 0) *= 1.15;
  const double phi_m = problem.potential(s0, problem.momentum_step(s0));
  const double phi_ie = problem.potential(s0, problem.solve(s0, 1e-10).x);
  ASSERT_GT(phi_m - phi_ie, 0.0);
  double previous = std::numeric_limits<double>::infinity();
  for (int k : {0, 1, 2, 5, 10}) {
    State next;
    gnn(k)->step(*m, s0, &next);
    const double gap = (problem.potential(s0, next.x) - phi_ie) / (phi_m - phi_ie);
    std::cout << "  k = " << k << ": gap " << gap << "\n";
    EXPECT_LT(gap, previous) << "k = " << k << " did not lower the gap";
    previous = gap;
  }
  EXPECT_LT(previous, 1e-3);
}

}  // namespace
}  // namespace impulse::testing
