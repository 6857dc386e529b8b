#include "sim/materials/stvk_membrane.hpp"

#include <stdexcept>

#include "sim/spd_projection.hpp"

namespace impulse {

StvkMembraneEnergy::StvkMembraneEnergy(const Positions& rest, const TriList& triangles,
                                       const ShellMaterial& material)
    : thickness_(material.thickness) {
  const LameParameters lame =
      plane_stress_lame_parameters(material.youngs_modulus, material.poisson_ratio);
  mu_ = lame.mu;
  lambda_ = lame.lambda;
  const int n = static_cast<int>(triangles.rows());
  stencils_.resize(n);
  maps_.resize(n);
  rest_area_.resize(n);
  for (int t = 0; t < n; ++t) {
    for (int k = 0; k < 3; ++k) stencils_[t][k] = triangles(t, k);
    const Vec3 X0 = rest.row(triangles(t, 0)), X1 = rest.row(triangles(t, 1)),
               X2 = rest.row(triangles(t, 2));
    const Vec3 e1 = X1 - X0, e2 = X2 - X0;
    const double area = 0.5 * e1.cross(e2).norm();
    if (!(area > 0.0))
      throw std::invalid_argument("triangle " + std::to_string(t) + " has zero rest area");
    // 2D frame of the rest triangle: u along e1, w in-plane orthogonal to u.
    const Vec3 u = e1.normalized();
    const Vec3 w = (e2 - e2.dot(u) * u).normalized();
    Eigen::Matrix2d Dm;
    Dm << e1.norm(), e2.dot(u), 0.0, e2.dot(w);
    rest_area_[t] = area;
    maps_[t] = DeformationGradientMap<3>(Dm.inverse());
  }
}

Eigen::Matrix2d StvkMembraneEnergy::second_piola(const MatF& F) const {
  const Eigen::Matrix2d E = 0.5 * (F.transpose() * F - Eigen::Matrix2d::Identity());
  return 2.0 * mu_ * E + lambda_ * E.trace() * Eigen::Matrix2d::Identity();
}

double StvkMembraneEnergy::psi(const MatF& F) const {
  const Eigen::Matrix2d E = 0.5 * (F.transpose() * F - Eigen::Matrix2d::Identity());
  return thickness_ * (mu_ * E.squaredNorm() + 0.5 * lambda_ * E.trace() * E.trace());
}

StvkMembraneEnergy::MatF StvkMembraneEnergy::first_piola(const MatF& F) const {
  return thickness_ * F * second_piola(F);
}

Eigen::Matrix<double, 6, 6> StvkMembraneEnergy::psi_hessian(const MatF& F) const {
  // dP = dF S + F dS,  dS = 2 mu dE + lambda tr(dE) I,  dE = sym(F^T dF).
  const Eigen::Matrix2d S = second_piola(F);
  Eigen::Matrix<double, 6, 6> H;
  for (int c = 0; c < 6; ++c) {
    MatF dF = MatF::Zero();
    dF(c % 3, c / 3) = 1.0;
    const Eigen::Matrix2d dE = 0.5 * (dF.transpose() * F + F.transpose() * dF);
    const Eigen::Matrix2d dS = 2.0 * mu_ * dE + lambda_ * dE.trace() * Eigen::Matrix2d::Identity();
    const MatF dP = thickness_ * (dF * S + F * dS);
    H.col(c) = Eigen::Map<const Eigen::Matrix<double, 6, 1>>(dP.data());
  }
  return H;
}

double StvkMembraneEnergy::local_value(int s, const LocalVector& xs) const {
  return rest_area_[s] * psi(maps_[s].deformation_gradient(xs));
}

StvkMembraneEnergy::LocalVector StvkMembraneEnergy::local_gradient(int s,
                                                                   const LocalVector& xs) const {
  return maps_[s].pull_back_gradient(first_piola(maps_[s].deformation_gradient(xs)),
                                     rest_area_[s]);
}

double StvkMembraneEnergy::local_value_and_gradient(int s, const LocalVector& xs, LocalVector* gradient) const {
  const MatF F = maps_[s].deformation_gradient(xs);
  *gradient = maps_[s].pull_back_gradient(first_piola(F), rest_area_[s]);
  return rest_area_[s] * psi(F);
}

StvkMembraneEnergy::LocalMatrix StvkMembraneEnergy::local_hessian(int s, const LocalVector& xs,
                                                                  bool project_spd) const {
  Eigen::Matrix<double, 6, 6> HF = psi_hessian(maps_[s].deformation_gradient(xs));
  if (project_spd) HF = project_to_psd<6>(HF);
  return maps_[s].pull_back_hessian(HF, rest_area_[s]);  // rest_area_[s] * J^T HF J
}

}  // namespace impulse
