#pragma once
// St. Venant-Kirchhoff membrane on constant-strain triangles [Volino et al. 2009]:
//
//   E_t = h A_t \left( \mu \|E\|_F^2 + \frac{\lambda}{2} \mathrm{tr}(E)^2 \right),
//   E = \frac{1}{2}(F^T F - I),   F = [x_1 - x_0, x_2 - x_0] D_m^{-1}  (3 by 2),
//
// with h the thickness, A_t the rest area, D_m the rest edges in a 2D frame of
// the rest triangle, and plane-stress Lame parameters
// mu = E/(2(1+nu)), lambda = E nu/(1 - nu^2).
#include "sim/deformation_gradient.hpp"
#include "sim/materials/material_parameters.hpp"
#include "sim/stencil_energy.hpp"

namespace impulse {

class StvkMembraneEnergy final : public StencilEnergy<3> {
 public:
  using MatF = Eigen::Matrix<double, 3, 2>;

  StvkMembraneEnergy(const Positions& rest, const TriList& triangles, const ShellMaterial& material);

  std::string name() const override { return "stvk_membrane"; }
  double local_value(int s, const LocalVector& xs) const override;
  LocalVector local_gradient(int s, const LocalVector& xs) const override;
  /// Both from one F (the line search's pass): bitwise local_value and local_gradient.
  double local_value_and_gradient(int s, const LocalVector& xs, LocalVector* gradient) const override;
  LocalMatrix local_hessian(int s, const LocalVector& xs, bool project_spd) const override;

  double rest_area(int s) const { return rest_area_[s]; }

  // Per unit rest area (times thickness), as functions of the 3x2 F.
  double psi(const MatF& F) const;
  MatF first_piola(const MatF& F) const;
  /// d^2 Psi / dF^2 on column-major vec(F) (6 by 6).
  Eigen::Matrix<double, 6, 6> psi_hessian(const MatF& F) const;

 private:
  Eigen::Matrix2d second_piola(const MatF& F) const;

  double mu_, lambda_, thickness_;
  std::vector<DeformationGradientMap<3>> maps_;
  std::vector<double> rest_area_;
};

}  // namespace impulse
