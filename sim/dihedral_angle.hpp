#pragma once
// Signed dihedral angle of a hinge and its closed-form gradient [Wardetzky et
// al. 2007; Bridson et al. 2003]. A hinge is an interior edge (x0, x1) with the
// opposite vertex x2 of triangle A = (x0, x1, x2) and x3 of triangle B =
// (x0, x3, x1) (both oriented like the mesh, so B lists the edge reversed).
//
//   n_A = (x1 - x0) x (x2 - x0),  n_B = (x3 - x0) x (x1 - x0),  e = x1 - x0
//   \theta = \mathrm{atan2}((n_A \times n_B) \cdot e / |e|,\; n_A \cdot n_B)
//
// theta is 0 for a flat hinge and in (-pi, pi]. Gradient:
//   d theta/d x2 = -|e| n_A / |n_A|^2,   d theta/d x3 = -|e| n_B / |n_B|^2,
//   d theta/d x0 = -(1 - a2) g2 - (1 - a3) g3,  d theta/d x1 = -a2 g2 - a3 g3,
// with a_k = (x_k - x0).e / |e|^2. The four gradients sum to zero force and zero
// torque because theta is invariant to rigid motions (the paper, section 4.2).
//
// Templated on the scalar type so that the bending Hessian can be obtained by
// forward-mode differentiation of the closed-form gradient.
#include <cmath>

#include <Eigen/Geometry>

namespace impulse {

template <typename S>
using Vec3T = Eigen::Matrix<S, 3, 1>;

/// Relative threshold below which a hinge counts as degenerate: a triangle's
/// doubled area |n| below kDegenerateHinge * |e|^2, or a zero-length edge.
constexpr double kDegenerateHinge = 1e-10;

/// The quantities every hinge formula above starts from: the edge e = x1 - x0,
/// |e|^2 and the two face normals n_A, n_B (not normalized).
template <typename S>
struct HingeFrame {
  Vec3T<S> e, nA, nB;
  S e2;
};

template <typename S>
HingeFrame<S> hinge_frame(const Vec3T<S>& x0, const Vec3T<S>& x1, const Vec3T<S>& x2, const Vec3T<S>& x3) {
  HingeFrame<S> f;
  f.e = x1 - x0;
  f.e2 = f.e.squaredNorm();
  f.nA = f.e.cross(x2 - x0);
  f.nB = (x3 - x0).cross(f.e);
  return f;
}

/// A zero-length edge, or a face whose doubled area |n| is below kDegenerateHinge |e|^2.
template <typename S>
bool frame_is_degenerate(const HingeFrame<S>& f) {
  if (!(f.e2 > S(0))) return true;
  return !(f.nA.norm() > S(kDegenerateHinge) * f.e2) || !(f.nB.norm() > S(kDegenerateHinge) * f.e2);
}

template <typename S>
S frame_angle(const HingeFrame<S>& f) {
  using std::atan2;
  using std::sqrt;
  return atan2(f.nA.cross(f.nB).dot(f.e) / sqrt(f.e2), f.nA.dot(f.nB));
}

/// The closed-form gradient (the header's formulas) of a non-degenerate hinge.
template <typename S>
Eigen::Matrix<S, 12, 1> frame_gradient(const HingeFrame<S>& f, const Vec3T<S>& x0, const Vec3T<S>& x2,
                                    const Vec3T<S>& x3) {
  using std::sqrt;
  const S len = sqrt(f.e2);
  const Vec3T<S> g2 = -len / f.nA.squaredNorm() * f.nA;
  const Vec3T<S> g3 = -len / f.nB.squaredNorm() * f.nB;
  const S a2 = (x2 - x0).dot(f.e) / f.e2, a3 = (x3 - x0).dot(f.e) / f.e2;
  Eigen::Matrix<S, 12, 1> g;
  g.template segment<3>(0) = -(S(1) - a2) * g2 - (S(1) - a3) * g3;
  g.template segment<3>(3) = -a2 * g2 - a3 * g3;
  g.template segment<3>(6) = g2;
  g.template segment<3>(9) = g3;
  return g;
}

template <typename S>
bool is_degenerate_hinge(const Vec3T<S>& x0, const Vec3T<S>& x1, const Vec3T<S>& x2,
                         const Vec3T<S>& x3) {
  return frame_is_degenerate(hinge_frame(x0, x1, x2, x3));
}

template <typename S>
S dihedral_angle(const Vec3T<S>& x0, const Vec3T<S>& x1, const Vec3T<S>& x2, const Vec3T<S>& x3) {
  return frame_angle(hinge_frame(x0, x1, x2, x3));
}

/// Gradient of dihedral_angle with respect to (x0, x1, x2, x3), as a 12-vector.
/// Zero for a degenerate hinge.
template <typename S>
Eigen::Matrix<S, 12, 1> dihedral_angle_gradient(const Vec3T<S>& x0, const Vec3T<S>& x1,
                                                const Vec3T<S>& x2, const Vec3T<S>& x3) {
  const HingeFrame<S> f = hinge_frame(x0, x1, x2, x3);
  if (frame_is_degenerate(f)) return Eigen::Matrix<S, 12, 1>::Zero();
  return frame_gradient(f, x0, x2, x3);
}

/// The gradient of one hinge's angle, d theta / d (x0, x1, x2, x3).
using HingeGradient = Eigen::Matrix<double, 12, 1>;

/// dihedral_angle and dihedral_angle_gradient from one HingeFrame: false, and
/// neither output written, for a degenerate hinge (whose gradient is zero).
/// A null g gives the angle alone (the gradient costs more than the angle).
template <typename S>
bool dihedral_angle_and_gradient(const Vec3T<S>& x0, const Vec3T<S>& x1, const Vec3T<S>& x2, const Vec3T<S>& x3,
                                 S* theta, Eigen::Matrix<S, 12, 1>* g) {
  const HingeFrame<S> f = hinge_frame(x0, x1, x2, x3);
  if (frame_is_degenerate(f)) return false;
  *theta = frame_angle(f);
  if (g) *g = frame_gradient(f, x0, x2, x3);
  return true;
}

/// Wraps an angle difference to (-pi, pi].
inline double wrap_angle(double a) {
  while (a > M_PI) a -= 2.0 * M_PI;
  while (a <= -M_PI) a += 2.0 * M_PI;
  return a;
}

/// Hessian of the dihedral angle (12 by 12), by forward-mode differentiation of
/// the closed-form gradient (exact up to rounding). Zero for a degenerate hinge.
Eigen::Matrix<double, 12, 12> dihedral_angle_hessian(const Eigen::Matrix<double, 12, 1>& xs);

}  // namespace impulse
