// The dense nonnegative QP / LCP of the compliant contact solve.
#include <gtest/gtest.h>

#include <random>

#include "sim/nonnegative_qp.hpp"

namespace impulse::testing {
namespace {

/// A random SPD matrix with coupled rows, as a contact patch's W + D^{-1}.
Eigen::MatrixXd random_spd(int n, std::mt19937& rng) {
  std::normal_distribution<double> normal;
  Eigen::MatrixXd B(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) B(i, j) = normal(rng);
  return B * B.transpose() + 0.01 * Eigen::MatrixXd::Identity(n, n);
}

TEST(NonnegativeQp, SolvesTheComplementarityProblemWithBothActiveAndFreeUnknowns) {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  for (int n : {1, 3, 12, 40}) {
    const Eigen::MatrixXd A = random_spd(n, rng);
    Eigen::VectorXd q(n);
    for (int i = 0; i < n; ++i) q[i] = normal(rng);
    const NonnegativeQpResult r = solve_nonnegative_qp(A, q);
    ASSERT_TRUE(r.converged) << n;
    const Eigen::VectorXd w = A * r.f + q;
    const double scale = q.lpNorm<Eigen::Infinity>() * (1.0 + A.lpNorm<Eigen::Infinity>());
    int positive = 0;
    for (int i = 0; i < n; ++i) {
      EXPECT_GE(r.f[i], 0.0) << "f[" << i << "], n " << n;
      EXPECT_GE(w[i], -1e-10 * scale) << "w[" << i << "], n " << n;
      EXPECT_LE(std::abs(r.f[i] * w[i]), 1e-10 * scale * (1.0 + std::abs(r.f[i]))) << "f.w at " << i;
      positive += r.f[i] > 0.0;
    }
    if (n >= 12) {
      EXPECT_GT(positive, 0) << "some unknowns are active";
      EXPECT_LT(positive, n) << "and some are held at zero";
    }
  }
}

TEST(NonnegativeQp, IsTheUnconstrainedMinimizerWhenThatIsNonnegativeAndZeroWhenQIs) {
  std::mt19937 rng(3);
  const Eigen::MatrixXd A = random_spd(6, rng);
  const Eigen::VectorXd f_star = Eigen::VectorXd::LinSpaced(6, 0.5, 3.0);
  const NonnegativeQpResult r = solve_nonnegative_qp(A, -A * f_star);
  EXPECT_LT((r.f - f_star).norm(), 1e-9 * f_star.norm());
  const NonnegativeQpResult zero = solve_nonnegative_qp(A, Eigen::VectorXd::Ones(6));
  EXPECT_EQ(zero.f.norm(), 0.0) << "q >= 0: nothing to push";
  EXPECT_EQ(zero.iterations, 0);
}

}  // namespace
}  // namespace impulse::testing
