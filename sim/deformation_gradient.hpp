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

  /// measure * J^T H J, the element Hessian from H = d2 psi / d vec(F)^2, by the
  /// structure of J: J = B (x) I3 with B(k, m) = d F(:, k) / d x_m (K by N), so the
  /// 3x3 block (a, b) of the result is measure * sum_{k,l} B(k, a) B(l, b) H_kl,
  /// H_kl the 3x3 block of H at (3k, 3l). About a third of the dense product's
  /// multiplications, and no general matrix-product kernel (Eigen runs the dense
  /// 9x12 products through its packed GEMM path, 6 % of an Armadillo `ie` run).
  Eigen::Matrix<double, kDofs, kDofs> pull_back_hessian(const Eigen::Matrix<double, 3 * K, 3 * K>& H,
                                                        double measure) const {
    Eigen::Matrix<double, K, N> B;
    for (int k = 0; k < K; ++k) {
      B(k, 0) = 0.0;
      for (int m = 1; m < N; ++m) {
        B(k, m) = Dm_inv_(m - 1, k);
        B(k, 0) -= B(k, m);
      }
    }
    Eigen::Matrix<double, 3 * K, kDofs> HB;  // H J: block (k, b) = sum_l H_kl B(l, b)
    for (int k = 0; k < K; ++k)
      for (int b = 0; b < N; ++b) {
        Eigen::Matrix3d sum = B(0, b) * H.template block<3, 3>(3 * k, 0);
        for (int l = 1; l < K; ++l) sum += B(l, b) * H.template block<3, 3>(3 * k, 3 * l);
        HB.template block<3, 3>(3 * k, 3 * b) = sum;
      }
    Eigen::Matrix<double, kDofs, kDofs> out;  // J^T (H J): block (a, b) = sum_k B(k, a) HB_kb
    for (int a = 0; a < N; ++a)
      for (int b = 0; b < N; ++b) {
        Eigen::Matrix3d sum = B(0, a) * HB.template block<3, 3>(0, 3 * b);
        for (int k = 1; k < K; ++k) sum += B(k, a) * HB.template block<3, 3>(3 * k, 3 * b);
        out.template block<3, 3>(3 * a, 3 * b) = measure * sum;
      }
    return out;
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
