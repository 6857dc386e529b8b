// Finite-difference checks of the gradient and Hessian of every energy at ten
// or more random deformed states, stretched and compressed. Each check asserts
// that the derivative is nonzero and that the perturbed evaluations differ, so
// it cannot pass vacuously.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "tests/support/energy_cases.hpp"
#include "tests/support/test_meshes.hpp"

namespace impulse::testing {
namespace {

double relative_error(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).norm() / std::max(a.norm(), b.norm());
}

class EnergyDerivatives : public ::testing::TestWithParam<int> {};

TEST_P(EnergyDerivatives, GradientAndHessianMatchFiniteDifferences) {
  const EnergyCase c = all_energy_cases()[GetParam()];
  SCOPED_TRACE(c.name);
  const double extent = (c.rest.colwise().maxCoeff() - c.rest.colwise().minCoeff()).norm();
  const double h = 1e-6 * extent;
  int states = 0;
  for (double scale : {1.5, 0.6}) {
    for (unsigned seed = 1; seed <= 5; ++seed, ++states) {
      SCOPED_TRACE("scale " + std::to_string(scale) + " seed " + std::to_string(seed));
      Positions x = deformed_state(c.rest, 100 * seed + unsigned(10 * scale), scale, 0.02);
      const Eigen::VectorXd g = c.energy->gradient(x);
      ASSERT_GT(g.norm(), 0.0) << "gradient is zero: the check would be vacuous";

      // Directional derivative along a random direction, and full FD gradient.
      Eigen::VectorXd fd_g(x.size());
      for (int k = 0; k < x.size(); ++k) {
        Positions xp = x, xm = x;
        flat(xp)[k] += h;
        flat(xm)[k] -= h;
        fd_g[k] = (c.energy->value(xp) - c.energy->value(xm)) / (2 * h);
      }
      EXPECT_LT(relative_error(g, fd_g), 1e-6);

      const Eigen::SparseMatrix<double> H = c.energy->hessian(x, /*project_spd=*/false);
      const Eigen::VectorXd dir = random_vector(x.size(), seed + 77);
      Positions xp = x, xm = x;
      flat(xp) += h * dir;
      flat(xm) -= h * dir;
      const Eigen::VectorXd gp = c.energy->gradient(xp), gm = c.energy->gradient(xm);
      const Eigen::VectorXd fd_Hd = (gp - gm) / (2 * h);
      const Eigen::VectorXd Hd = H * dir;
      if (c.name == "gravity") {  // linear: constant gradient, zero Hessian
        EXPECT_EQ(Hd.norm(), 0.0);
        EXPECT_LT(fd_Hd.norm(), 1e-6 * g.norm());
      } else {
        ASSERT_GT((gp - gm).norm(), 0.0) << "perturbed gradients are equal";
        ASSERT_GT(Hd.norm(), 0.0);
        EXPECT_LT(relative_error(Hd, fd_Hd), 1e-5);
      }
    }
  }
  EXPECT_GE(states, 10);
}

TEST_P(EnergyDerivatives, ProjectedHessianIsPositiveSemiDefinite) {
  const EnergyCase c = all_energy_cases()[GetParam()];
  SCOPED_TRACE(c.name);
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const Positions x = deformed_state(c.rest, seed, seed % 2 ? 0.5 : 1.6, 0.05);
    const Eigen::MatrixXd H = Eigen::MatrixXd(c.energy->hessian(x, true));
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(H);
    EXPECT_GE(eig.eigenvalues().minCoeff(), -1e-9 * std::max(1.0, eig.eigenvalues().maxCoeff()));
  }
}

TEST_P(EnergyDerivatives, ValuesAndSlopesInOnePassEqualTheValueAndTheGradientAlongTheDirection) {
  const EnergyCase c = all_energy_cases()[GetParam()];
  SCOPED_TRACE(c.name);
  const Positions x = deformed_state(c.rest, 7, 1.3, 0.05);
  Positions d = x;
  flat(d) = random_vector(x.size(), 91);
  const int n = c.energy->stencil_count();
  std::vector<double> values(n), slopes(n), separate_values(n);
  c.energy->evaluate_values_and_slopes(x, d, values.data(), slopes.data());
  c.energy->evaluate_values(x, separate_values.data());
  double value = 0.0, slope = 0.0;
  for (int s = 0; s < n; ++s) {
    EXPECT_EQ(values[s], separate_values[s]) << "stencil " << s << ": the same value, bitwise";
    value += values[s];
    slope += slopes[s];
  }
  const double expected_slope = c.energy->gradient(x).dot(flat(d));
  ASSERT_NE(expected_slope, 0.0) << "the check would be vacuous";
  EXPECT_NEAR(value, c.energy->value(x), 1e-12 * std::abs(c.energy->value(x)));
  EXPECT_NEAR(slope, expected_slope, 1e-12 * std::abs(expected_slope));
}

// The line search's first two points in one pass are bitwise two separate
// evaluations, at x and at x + 1.0 * d; the values differ between the ends
// (so the second end is not the first again; gravity's slope is constant).
TEST_P(EnergyDerivatives, BothEndsInOnePassAreBitwiseTwoEvaluations) {
  const EnergyCase c = all_energy_cases()[GetParam()];
  SCOPED_TRACE(c.name);
  const Positions x = deformed_state(c.rest, 5, 1.2, 0.05);
  Positions d = x;
  flat(d) = 0.05 * random_vector(x.size(), 17);
  const int n = c.energy->stencil_count();
  std::vector<double> v0(n), s0(n), v1(n), s1(n), w0(n), t0(n), w1(n), t1(n);
  c.energy->evaluate_values_and_slopes_at_both_ends(x, d, v0.data(), s0.data(), v1.data(), s1.data());
  c.energy->evaluate_values_and_slopes(x, d, w0.data(), t0.data());
  const Positions end = x + 1.0 * d;
  c.energy->evaluate_values_and_slopes(end, d, w1.data(), t1.data());
  EXPECT_EQ(v0, w0);
  EXPECT_EQ(s0, t0);
  EXPECT_EQ(v1, w1);
  EXPECT_EQ(s1, t1);
  EXPECT_NE(v0, v1) << "the two ends must be different points";
  EXPECT_NE(s0, std::vector<double>(n, 0.0)) << "the slopes must not be vacuous";
}

INSTANTIATE_TEST_SUITE_P(AllEnergies, EnergyDerivatives,
                         ::testing::Range(0, static_cast<int>(all_energy_cases().size())),
                         [](const ::testing::TestParamInfo<int>& info) {
                           return all_energy_cases()[info.param].name;
                         });

}  // namespace
}  // namespace impulse::testing
