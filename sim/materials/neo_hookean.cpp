#include "sim/materials/neo_hookean.hpp"

#include <stdexcept>

#include "sim/materials/neo_hookean_eigensystem.hpp"

namespace impulse {
namespace {

/// dJ/dF = cof(F): columns f1 x f2, f2 x f0, f0 x f1.
Mat3 det_gradient(const Mat3& F) {
  Mat3 g;
  g.col(0) = F.col(1).cross(F.col(2));
  g.col(1) = F.col(2).cross(F.col(0));
  g.col(2) = F.col(0).cross(F.col(1));
  return g;
}

/// d^2 J / dF^2 on vec(F): block (a, b) is d g_a / d f_b.
Eigen::Matrix<double, 9, 9> det_hessian(const Mat3& F) {
  Eigen::Matrix<double, 9, 9> H = Eigen::Matrix<double, 9, 9>::Zero();
  const Mat3 f0 = cross_matrix(F.col(0)), f1 = cross_matrix(F.col(1)), f2 = cross_matrix(F.col(2));
  H.block<3, 3>(0, 3) = -f2;
  H.block<3, 3>(0, 6) = f1;
  H.block<3, 3>(3, 0) = f2;
  H.block<3, 3>(3, 6) = -f0;
  H.block<3, 3>(6, 0) = -f1;
  H.block<3, 3>(6, 3) = f0;
  return H;
}

}  // namespace

NeoHookeanEnergy::NeoHookeanEnergy(const Positions& rest, const TetList& tets,
                                   const SolidMaterial& material) {
  const LameParameters lame = lame_parameters(material.youngs_modulus, material.poisson_ratio);
  mu_ = lame.mu;
  lambda_shifted_ = lame.lambda + lame.mu;
  const int n = static_cast<int>(tets.rows());
  stencils_.resize(n);
  maps_.resize(n);
  rest_volume_.resize(n);
  for (int t = 0; t < n; ++t) {
    Mat3 Dm;
    for (int k = 0; k < 3; ++k) {
      stencils_[t][k + 1] = tets(t, k + 1);
      Dm.col(k) = (rest.row(tets(t, k + 1)) - rest.row(tets(t, 0))).transpose();
    }
    stencils_[t][0] = tets(t, 0);
    const double det = Dm.determinant();
    if (!(det > 0.0))
      throw std::invalid_argument("tet " + std::to_string(t) + " has non-positive rest volume");
    rest_volume_[t] = det / 6.0;
    maps_[t] = DeformationGradientMap<4>(Dm.inverse());
  }
}

double NeoHookeanEnergy::psi(const Mat3& F) const { return psi(F, F.determinant()); }

double NeoHookeanEnergy::psi(const Mat3& F, double J) const {
  return 0.5 * mu_ * (F.squaredNorm() - 3.0) - mu_ * (J - 1.0) +
         0.5 * lambda_shifted_ * (J - 1.0) * (J - 1.0);
}

Mat3 NeoHookeanEnergy::first_piola(const Mat3& F) const { return first_piola(F, F.determinant()); }

Mat3 NeoHookeanEnergy::first_piola(const Mat3& F, double J) const {
  return mu_ * F + (lambda_shifted_ * (J - 1.0) - mu_) * det_gradient(F);
}

Eigen::Matrix<double, 9, 9> NeoHookeanEnergy::psi_hessian(const Mat3& F) const {
  const double J = F.determinant();
  const Mat3 g = det_gradient(F);
  const Eigen::Map<const Eigen::Matrix<double, 9, 1>> vg(g.data());
  Eigen::Matrix<double, 9, 9> H = mu_ * Eigen::Matrix<double, 9, 9>::Identity();
  H.noalias() += lambda_shifted_ * vg * vg.transpose();
  H += (lambda_shifted_ * (J - 1.0) - mu_) * det_hessian(F);
  return H;
}

double NeoHookeanEnergy::local_value(int s, const LocalVector& xs) const {
  return rest_volume_[s] * psi(maps_[s].deformation_gradient(xs));
}

NeoHookeanEnergy::LocalVector NeoHookeanEnergy::local_gradient(int s, const LocalVector& xs) const {
  return maps_[s].pull_back_gradient(first_piola(maps_[s].deformation_gradient(xs)),
                                     rest_volume_[s]);
}

double NeoHookeanEnergy::local_value_and_gradient(int s, const LocalVector& xs, LocalVector* gradient) const {
  const Mat3 F = maps_[s].deformation_gradient(xs);
  const double J = F.determinant();
  *gradient = maps_[s].pull_back_gradient(first_piola(F, J), rest_volume_[s]);
  return rest_volume_[s] * psi(F, J);
}

NeoHookeanEnergy::LocalMatrix NeoHookeanEnergy::local_hessian(int s, const LocalVector& xs,
                                                              bool project_spd) const {
  const Mat3 F = maps_[s].deformation_gradient(xs);
  Eigen::Matrix<double, 9, 9> HF = psi_hessian(F);
  // The clamp of negative eigenvalues from the energy's analytic eigensystem
  // (equal to project_to_psd<9> up to rounding, about 4x cheaper).
  if (project_spd) HF = project_neo_hookean_hessian(F, mu_, lambda_shifted_, HF);
  return maps_[s].pull_back_hessian(HF, rest_volume_[s]);  // rest_volume_[s] * J^T HF J
}

void NeoHookeanEnergy::mark_inverted(const Positions& x, std::vector<char>* inverted) const {
  inverted->resize(stencil_count());
  tbb::parallel_for(0, stencil_count(), [&](int s) {
    (*inverted)[s] = maps_[s].deformation_gradient(gather(x, s)).determinant() <= 0.0;
  });
}

}  // namespace impulse
