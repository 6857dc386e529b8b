// The deformation-gradient map (sim/deformation_gradient.hpp): its structured
// Hessian pull-back equals the dense measure * J^T H J it replaces, for tets
// (F 3x3, 12 DOFs) and membranes (F 3x2, 9 DOFs), on random rest shapes and
// random symmetric H.
#include <gtest/gtest.h>

#include <random>

#include "sim/deformation_gradient.hpp"

namespace impulse {
namespace {

template <int N>
void expect_pull_back_equals_the_dense_product(unsigned seed) {
  using Map = DeformationGradientMap<N>;
  constexpr int K = Map::K;
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    typename Map::MatK rest_inverse;
    for (int i = 0; i < K * K; ++i) rest_inverse(i) = normal(rng);
    Eigen::Matrix<double, 3 * K, 3 * K> A;
    for (int i = 0; i < 9 * K * K; ++i) A(i) = normal(rng);
    const Eigen::Matrix<double, 3 * K, 3 * K> H = A + A.transpose();
    const double measure = 0.1 + std::abs(normal(rng));
    const Map map(rest_inverse);
    const auto J = map.jacobian();
    const Eigen::Matrix<double, 3 * N, 3 * N> dense = measure * J.transpose() * H * J;
    const Eigen::Matrix<double, 3 * N, 3 * N> structured = map.pull_back_hessian(H, measure);
    ASSERT_GT(dense.norm(), 1e-3);
    EXPECT_LE((structured - dense).norm(), 1e-13 * dense.norm()) << "N = " << N << ", trial " << trial;
  }
}

TEST(DeformationGradientMap, TheStructuredHessianPullBackEqualsTheDenseProductForTets) {
  expect_pull_back_equals_the_dense_product<4>(3);
}

TEST(DeformationGradientMap, TheStructuredHessianPullBackEqualsTheDenseProductForTriangles) {
  expect_pull_back_equals_the_dense_product<3>(5);
}

}  // namespace
}  // namespace impulse
