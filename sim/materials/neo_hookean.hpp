#pragma once
// Stable Neo-Hookean energy for tetrahedra [Smith, de Goes and Kim 2018],
// in the rest-stable form of [Kim and Eberle 2022, "Dynamic Deformables"]:
//
//   \Psi(F) = \frac{\mu}{2}(\mathrm{tr}(F^T F) - 3) - \mu (J - 1) + \frac{\lambda'}{2}(J - 1)^2,
//   J = \det F,  \lambda' = \lambda + \mu,
//
// per unit rest volume; E_e = V_e \Psi(F_e). \Psi(I) = 0, \partial\Psi/\partial F(I) = 0,
// and the linearization is linear elasticity with Lame parameters (mu, lambda)
// (the shift lambda' = lambda + mu gives mu |eps|^2 + lambda/2 tr(eps)^2). Unlike the
// classic log(J) Neo-Hookean it is finite and smooth for every F, including
// inverted elements (J <= 0), which is why impulse uses it (docs/physics.md).
#include "sim/deformation_gradient.hpp"
#include "sim/materials/material_parameters.hpp"
#include "sim/stencil_energy.hpp"

namespace impulse {

class NeoHookeanEnergy final : public StencilEnergy<4> {
 public:
  /// rest: #V by 3 rest positions; tets: #T by 4 global indices (positively
  /// oriented); the material applies to every tet.
  NeoHookeanEnergy(const Positions& rest, const TetList& tets, const SolidMaterial& material);

  std::string name() const override { return "neo_hookean"; }
  double local_value(int s, const LocalVector& xs) const override;
  LocalVector local_gradient(int s, const LocalVector& xs) const override;
  /// Both from one F and one J = det F (the line search's pass): bitwise
  /// local_value and local_gradient, which each computed them.
  double local_value_and_gradient(int s, const LocalVector& xs, LocalVector* gradient) const override;
  LocalMatrix local_hessian(int s, const LocalVector& xs, bool project_spd) const override;
  void mark_inverted(const Positions& x, std::vector<char>* inverted) const override;

  double rest_volume(int s) const { return rest_volume_[s]; }

  // Per unit rest volume, as functions of F (exposed for tests).
  double psi(const Mat3& F) const;
  Mat3 first_piola(const Mat3& F) const;
  /// d^2 Psi / dF^2 on column-major vec(F) (9 by 9).
  Eigen::Matrix<double, 9, 9> psi_hessian(const Mat3& F) const;

 private:
  double psi(const Mat3& F, double J) const;
  Mat3 first_piola(const Mat3& F, double J) const;

  double mu_, lambda_shifted_;
  std::vector<DeformationGradientMap<4>> maps_;
  std::vector<double> rest_volume_;
};

}  // namespace impulse
