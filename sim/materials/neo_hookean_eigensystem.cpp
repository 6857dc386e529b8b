#include "sim/materials/neo_hookean_eigensystem.hpp"

#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

namespace impulse {
namespace {

/// F = U diag(sigma) V^T with det U = det V = +1; sigma_3 < 0 for an inverted F.
void rotation_variant_svd(const Mat3& F, Mat3* U, Vec3* sigma, Mat3* V) {
  const Eigen::JacobiSVD<Mat3> svd(F, Eigen::ComputeFullU | Eigen::ComputeFullV);
  *U = svd.matrixU();
  *V = svd.matrixV();
  *sigma = svd.singularValues();
  if (U->determinant() < 0) {
    U->col(2) *= -1.0;
    (*sigma)[2] *= -1.0;
  }
  if (V->determinant() < 0) {
    V->col(2) *= -1.0;
    (*sigma)[2] *= -1.0;
  }
}

/// vec(U M V^T), column-major, for M = a e_i e_j^T + b e_j e_i^T.
Eigen::Matrix<double, 9, 1> mode(const Mat3& U, const Mat3& V, int i, int j, double a, double b) {
  const Mat3 Q = a * U.col(i) * V.col(j).transpose() + b * U.col(j) * V.col(i).transpose();
  return Eigen::Map<const Eigen::Matrix<double, 9, 1>>(Q.data());
}

/// Everything but the eigenvectors: F's SVD frame, the scaling block's
/// eigenvectors w, and the nine eigenvalues (twists 0-2, flips 3-5, scalings 6-8).
struct Frame {
  Mat3 U, V, w;
  Vec3 sigma;
  Eigen::Matrix<double, 9, 1> values;
};

constexpr int kPairs[3][3] = {{1, 2, 0}, {0, 2, 1}, {0, 1, 2}};  // (i, j, k)

Frame frame_of(const Mat3& F, double mu, double lambda_shifted) {
  Frame f;
  rotation_variant_svd(F, &f.U, &f.sigma, &f.V);
  const Vec3& sg = f.sigma;
  const double J = sg.prod(), s = lambda_shifted * (J - 1.0) - mu;
  for (int p = 0; p < 3; ++p) {
    f.values[p] = mu + s * sg[kPairs[p][2]];
    f.values[3 + p] = mu - s * sg[kPairs[p][2]];
  }
  const Vec3 q(sg[1] * sg[2], sg[0] * sg[2], sg[0] * sg[1]);
  Mat3 A = mu * Mat3::Identity() + lambda_shifted * q * q.transpose();
  A(0, 1) += s * sg[2];
  A(1, 0) += s * sg[2];
  A(0, 2) += s * sg[1];
  A(2, 0) += s * sg[1];
  A(1, 2) += s * sg[0];
  A(2, 1) += s * sg[0];
  const Eigen::SelfAdjointEigenSolver<Mat3> scaling(A);
  f.values.tail<3>() = scaling.eigenvalues();
  f.w = scaling.eigenvectors();
  return f;
}

/// The unit eigenvector of f.values[k] on vec(F).
Eigen::Matrix<double, 9, 1> eigenvector(const Frame& f, int k) {
  const double r = std::sqrt(0.5);
  if (k < 6) {
    const int i = kPairs[k % 3][0], j = kPairs[k % 3][1];
    return mode(f.U, f.V, i, j, r, k < 3 ? -r : r);
  }
  const Mat3 Q = f.U * f.w.col(k - 6).asDiagonal() * f.V.transpose();
  return Eigen::Map<const Eigen::Matrix<double, 9, 1>>(Q.data());
}

}  // namespace

NeoHookeanEigensystem neo_hookean_eigensystem(const Mat3& F, double mu, double lambda_shifted) {
  const Frame f = frame_of(F, mu, lambda_shifted);
  NeoHookeanEigensystem e;
  e.values = f.values;
  for (int k = 0; k < 9; ++k) e.vectors.col(k) = eigenvector(f, k);
  return e;
}

Eigen::Matrix<double, 9, 9> project_neo_hookean_hessian(const Mat3& F, double mu, double lambda_shifted,
                                                        const Eigen::Matrix<double, 9, 9>& H) {
  const Frame f = frame_of(F, mu, lambda_shifted);
  if (f.values.minCoeff() >= 0.0) return H;
  Eigen::Matrix<double, 9, 9> P = H;
  for (int k = 0; k < 9; ++k)
    if (f.values[k] < 0.0) {
      const Eigen::Matrix<double, 9, 1> v = eigenvector(f, k);
      P.noalias() -= f.values[k] * v * v.transpose();
    }
  return P;
}

}  // namespace impulse
