#pragma once
// Discrete-shells hinge bending [Grinspun et al. 2003], one stencil per interior
// edge (x0, x1, x2, x3) as in sim/dihedral_angle.hpp:
//
//   E_e = k_b \frac{3 |\bar e|^2}{\bar A_A + \bar A_B} (\theta - \bar\theta)^2,
//   k_b = \frac{D}{2},  D = \frac{E h^3}{12 (1 - \nu^2)} \times \text{bending\_scale},
//
// with rest edge length |e|, rest triangle areas A_A, A_B and rest dihedral
// angle theta_bar (so a curved rest shape is at rest). The weight 3|e|^2/(A_A+A_B)
// makes the sum approximate the Willmore term D/2 \int (2H)^2 dA [Wardetzky et
// al. 2007]. theta - theta_bar is wrapped to (-pi, pi]. Degenerate hinges (a
// zero-area triangle or zero-length edge) contribute nothing.
#include "sim/materials/material_parameters.hpp"
#include "sim/mesh_topology.hpp"
#include "sim/stencil_energy.hpp"

namespace impulse {

class DiscreteShellBendingEnergy final : public StencilEnergy<4> {
 public:
  DiscreteShellBendingEnergy(const Positions& rest, const TriList& triangles,
                             const ShellMaterial& material);

  std::string name() const override { return "discrete_shell_bending"; }
  double local_value(int s, const LocalVector& xs) const override;
  LocalVector local_gradient(int s, const LocalVector& xs) const override;
  /// The angle computed once for both (the line search's pass).
  double local_value_and_gradient(int s, const LocalVector& xs, LocalVector* gradient) const override;
  LocalMatrix local_hessian(int s, const LocalVector& xs, bool project_spd) const override;

  double rest_angle(int s) const { return rest_angle_[s]; }
  double stiffness(int s) const { return stiffness_[s]; }

 private:
  std::vector<double> rest_angle_;
  std::vector<double> stiffness_;  ///< k_b 3|e|^2/(A_A + A_B), per hinge (N m)
};

}  // namespace impulse
