#include "neural/mlp.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

#include "neural/fixed_width.hpp"
#include "neural/gelu.hpp"

namespace impulse {

void Linear::apply(const MatrixF& x, MatrixF* y) const {
  y->resize(x.rows(), out());
  product(x.data(), x.rows(), x.cols(), 0, in(), 0.0f, y->data(), out());
  add_bias_rows(bias, y->data(), y->rows());
}

void Linear::product(const float* X, long rows, long ldx, long first, long k, float beta, float* Y, long ldy,
                     const float* next_X) const {
  if (!weight_bf16.empty() && first % 2 == 0 &&
      gemm_xwt_bf16(X, rows, k, ldx, weight_bf16.data() + first * out(), out(), beta, Y, ldy))
    return;
  gemm_xwt(X, rows, k, ldx, weight.data() + first * weight.rows(), out(), weight.rows(), beta, Y, ldy, next_X);
}

void Linear::product(const uint16_t* X, long rows, long ldx, long first, long k, float beta, float* Y, long ldy,
                     const uint16_t* next_X) const {
  if (weight_bf16.empty() || first % 2 != 0 ||
      !gemm_bf16_xwt(X, rows, k, ldx, weight_bf16.data() + first * out(), out(), beta, Y, ldy, next_X))
    throw std::logic_error("Linear::product: a bf16 input needs the layer's bf16 weight and a CPU with AVX-512 BF16");
}

bool Linear::takes_bf16_input() const { return !weight_bf16.empty() && bf16_products_supported(); }

void Linear::use_bf16() { weight_bf16 = pack_bf16_vnni(weight.data(), out(), in(), weight.rows()); }

namespace {

#if defined(__AVX512F__)
/// Lane i of the result: the sum of the 16 lanes of v[i]. A transpose-and-add
/// tree (15 shuffle pairs and adds for 16 rows, where a horizontal sum per row
/// takes 4 dependent shuffle-adds): every row's lanes are added in the same
/// order, whichever of the 16 slots it is in.
__m512 lane_sums(const __m512* v) {
  __m512 a[8], b[4], c[2];
  for (int k = 0; k < 8; ++k)
    a[k] = _mm512_add_ps(_mm512_shuffle_f32x4(v[2 * k], v[2 * k + 1], _MM_SHUFFLE(1, 0, 1, 0)),
                         _mm512_shuffle_f32x4(v[2 * k], v[2 * k + 1], _MM_SHUFFLE(3, 2, 3, 2)));
  for (int k = 0; k < 4; ++k)
    b[k] = _mm512_add_ps(_mm512_shuffle_f32x4(a[2 * k], a[2 * k + 1], _MM_SHUFFLE(2, 0, 2, 0)),
                         _mm512_shuffle_f32x4(a[2 * k], a[2 * k + 1], _MM_SHUFFLE(3, 1, 3, 1)));
  for (int k = 0; k < 2; ++k)
    c[k] = _mm512_add_ps(_mm512_unpacklo_ps(b[2 * k], b[2 * k + 1]), _mm512_unpackhi_ps(b[2 * k], b[2 * k + 1]));
  const __m512d lo = _mm512_unpacklo_pd(_mm512_castps_pd(c[0]), _mm512_castps_pd(c[1]));
  const __m512d hi = _mm512_unpackhi_pd(_mm512_castps_pd(c[0]), _mm512_castps_pd(c[1]));
  const __m512 sums = _mm512_add_ps(_mm512_castpd_ps(lo), _mm512_castpd_ps(hi));
  // The tree leaves row i's sum in lane (i % 4) * 4 + i / 4: back to lane i.
  const __m512i order = _mm512_setr_epi32(0, 4, 8, 12, 1, 5, 9, 13, 2, 6, 10, 14, 3, 7, 11, 15);
  return _mm512_permutexvar_ps(order, sums);
}

/// LayerNorm (with the bias added first, where given) of 16 contiguous rows of
/// W floats, W a multiple of 16: the row means and variances 16 at a time.
template <int W>
void layer_norm_16_rows(const LayerNorm& norm, const float* bias, float* rows) {
  constexpr int P = W / 16;  // AVX-512 registers per row
  const float* g = norm.gamma.data();
  const float* b = norm.beta.data();
  __m512 s[16];
  for (int i = 0; i < 16; ++i) {
    float* row = rows + i * W;
    __m512 acc = _mm512_setzero_ps();
    for (int p = 0; p < P; ++p) {
      __m512 x = _mm512_loadu_ps(row + 16 * p);
      if (bias) {
        x = _mm512_add_ps(x, _mm512_loadu_ps(bias + 16 * p));
        _mm512_storeu_ps(row + 16 * p, x);
      }
      acc = _mm512_add_ps(acc, x);
    }
    s[i] = acc;
  }
  alignas(64) float mean[16], inv[16];
  _mm512_store_ps(mean, _mm512_div_ps(lane_sums(s), _mm512_set1_ps(float(W))));
  for (int i = 0; i < 16; ++i) {
    const float* row = rows + i * W;
    const __m512 m = _mm512_set1_ps(mean[i]);
    __m512 acc = _mm512_setzero_ps();
    for (int p = 0; p < P; ++p) {
      const __m512 t = _mm512_sub_ps(_mm512_loadu_ps(row + 16 * p), m);
      acc = _mm512_add_ps(acc, _mm512_mul_ps(t, t));
    }
    s[i] = acc;
  }
  const __m512 var = _mm512_div_ps(lane_sums(s), _mm512_set1_ps(float(W)));
  _mm512_store_ps(inv, _mm512_div_ps(_mm512_set1_ps(1.0f), _mm512_sqrt_ps(_mm512_add_ps(var, _mm512_set1_ps(norm.eps)))));
  for (int i = 0; i < 16; ++i) {
    float* row = rows + i * W;
    const __m512 m = _mm512_set1_ps(mean[i]), r = _mm512_set1_ps(inv[i]);
    for (int p = 0; p < P; ++p) {
      const __m512 t = _mm512_mul_ps(_mm512_sub_ps(_mm512_loadu_ps(row + 16 * p), m), r);
      _mm512_storeu_ps(row + 16 * p,
                       _mm512_add_ps(_mm512_mul_ps(t, _mm512_loadu_ps(g + 16 * p)), _mm512_loadu_ps(b + 16 * p)));
    }
  }
}

/// y[i] = h_i . w for 16 contiguous rows h_i of W floats (W a multiple of 16):
/// per row 16 lane sums in column order, then lane_sums' fixed tree.
template <int W>
void row_dots_16(const float* h, const float* w, float* y) {
  __m512 s[16];
  for (int i = 0; i < 16; ++i) {
    __m512 acc = _mm512_setzero_ps();
    for (int p = 0; p < W / 16; ++p) acc = _mm512_fmadd_ps(_mm512_loadu_ps(h + i * W + 16 * p), _mm512_loadu_ps(w + 16 * p), acc);
    s[i] = acc;
  }
  _mm512_storeu_ps(y, lane_sums(s));
}
#endif

/// Y (n x 1) = H w^T for a layer of one output, H n rows of `width` floats,
/// w the weight's row. At the networks' widths with AVX-512, 16 rows at a
/// time (the last group padded with zero rows, so that each row's sum is the
/// same wherever it lies); false elsewhere, for the general product. As a
/// product of one output column per 64-row block, libxsmm's kernel took 14 ms
/// of a 593 ms step at the paper's size (MomentumGNN's stretch head;
/// docs/performance.md, "One-output layers as dot products"). In float32 also
/// where the products run in bf16.
bool one_output_rows(const float* h, long n, long width, const float* w, float* y) {
  return with_fixed_width(width, [&](auto fixed) {
    constexpr int W = decltype(fixed)::value;
#if defined(__AVX512F__)
    if constexpr (W != Eigen::Dynamic) {
      const long full = n - n % 16;
      for (long i = 0; i < full; i += 16) row_dots_16<W>(h + i * W, w, y + i);
      if (full < n) {
        alignas(64) float padded[16 * W] = {};
        alignas(64) float sums[16];
        std::memcpy(padded, h + full * W, sizeof(float) * size_t((n - full) * W));
        row_dots_16<W>(padded, w, sums);
        std::memcpy(y + full, sums, sizeof(float) * size_t(n - full));
      }
      return true;
    }
#endif
    return false;
  });
}

// y = (x - mean) / sqrt(var + eps) * gamma + beta per row, var the biased
// variance (PyTorch's nn.LayerNorm); with a bias, x = row + bias, added in the
// same pass (the rows are 2-8 AVX-512 registers: a second pass over them cost
// as much as the add). With AVX-512 and a width of 16-128, 16 rows at a time
// (layer_norm_16_rows; the last group padded with zero rows, so that every row
// is computed the same way wherever it is): a row-by-row LayerNorm spent most
// of its 6.5 ns a row at latent 32 in its two horizontal sums.
void layer_norm_rows(const LayerNorm& norm, const VectorF* bias, float* rows, long n) {
  const long d = norm.gamma.size();
  with_fixed_width(d, [&](auto width) {
    constexpr int W = decltype(width)::value;
#if defined(__AVX512F__)
    if constexpr (W != Eigen::Dynamic) {
      const float* bias_data = bias ? bias->data() : nullptr;
      const long full = n - n % 16;
      for (long i = 0; i < full; i += 16) layer_norm_16_rows<W>(norm, bias_data, rows + i * W);
      if (full < n) {
        alignas(64) float padded[16 * W] = {};
        std::memcpy(padded, rows + full * W, sizeof(float) * size_t((n - full) * W));
        layer_norm_16_rows<W>(norm, bias_data, padded);
        std::memcpy(rows + full * W, padded, sizeof(float) * size_t((n - full) * W));
      }
      return;
    }
#endif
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

float* MlpWorkspace::local(size_t n) {
  std::vector<float>& buffer = hidden.local();
  if (buffer.size() < n) buffer.resize(n);
  return buffer.data();
}

uint16_t* MlpWorkspace::local_bf16(size_t n) {
  std::vector<uint16_t>& buffer = hidden_bf16.local();
  if (buffer.size() < n) buffer.resize(n);
  return buffer.data();
}

void Mlp::finish_block(long n, float* h, float* y_rows, MlpWorkspace* ws, StageTimes& stages) const {
  const long width = hidden.out(), m = out();
  if (m != 1 && output.takes_bf16_input()) {  // GELU's output rounded as it is written (bias_gelu_rows_to_bf16)
    uint16_t* hb = ws->local_bf16(size_t(kRowBlock) * size_t(width));
    bool fused;
    {
      StageTimes::Scope scope(stages, StageTimes::Pointwise);
      fused = bias_gelu_rows_to_bf16(hidden.bias, h, n, hb);
    }
    if (fused) {
      {
        StageTimes::Scope scope(stages, StageTimes::Matmul);
        output.product(hb, n, width, 0, width, 0.0f, y_rows, m);
      }
      finish_output(n, y_rows, stages);
      return;
    }
  }
  {
    StageTimes::Scope scope(stages, StageTimes::Pointwise);
    bias_gelu_rows(hidden.bias, h, n);
  }
  {
    StageTimes::Scope scope(stages, StageTimes::Matmul);
    if (m != 1 || !one_output_rows(h, n, width, output.weight.data(), y_rows))
      output.product(h, n, width, 0, width, 0.0f, y_rows, m);
  }
  finish_output(n, y_rows, stages);
}

void Mlp::finish_output(long n, float* y_rows, StageTimes& stages) const {
  StageTimes::Scope scope(stages, StageTimes::Pointwise);
  if (has_norm) {
    norm.apply_rows_after_bias(output.bias, y_rows, n);
  } else {
    add_bias_rows(output.bias, y_rows, n);
  }
}

void Mlp::apply_rows(const float* x, long n, float* y, MlpWorkspace* ws, StageTimes& stages) const {
  apply_block(
      n,
      [&](float* h) {
        StageTimes::Scope scope(stages, StageTimes::Matmul);
        hidden.product(x, n, in(), 0, in(), 0.0f, h, hidden.out());
      },
      y, ws, stages);
}

void Mlp::apply(const MatrixF& x, MatrixF* y, MlpWorkspace* ws, NeuralPhaseTimes* times) const {
  y->resize(x.rows(), out());
  StageTimes stages(times);
  for_each_row_block(x.rows(), [&](long begin, long end) {
    auto input_product = [&](float* h) {
      StageTimes::Scope scope(stages, StageTimes::Matmul);
      hidden.product(x.data() + begin * x.cols(), end - begin, x.cols(), 0, in(), 0.0f, h, hidden.out());
    };
    apply_block(end - begin, input_product, y->data() + begin * out(), ws, stages);
  });
}

}  // namespace impulse
