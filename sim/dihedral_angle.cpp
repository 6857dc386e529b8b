#include "sim/dihedral_angle.hpp"

#include <unsupported/Eigen/AutoDiff>

namespace impulse {

Eigen::Matrix<double, 12, 12> dihedral_angle_hessian(const Eigen::Matrix<double, 12, 1>& xs) {
  using Dual = Eigen::AutoDiffScalar<Eigen::Matrix<double, 12, 1>>;
  Vec3T<Dual> p[4];
  for (int v = 0; v < 4; ++v)
    for (int c = 0; c < 3; ++c) p[v][c] = Dual(xs[3 * v + c], 12, 3 * v + c);
  const Eigen::Matrix<Dual, 12, 1> g = dihedral_angle_gradient<Dual>(p[0], p[1], p[2], p[3]);
  Eigen::Matrix<double, 12, 12> H;
  for (int r = 0; r < 12; ++r) {
    if (g[r].derivatives().size() == 0)
      H.row(r).setZero();
    else
      H.row(r) = g[r].derivatives().transpose();
  }
  return 0.5 * (H + H.transpose());
}

}  // namespace impulse
