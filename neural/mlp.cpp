#include "neural/mlp.hpp"

#include <cmath>

#include <tbb/parallel_for.h>

namespace impulse {

void Linear::apply(const MatrixF& x, MatrixF* y) const {
  y->noalias() = x * weight.transpose();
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

void gelu_inplace(MatrixF* x) {
  float* p = x->data();
  const long n = x->size();
  tbb::parallel_for(tbb::blocked_range<long>(0, n, 4096), [&](const tbb::blocked_range<long>& r) {
    for (long i = r.begin(); i < r.end(); ++i)
      p[i] = 0.5f * p[i] * (1.0f + std::erf(p[i] * 0.70710678118654752f));
  });
}

void Mlp::apply(const MatrixF& x, MatrixF* y, MatrixF* scratch) const {
  hidden.apply(x, scratch);
  gelu_inplace(scratch);
  output.apply(*scratch, y);
  if (has_norm) norm.apply_inplace(y);
}

}  // namespace impulse
