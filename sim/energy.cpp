#include "sim/energy.hpp"

#include <numeric>

namespace impulse {

void Energy::evaluate_values_and_slopes_at_both_ends(const Positions& x, const Positions& d, double* values0,
                                                     double* slopes0, double* values1, double* slopes1) const {
  evaluate_values_and_slopes(x, d, values0, slopes0);
  const Positions end = x + d;
  evaluate_values_and_slopes(end, d, values1, slopes1);
}

double Energy::value(const Positions& x) const {
  std::vector<double> values(stencil_count());
  evaluate_values(x, values.data());
  return std::accumulate(values.begin(), values.end(), 0.0);
}

Eigen::VectorXd Energy::gradient(const Positions& x) const {
  const int n = stencil_size(), dofs = 3 * n;
  std::vector<double> grads(static_cast<size_t>(stencil_count()) * dofs);
  evaluate_derivatives(x, false, grads.data(), nullptr);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(x.size());
  for (int s = 0; s < stencil_count(); ++s) {
    const int* v = stencil_vertices(s);
    for (int a = 0; a < dofs; ++a) g[3 * v[a / 3] + a % 3] += grads[size_t(s) * dofs + a];
  }
  return g;
}

Eigen::SparseMatrix<double> Energy::hessian(const Positions& x, bool project_spd) const {
  const int n = stencil_size(), dofs = 3 * n;
  std::vector<double> grads(static_cast<size_t>(stencil_count()) * dofs);
  std::vector<double> hess(static_cast<size_t>(stencil_count()) * dofs * dofs);
  evaluate_derivatives(x, project_spd, grads.data(), hess.data());
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(hess.size());
  for (int s = 0; s < stencil_count(); ++s) {
    const int* v = stencil_vertices(s);
    const double* h = hess.data() + size_t(s) * dofs * dofs;
    for (int b = 0; b < dofs; ++b)
      for (int a = 0; a < dofs; ++a)
        triplets.emplace_back(3 * v[a / 3] + a % 3, 3 * v[b / 3] + b % 3, h[b * dofs + a]);
  }
  Eigen::SparseMatrix<double> H(x.size(), x.size());
  H.setFromTriplets(triplets.begin(), triplets.end());
  return H;
}

}  // namespace impulse
