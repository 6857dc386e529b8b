#include "sim/materials/discrete_shell_bending.hpp"

#include <map>
#include <stdexcept>

#include "sim/dihedral_angle.hpp"
#include "sim/spd_projection.hpp"

namespace impulse {
namespace {

Vec3 point(const Eigen::Matrix<double, 12, 1>& xs, int v) { return xs.segment<3>(3 * v); }

double hinge_angle(const Eigen::Matrix<double, 12, 1>& xs) {
  return dihedral_angle<double>(point(xs, 0), point(xs, 1), point(xs, 2), point(xs, 3));
}

bool degenerate(const Eigen::Matrix<double, 12, 1>& xs) {
  return is_degenerate_hinge<double>(point(xs, 0), point(xs, 1), point(xs, 2), point(xs, 3));
}

}  // namespace

std::vector<Hinge> find_hinges(const TriList& triangles) {
  // For each undirected edge, the (triangle, opposite vertex, edge direction) uses.
  struct Use {
    int opposite;
    bool forward;  // the triangle lists the edge as (min, max)
  };
  std::map<std::pair<int, int>, std::vector<Use>> edges;
  for (int t = 0; t < triangles.rows(); ++t)
    for (int k = 0; k < 3; ++k) {
      const int a = triangles(t, k), b = triangles(t, (k + 1) % 3), c = triangles(t, (k + 2) % 3);
      edges[{std::min(a, b), std::max(a, b)}].push_back({c, a < b});
    }
  std::vector<Hinge> hinges;
  for (const auto& [edge, uses] : edges) {
    if (uses.size() > 2)
      throw std::invalid_argument("non-manifold edge (" + std::to_string(edge.first) + ", " +
                                  std::to_string(edge.second) + ") shared by " +
                                  std::to_string(uses.size()) + " triangles");
    if (uses.size() < 2) continue;
    const Use& A = uses[0].forward ? uses[0] : uses[1];
    const Use& B = uses[0].forward ? uses[1] : uses[0];
    if (A.forward == B.forward)
      throw std::invalid_argument("inconsistently oriented triangles at edge (" +
                                  std::to_string(edge.first) + ", " +
                                  std::to_string(edge.second) + ")");
    hinges.push_back({{edge.first, edge.second, A.opposite, B.opposite}});
  }
  return hinges;
}

DiscreteShellBendingEnergy::DiscreteShellBendingEnergy(const Positions& rest,
                                                       const TriList& triangles,
                                                       const ShellMaterial& material) {
  const double kb = 0.5 * material.bending_scale *
                    flexural_rigidity(material.youngs_modulus, material.poisson_ratio,
                                      material.thickness);
  for (const Hinge& h : find_hinges(triangles)) {
    Stencil st = h.vertices;
    LocalVector xs;
    for (int i = 0; i < 4; ++i) xs.segment<3>(3 * i) = rest.row(st[i]).transpose();
    if (degenerate(xs)) continue;  // no bending across a degenerate rest hinge
    const Vec3 e = point(xs, 1) - point(xs, 0);
    const double areaA = 0.5 * e.cross(point(xs, 2) - point(xs, 0)).norm();
    const double areaB = 0.5 * e.cross(point(xs, 3) - point(xs, 0)).norm();
    stencils_.push_back(st);
    rest_angle_.push_back(hinge_angle(xs));
    stiffness_.push_back(kb * 3.0 * e.squaredNorm() / (areaA + areaB));
  }
}

double DiscreteShellBendingEnergy::local_value(int s, const LocalVector& xs) const {
  if (degenerate(xs)) return 0.0;
  const double d = wrap_angle(hinge_angle(xs) - rest_angle_[s]);
  return stiffness_[s] * d * d;
}

DiscreteShellBendingEnergy::LocalVector DiscreteShellBendingEnergy::local_gradient(
    int s, const LocalVector& xs) const {
  if (degenerate(xs)) return LocalVector::Zero();
  const double d = wrap_angle(hinge_angle(xs) - rest_angle_[s]);
  return 2.0 * stiffness_[s] * d *
         dihedral_angle_gradient<double>(point(xs, 0), point(xs, 1), point(xs, 2), point(xs, 3));
}

DiscreteShellBendingEnergy::LocalMatrix DiscreteShellBendingEnergy::local_hessian(
    int s, const LocalVector& xs, bool project_spd) const {
  if (degenerate(xs)) return LocalMatrix::Zero();
  const double d = wrap_angle(hinge_angle(xs) - rest_angle_[s]);
  const LocalVector g =
      dihedral_angle_gradient<double>(point(xs, 0), point(xs, 1), point(xs, 2), point(xs, 3));
  LocalMatrix H = 2.0 * stiffness_[s] * (g * g.transpose() + d * dihedral_angle_hessian(xs));
  return project_spd ? project_to_psd<12>(H) : H;
}

}  // namespace impulse
