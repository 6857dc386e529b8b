#pragma once
// Basic array types shared across impulse. Positions and velocities are stored
// #V by 3, row-major, so that the flat vector (x0 y0 z0 x1 y1 z1 ...) used by the
// solvers is a view of the same memory.
#include <Eigen/Dense>

namespace impulse {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

/// #V by 3 array of points (m) or velocities (m/s), row-major.
using Positions = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
/// #T by 4 tetrahedra (vertex indices).
using TetList = Eigen::Matrix<int, Eigen::Dynamic, 4, Eigen::RowMajor>;
/// #F by 3 triangles (vertex indices).
using TriList = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;

/// The cross-product matrix [a]_x, with [a]_x b = a x b.
inline Mat3 cross_matrix(const Vec3& a) {
  Mat3 m;
  m << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return m;
}

/// Flat 3#V view of a #V by 3 row-major array.
inline Eigen::Map<Eigen::VectorXd> flat(Positions& x) {
  return Eigen::Map<Eigen::VectorXd>(x.data(), x.size());
}
inline Eigen::Map<const Eigen::VectorXd> flat(const Positions& x) {
  return Eigen::Map<const Eigen::VectorXd>(x.data(), x.size());
}

}  // namespace impulse
