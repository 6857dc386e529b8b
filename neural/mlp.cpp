#include "neural/mlp.hpp"

#include <cmath>

#include <unsupported/Eigen/SpecialFunctions>

#include "neural/fixed_width.hpp"

namespace impulse {

void Linear::apply(const MatrixF& x, MatrixF* y) const {
  y->resize(x.rows(), out());
  product(x.data(), x.rows(), x.cols(), 0, in(), 0.0f, y->data(), out());
  add_bias_rows(bias, y->data(), y->rows());
}

void Linear::product(const float* X, long rows, long ldx, long first, long k, float beta, float* Y, long ldy) const {
  if (!weight_bf16.empty() && first % 2 == 0 &&
      gemm_xwt_bf16(X, rows, k, ldx, weight_bf16.data() + first * out(), out(), beta, Y, ldy))
    return;
  gemm_xwt(X, rows, k, ldx, weight.data() + first * weight.rows(), out(), weight.rows(), beta, Y, ldy);
}

void Linear::use_bf16() { weight_bf16 = pack_bf16_vnni(weight.data(), out(), in(), weight.rows()); }

namespace {

// y = (x - mean) / sqrt(var + eps) * gamma + beta per row, var the biased
// variance (PyTorch's nn.LayerNorm); with a bias, x = row + bias, added in the
// same pass (the rows are 2-8 AVX-512 registers: a second pass over them cost
// as much as the add).
void layer_norm_rows(const LayerNorm& norm, const VectorF* bias, float* rows, long n) {
  const long d = norm.gamma.size();
  with_fixed_width(d, [&](auto width) {
    constexpr int W = decltype(width)::value;
    const ConstRowArray<W> g(norm.gamma.data(), d), b(norm.beta.data(), d);
    for (long i = 0; i < n; ++i) {
      RowArray<W> row(rows + i * d, d);
      if (bias) row += ConstRowArray<W>(bias->data(), d);
      const float mean = row.sum() / float(d);
      const float var = (row - mean).square().sum() / float(d);
      const float inv = 1.0f / std::sqrt(var + norm.eps);
      row = (row - mean) * inv * g + b;
    }
  });
}

}  // namespace

void LayerNorm::apply_rows(float* rows, long n) const { layer_norm_rows(*this, nullptr, rows, n); }

void LayerNorm::apply_rows_after_bias(const VectorF& bias, float* rows, long n) const {
  layer_norm_rows(*this, &bias, rows, n);
}

void add_bias_rows(const VectorF& bias, float* rows, long n) {
  const long d = bias.size();
  with_fixed_width(d, [&](auto width) {
    constexpr int W = decltype(width)::value;
    const ConstRowArray<W> b(bias.data(), d);
    for (long i = 0; i < n; ++i) RowArray<W>(rows + i * d, d) += b;
  });
}

// GELU(x) = x Phi(x) = x (1 + erf(x / sqrt 2)) / 2 [Hendrycks & Gimpel 2016],
// PyTorch's default (exact) form. erf is Eigen's vectorized rational
// approximation (unsupported/Eigen/SpecialFunctions, "accurate up to a couple of
// ulp in [-4, 4]"); libm's scalar erff, with the expf it calls, took half of a
// MomentumGNN step on the Armadillo (perf, docs/performance.md "GELU").
void gelu_inplace(float* p, long n) {
  Eigen::Map<Eigen::ArrayXf> a(p, n);
  a = 0.5f * a * (1.0f + (a * 0.70710678118654752f).erf());
}

void bias_gelu_rows(const VectorF& bias, float* rows, long n) {
  const long d = bias.size();
  with_fixed_width(d, [&](auto width) {
    constexpr int W = decltype(width)::value;
    if constexpr (W == Eigen::Dynamic) {
      // Any other width: the two passes (Eigen's erf on a row with a scalar
      // remainder need not round as on whole packets).
      add_bias_rows(bias, rows, n);
      gelu_inplace(rows, n * d);
    } else {
      const ConstRowArray<W> b(bias.data(), d);
      for (long i = 0; i < n; ++i) {
        RowArray<W> row(rows + i * d, d);
        const Eigen::Array<float, W, 1> a = row + b;
        row = 0.5f * a * (1.0f + (a * 0.70710678118654752f).erf());
      }
    }
  });
}

float* MlpWorkspace::local(size_t n) {
  std::vector<float>& buffer = hidden.local();
  if (buffer.size() < n) buffer.resize(n);
  return buffer.data();
}

void Mlp::finish_block(long begin, long n, float* h, MatrixF* y, StageTimes& stages) const {
  const long width = hidden.out(), m = out();
  {
    StageTimes::Scope scope(stages, StageTimes::Pointwise);
    bias_gelu_rows(hidden.bias, h, n);
  }
  float* y_rows = y->data() + begin * m;
  {
    StageTimes::Scope scope(stages, StageTimes::Matmul);
    output.product(h, n, width, 0, width, 0.0f, y_rows, m);
  }
  StageTimes::Scope scope(stages, StageTimes::Pointwise);
  if (has_norm) {
    norm.apply_rows_after_bias(output.bias, y_rows, n);
  } else {
    add_bias_rows(output.bias, y_rows, n);
  }
}

void Mlp::apply(const MatrixF& x, MatrixF* y, MlpWorkspace* ws, NeuralPhaseTimes* times) const {
  const long k = in();
  auto input_product = [&](long begin, long end, float* h, StageTimes& stages) {
    StageTimes::Scope scope(stages, StageTimes::Matmul);
    hidden.product(x.data() + begin * x.cols(), end - begin, x.cols(), 0, k, 0.0f, h, hidden.out());
  };
  apply_blocks(x.rows(), input_product, [](long, long, StageTimes&) {}, y, ws, times);
}

}  // namespace impulse
