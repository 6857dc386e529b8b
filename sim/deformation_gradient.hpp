#pragma once
// The linear map from an element's vertex positions to its deformation
// gradient, F = Ds Dm^-1 with Ds = [x1 - x0, ..., x_{N-1} - x0] (3 by K, K = N-1)
// and Dm the same differences in rest (material) coordinates [Sifakis and Barbic
// 2012]. N = 4 for tetrahedra (F is 3x3), N = 3 for triangles (F is 3x2, the rest
// triangle expressed in a 2D frame of its own plane).
#include <Eigen/Core>

namespace impulse {

template <int N>
class DeformationGradientMap {
 public:
  static constexpr int K = N - 1;
  static constexpr int kDofs = 3 * N;
  using MatK = Eigen::Matrix<double, K, K>;
  using MatF = Eigen::Matrix<double, 3, K>;
  using LocalVector = Eigen::Matrix<double, kDofs, 1>;
  using VecF = Eigen::Matrix<double, 3 * K, 1>;
  /// d vec(F) / d x, vec column-major: row 3j + i is F(i, j).
  using Jacobian = Eigen::Matrix<double, 3 * K, kDofs>;

  DeformationGradientMap() = default;
  explicit DeformationGradientMap(const MatK& rest_inverse) : Dm_inv_(rest_inverse) {}

  const MatK& rest_inverse() const { return Dm_inv_; }

  MatF deformation_gradient(const LocalVector& xs) const {
    MatF Ds;
    for (int k = 0; k < K; ++k) Ds.col(k) = xs.template segment<3>(3 * (k + 1)) - xs.template head<3>();
    return Ds * Dm_inv_;
  }

  /// Gradient with respect to the vertices of an energy whose derivative with
  /// respect to F is P, times a measure (volume or area): g = measure * J^T vec(P).
  LocalVector pull_back_gradient(const MatF& P, double measure) const {
    const MatF G = measure * P * Dm_inv_.transpose();  // column k: vertex k+1
    LocalVector g;
    g.template head<3>() = -G.rowwise().sum();
    for (int k = 0; k < K; ++k) g.template segment<3>(3 * (k + 1)) = G.col(k);
    return g;
  }

  Jacobian jacobian() const {
    Jacobian D = Jacobian::Zero();
    for (int j = 0; j < K; ++j) {
      double b0 = 0.0;
      for (int m = 1; m < N; ++m) {
        const double b = Dm_inv_(m - 1, j);
        b0 -= b;
        for (int i = 0; i < 3; ++i) D(3 * j + i, 3 * m + i) = b;
      }
      for (int i = 0; i < 3; ++i) D(3 * j + i, i) = b0;
    }
    return D;
  }

 private:
  MatK Dm_inv_ = MatK::Identity();
};

}  // namespace impulse
