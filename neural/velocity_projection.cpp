#include "neural/velocity_projection.hpp"

#include <Eigen/Dense>

namespace impulse {

void project_velocities(const Eigen::VectorXd& masses, const Positions& x, int begin, int end,
                        const MomentumTarget& target, Positions* v) {
  // A = C M^-1 C^T with C_i = m_i [I; [x_i]_x]: A = sum_i m_i [I, X_i^T; X_i, X_i X_i^T].
  // Expressed about the centre of mass c for conditioning, then mapped back.
  double M = 0.0;
  Vec3 c = Vec3::Zero();
  for (int i = begin; i < end; ++i) {
    M += masses[i];
    c += masses[i] * x.row(i).transpose();
  }
  c /= M;
  Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> r = Eigen::Matrix<double, 6, 1>::Zero();
  for (int i = begin; i < end; ++i) {
    const Vec3 q = x.row(i).transpose() - c;
    const Mat3 X = cross_matrix(q);
    A.block<3, 3>(0, 0) += masses[i] * Mat3::Identity();
    A.block<3, 3>(0, 3) += masses[i] * X.transpose();
    A.block<3, 3>(3, 0) += masses[i] * X;
    A.block<3, 3>(3, 3) += masses[i] * X * X.transpose();
    const Vec3 p = masses[i] * v->row(i).transpose();
    r.head<3>() += p;
    r.tail<3>() += q.cross(p);
  }
  // Targets about c: L_c = L_origin - c x P.
  r.head<3>() -= target.linear;
  r.tail<3>() -= target.angular - c.cross(target.linear);
  const Eigen::Matrix<double, 6, 1> lambda = A.ldlt().solve(r);
  for (int i = begin; i < end; ++i) {
    const Vec3 q = x.row(i).transpose() - c;
    // dv_i = -(lambda_P + [q_i]_x^T lambda_L) = -(lambda_P - q_i x lambda_L)
    v->row(i) -= (lambda.head<3>() - q.cross(lambda.tail<3>())).transpose();
  }
}

}  // namespace impulse
