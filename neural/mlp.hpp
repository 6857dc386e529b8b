#pragma once
// Float32 multilayer perceptrons with the layout of PyTorch's nn.Linear
// (weight: out x in, y = x W^T + b), GELU (exact erf form, PyTorch's default)
// and LayerNorm (eps 1e-5). Activations are (rows x features) row-major, one row
// per node or edge, so every layer is one matrix product over all of them.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sim/stepper.hpp"

namespace impulse {

using MatrixF = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using VectorF = Eigen::VectorXf;

struct Linear {
  MatrixF weight;  ///< out x in
  VectorF bias;    ///< out
  int in() const { return int(weight.cols()); }
  int out() const { return int(weight.rows()); }
  /// y = x W^T + b.
  void apply(const MatrixF& x, MatrixF* y) const;
  double flops(long rows) const { return 2.0 * rows * in() * out(); }
};

struct LayerNorm {
  VectorF gamma, beta;
  float eps = 1e-5f;
  void apply_inplace(MatrixF* x) const;
};

/// Linear -> GELU -> Linear [-> LayerNorm]: the 2-layer MLP of the paper (sec. 5.1).
struct Mlp {
  Linear hidden, output;
  bool has_norm = false;
  LayerNorm norm;
  int in() const { return hidden.in(); }
  int out() const { return output.out(); }
  /// y = MLP(x); with `times`, adds its products and its pointwise work there.
  void apply(const MatrixF& x, MatrixF* y, MatrixF* scratch, NeuralPhaseTimes* times = nullptr) const;
  double flops(long rows) const { return hidden.flops(rows) + output.flops(rows); }
};

/// GELU in place, exact erf form (PyTorch's default), vectorized.
void gelu_inplace(MatrixF* x);
void gelu_inplace(float* p, long n);

/// Y = beta Y + X W^T, with X (rows x k, leading dimension ldx), W (out x k,
/// leading dimension ldw; a column block of a wider weight matrix is allowed) and
/// Y (rows x out, leading dimension ldy), all row-major float32. Runs on the
/// system BLAS's sgemm (OpenBLAS).
void gemm_xwt(const float* X, long rows, long k, long ldx, const float* W, long out, long ldw,
              float beta, float* Y, long ldy);

}  // namespace impulse
