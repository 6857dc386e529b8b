// project_to_psd (sim/spd_projection.hpp): positive definite matrices come back
// unchanged, indefinite ones are clamped to the nearest positive semi-definite
// matrix (their negative eigenvalues set to zero).
#include <gtest/gtest.h>

#include "sim/spd_projection.hpp"

namespace impulse {
namespace {

using Matrix9 = Eigen::Matrix<double, 9, 9>;

Matrix9 symmetric_with_eigenvalues(const Eigen::Matrix<double, 9, 1>& lambda, unsigned seed) {
  std::srand(seed);
  const Eigen::HouseholderQR<Matrix9> qr(Matrix9::Random());
  const Matrix9 Q = qr.householderQ();
  const Matrix9 A = Q * lambda.asDiagonal() * Q.transpose();
  return 0.5 * (A + A.transpose());
}

TEST(SpdProjection, PositiveDefiniteMatricesComeBackUnchanged) {
  Eigen::Matrix<double, 9, 1> lambda;
  lambda << 1e-6, 0.01, 0.5, 1, 2, 3, 10, 100, 1e4;
  const Matrix9 A = symmetric_with_eigenvalues(lambda, 3);
  EXPECT_EQ(project_to_psd<9>(A), A);
}

TEST(SpdProjection, IndefiniteMatricesLoseTheirNegativeEigenvalues) {
  Eigen::Matrix<double, 9, 1> lambda, clamped;
  lambda << -5, -0.1, 0.5, 1, 2, 3, 10, 100, 1e3;
  clamped << 0, 0, 0.5, 1, 2, 3, 10, 100, 1e3;
  const Matrix9 A = symmetric_with_eigenvalues(lambda, 4);
  const Matrix9 P = project_to_psd<9>(A);
  EXPECT_GT((P - A).norm(), 4.0) << "the two negative modes must be removed";
  const Eigen::SelfAdjointEigenSolver<Matrix9> eig(P);
  EXPECT_GE(eig.eigenvalues().minCoeff(), -1e-10);
  for (int i = 0; i < 9; ++i)
    EXPECT_NEAR(eig.eigenvalues()[i], clamped[i], 1e-9 * 1e3) << "eigenvalue " << i;
}

}  // namespace
}  // namespace impulse
