// The line search along the network's step (neural/network_line_search.hpp):
// it lands on the lowest step potential of the ray from the momentum step, is
// never worse than the prediction or the momentum step, leaves a prediction it
// cannot improve in place, and keeps MomentumGNN's linear momentum (angular
// momentum with the velocity projection, as without the search).
#include <gtest/gtest.h>

#include "eval/step_problem.hpp"
#include "neural/momentum_gnn_stepper.hpp"
#include "neural/network_line_search.hpp"
#include "sim/diagnostics.hpp"
#include "tests/support/test_meshes.hpp"

namespace impulse::testing {
namespace {

struct DeformedStep {
  std::shared_ptr<const Model> model =
      std::make_shared<const Model>(cube_model(3, 0.3, {1e5, 0.3, 1000.0}, 0.01, Vec3::Zero()));
  StepProblem problem{model};
  State start;
  Positions x_m, x_ie;
  double phi_m = 0, phi_ie = 0;

  DeformedStep() {
    start = model->rest_state();
    for (int i = 0; i < start.x.rows(); ++i) {
      start.x(i, 0) *= 1.15;  // stretched along x by 15 %, spinning
      start.v.row(i) = Vec3(1.0, 2.0, -1.5).cross(Vec3(start.x.row(i).transpose())).transpose();
    }
    x_m = problem.momentum_step(start);
    x_ie = problem.solve(start, 1e-11).x;
    phi_m = problem.potential(start, x_m);
    phi_ie = problem.potential(start, x_ie);
  }
  double gap(const Positions& x) { return (problem.potential(start, x) - phi_ie) / (phi_m - phi_ie); }
  /// The search from x_m through x_m + scale (x_IE - x_m); returns where it lands.
  Positions search(double scale, LineSearchOutcome* outcome) {
    NetworkLineSearch ls(*model);
    Positions x = x_m + scale * (x_ie - x_m);
    *outcome = ls.search(x_m, &x);
    return x;
  }
};

TEST(NetworkLineSearch, CutsAnOvershootAndStretchesAnUndershootToTheOptimumOnTheRay) {
  DeformedStep s;
  ASSERT_GT(s.phi_m - s.phi_ie, 0.0);
  for (double scale : {2.0, 0.3}) {
    LineSearchOutcome o;
    const Positions x = s.search(scale, &o);
    std::cout << "  scale " << scale << ": alpha " << o.alpha << ", gap " << s.gap(x) << " (prediction "
              << s.gap(s.x_m + scale * (s.x_ie - s.x_m)) << "), " << o.evaluations << " evaluations\n";
    // The stopping test |phi'| <= 0.1 |phi'(0)|: alpha within 10 % of the
    // optimum on the ray, the potential within about 1 % of the decrease to it.
    EXPECT_NEAR(o.alpha * scale, 1.0, 0.1);
    EXPECT_LT(s.gap(x), 1e-2);
    EXPECT_LT(o.phi, o.phi_network);
    EXPECT_LE(o.evaluations, NetworkLineSearch::kMaxEvaluations);
  }
}

TEST(NetworkLineSearch, AnUphillPredictionGivesTheMomentumStepAndTheOptimumStaysPut) {
  DeformedStep s;
  LineSearchOutcome o;
  EXPECT_TRUE(s.search(-1.0, &o) == s.x_m);
  EXPECT_EQ(o.alpha, 0.0);
  const Positions x = s.search(1.0, &o);
  EXPECT_NEAR(o.alpha, 1.0, 1e-3);
  EXPECT_LT(s.gap(x), 1e-6);
}

TEST(NetworkLineSearch, LeavesANonFinitePredictionForTheStepperToReport) {
  DeformedStep s;
  NetworkLineSearch ls(*s.model);
  Positions x = s.x_ie;
  x(0, 1) = std::numeric_limits<double>::quiet_NaN();
  const LineSearchOutcome o = ls.search(s.x_m, &x);
  EXPECT_EQ(o.alpha, 1.0);
  EXPECT_TRUE(std::isnan(x(0, 1)));
}

TEST(NetworkLineSearch, MomentumGnnWithItKeepsItsMomentumAndLowersTheGap) {
  DeformedStep s;
  const int n = s.model->vertex_count();
  // Random weights: an inaccurate network; no velocity projection, so the
  // momentum kept is the network's own (pairwise, central impulses).
  const auto w = std::make_shared<const NetworkWeights>(
      random_weights(NetworkKind::MomentumGnn, NetworkBody::Solid, 16, 3, 7, 0.05));
  NeuralOptions plain, searched;
  plain.velocity_projection = searched.velocity_projection = false;
  plain.line_search = false;
  MomentumGnnStepper a(w, plain), b(w, searched);
  State na, nb;
  a.step(*s.model, s.start, &na);
  b.step(*s.model, s.start, &nb);
  ASSERT_FALSE(na.x == nb.x) << "the search moved nothing";
  EXPECT_LT(s.gap(nb.x), s.gap(na.x));
  EXPECT_LE(s.gap(nb.x), 1.0);
  const Vec3 P_m = linear_momentum(s.model->masses(), (s.x_m - s.start.x) / s.model->dt(), 0, n);
  const Vec3 P = linear_momentum(s.model->masses(), nb.v, 0, n);
  EXPECT_LT((P - P_m).norm(), 1e-12 * P_m.norm() + 1e-12);
  std::cout << "  gap " << s.gap(na.x) << " -> " << s.gap(nb.x) << "\n";
  // With the velocity projection (the default) angular momentum is exact too.
  MomentumGnnStepper projected(w, NeuralOptions{});
  State c = s.start, nc;
  const Vec3 L0 = angular_momentum(s.model->masses(), c.x, c.v, Vec3::Zero(), 0, n);
  for (int step = 0; step < 20; ++step) {
    projected.step(*s.model, c, &nc);
    std::swap(c, nc);
  }
  const Vec3 L = angular_momentum(s.model->masses(), c.x, c.v, Vec3::Zero(), 0, n);
  EXPECT_LT((L - L0).norm(), 1e-12 * L0.norm());
}

}  // namespace
}  // namespace impulse::testing
