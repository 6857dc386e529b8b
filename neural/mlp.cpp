#include "neural/mlp.hpp"

#include <cmath>

#include <tbb/parallel_for.h>
#include <unsupported/Eigen/SpecialFunctions>

#include "sim/phase_clock.hpp"

extern "C" void sgemm_(const char* transa, const char* transb, const int* m, const int* n,
                       const int* k, const float* alpha, const float* a, const int* lda,
                       const float* b, const int* ldb, const float* beta, float* c, const int* ldc);

namespace impulse {

void gemm_xwt(const float* X, long rows, long k, long ldx, const float* W, long out, long ldw,
              float beta, float* Y, long ldy) {
  if (rows == 0 || out == 0) return;
  // Column-major view: Y^T (out x rows) = W (out x k) X^T; row-major W is W^T
  // column-major, hence transa = 'T'.
  const int m = int(out), n = int(rows), kk = int(k), lda = int(ldw), ldb = int(ldx), ldc = int(ldy);
  const float one = 1.0f;
  sgemm_("T", "N", &m, &n, &kk, &one, W, &lda, X, &ldb, &beta, Y, &ldc);
}

void Linear::apply(const MatrixF& x, MatrixF* y) const {
  y->resize(x.rows(), out());
  gemm_xwt(x.data(), x.rows(), in(), x.cols(), weight.data(), out(), weight.cols(), 0.0f, y->data(), out());
  y->rowwise() += bias.transpose();
}

void LayerNorm::apply_inplace(MatrixF* x) const {
  const long n = x->rows(), d = x->cols();
  tbb::parallel_for(tbb::blocked_range<long>(0, n, 256), [&](const tbb::blocked_range<long>& r) {
    for (long i = r.begin(); i < r.end(); ++i) {
      auto row = x->row(i);
      const float mean = row.sum() / float(d);
      const float var = (row.array() - mean).square().sum() / float(d);
      const float inv = 1.0f / std::sqrt(var + eps);
      row = ((row.array() - mean) * inv * gamma.transpose().array() + beta.transpose().array()).matrix();
    }
  });
}

// GELU(x) = x Phi(x) = x (1 + erf(x / sqrt 2)) / 2 [Hendrycks & Gimpel 2016],
// PyTorch's default (exact) form. erf is Eigen's vectorized rational
// approximation (unsupported/Eigen/SpecialFunctions, "accurate up to a couple of
// ulp in [-4, 4]"), eight floats per instruction; libm's scalar erff, with the
// expf it calls, took half of a MomentumGNN step on the Armadillo (perf,
// docs/performance.md "GELU").
void gelu_inplace(float* p, long n) {
  tbb::parallel_for(tbb::blocked_range<long>(0, n, 8192), [&](const tbb::blocked_range<long>& r) {
    Eigen::Map<Eigen::ArrayXf> a(p + r.begin(), r.size());
    a = 0.5f * a * (1.0f + (a * 0.70710678118654752f).erf());
  });
}

void gelu_inplace(MatrixF* x) { gelu_inplace(x->data(), x->size()); }

void Mlp::apply(const MatrixF& x, MatrixF* y, MatrixF* scratch, NeuralPhaseTimes* times) const {
  {
    PhaseClock clock(phase_slot(times, &NeuralPhaseTimes::matmul_ms));
    hidden.apply(x, scratch);
  }
  {
    PhaseClock clock(phase_slot(times, &NeuralPhaseTimes::pointwise_ms));
    gelu_inplace(scratch);
  }
  {
    PhaseClock clock(phase_slot(times, &NeuralPhaseTimes::matmul_ms));
    output.apply(*scratch, y);
  }
  PhaseClock clock(phase_slot(times, &NeuralPhaseTimes::pointwise_ms));
  if (has_norm) norm.apply_inplace(y);
}

}  // namespace impulse
