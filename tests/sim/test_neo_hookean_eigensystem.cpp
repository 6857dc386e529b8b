// The analytic eigensystem of the stable Neo-Hookean Hessian
// (sim/materials/neo_hookean_eigensystem.hpp): its eigenpairs rebuild
// d^2 Psi / dF^2, its vectors are orthonormal, and its projection equals the
// numerical one (sim/spd_projection.hpp), on stretched, compressed, sheared,
// inverted and nearly flat deformation gradients.
#include <gtest/gtest.h>

#include <random>

#include "sim/materials/neo_hookean.hpp"
#include "sim/materials/neo_hookean_eigensystem.hpp"
#include "sim/spd_projection.hpp"

namespace impulse {
namespace {

using Matrix9 = Eigen::Matrix<double, 9, 9>;

/// A single tet with the material, so that psi_hessian is the class's own.
NeoHookeanEnergy unit_tet(const SolidMaterial& m) {
  Positions rest(4, 3);
  rest << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  TetList tets(1, 4);
  tets << 0, 1, 2, 3;
  return NeoHookeanEnergy(rest, tets, m);
}

std::vector<Mat3> deformation_gradients() {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  auto random = [&](double scale) {
    Mat3 A;
    for (int k = 0; k < 9; ++k) A.data()[k] = scale * n(rng);
    return A;
  };
  std::vector<Mat3> F{Mat3::Identity(), Vec3(1.3, 0.9, 1.1).asDiagonal(), Vec3(0.7, 0.7, 0.7).asDiagonal(),
                      Vec3(1.0, 1.0, -0.5).asDiagonal(),   // inverted
                      Vec3(1.0, 1.0, 1e-6).asDiagonal()};  // nearly flat
  for (int i = 0; i < 20; ++i) F.push_back(Mat3::Identity() + random(0.05));  // near rest, rotated less
  for (int i = 0; i < 20; ++i) F.push_back(random(1.0));                       // anything, half inverted
  return F;
}

TEST(NeoHookeanEigensystem, RebuildsTheHessianWithOrthonormalVectors) {
  const SolidMaterial m{1e5, 0.45, 1000.0};
  const NeoHookeanEnergy energy = unit_tet(m);
  const LameParameters lame = lame_parameters(m.youngs_modulus, m.poisson_ratio);
  for (const Mat3& F : deformation_gradients()) {
    const Matrix9 H = energy.psi_hessian(F);
    const NeoHookeanEigensystem e = neo_hookean_eigensystem(F, lame.mu, lame.lambda + lame.mu);
    const Matrix9 rebuilt = e.vectors * e.values.asDiagonal() * e.vectors.transpose();
    EXPECT_LT((rebuilt - H).norm(), 1e-10 * H.norm()) << "F =\n" << F;
    EXPECT_LT((e.vectors.transpose() * e.vectors - Matrix9::Identity()).norm(), 1e-12) << "F =\n" << F;
  }
}

TEST(NeoHookeanEigensystem, ProjectionEqualsTheNumericalOne) {
  const SolidMaterial m{1e5, 0.45, 1000.0};
  const NeoHookeanEnergy energy = unit_tet(m);
  const LameParameters lame = lame_parameters(m.youngs_modulus, m.poisson_ratio);
  int indefinite = 0, definite = 0;
  for (const Mat3& F : deformation_gradients()) {
    const Matrix9 H = energy.psi_hessian(F);
    const Matrix9 numerical = project_to_psd<9>(H);
    const Matrix9 analytic = project_neo_hookean_hessian(F, lame.mu, lame.lambda + lame.mu, H);
    EXPECT_LT((analytic - numerical).norm(), 1e-9 * H.norm()) << "F =\n" << F;
    if ((numerical - H).norm() > 1e-6 * H.norm())
      ++indefinite;
    else
      ++definite;
  }
  EXPECT_GT(indefinite, 10) << "the cases must include Hessians that need the projection";
  EXPECT_GT(definite, 0) << "and some that do not";
}

}  // namespace
}  // namespace impulse
