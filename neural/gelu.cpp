#include "neural/gelu.hpp"

#include <algorithm>
#include <cmath>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace impulse {
namespace {

/// kErfTable[d][k]: coefficient of t^d on interval k (neural/gelu.hpp).
alignas(64) constexpr float kErfTable[4][32] = {
#include "neural/erf_table.inc"
};
constexpr float kLastT = 31.99999f;  // the largest 8 |z| looked up: interval 31, t < 1
constexpr float kInvSqrt2 = 0.70710678118654752f;

#if defined(__AVX512F__)
/// The table in eight registers: entries 0-15 and 16-31 of each coefficient,
/// loaded once per call so that the loops keep them there.
struct ErfRegisters {
  __m512 low[4], high[4];
  ErfRegisters() {
    for (int d = 0; d < 4; ++d) {
      low[d] = _mm512_load_ps(kErfTable[d]);
      high[d] = _mm512_load_ps(kErfTable[d] + 16);
    }
  }
};

/// erf(sign * e / 8) on 16 floats from e = 8 |z| (>= 0) and the sign bits of z.
inline __m512 erf16(__m512 eight_abs_z, __m512 sign, const ErfRegisters& table) {
  const __m512 u = _mm512_min_ps(eight_abs_z, _mm512_set1_ps(kLastT));
  const __m512i k = _mm512_cvttps_epi32(u);
  const __m512 t = _mm512_sub_ps(u, _mm512_cvtepi32_ps(k));
  auto coefficient = [&](int d) { return _mm512_permutex2var_ps(table.low[d], k, table.high[d]); };
  __m512 p = coefficient(3);
  p = _mm512_fmadd_ps(p, t, coefficient(2));
  p = _mm512_fmadd_ps(p, t, coefficient(1));
  p = _mm512_fmadd_ps(p, t, coefficient(0));
  return _mm512_or_ps(_mm512_min_ps(p, _mm512_set1_ps(1.0f)), sign);
}

/// GELU on 16 floats: h + h erf(x / sqrt 2), h = x / 2. 8 |x| / sqrt 2 in one
/// product: 8 kInvSqrt2 is exact, so it rounds as (|x| kInvSqrt2) 8 does.
inline __m512 gelu16(__m512 x, const ErfRegisters& table) {
  const __m512 sign_bit = _mm512_set1_ps(-0.0f);
  const __m512 eight_abs_z = _mm512_mul_ps(_mm512_andnot_ps(sign_bit, x), _mm512_set1_ps(8.0f * kInvSqrt2));
  const __m512 h = _mm512_mul_ps(x, _mm512_set1_ps(0.5f));
  return _mm512_fmadd_ps(h, erf16(eight_abs_z, _mm512_and_ps(x, sign_bit), table), h);
}

/// The lanes of the 16 floats from c that lie below n.
inline __mmask16 lanes_below(long c, long n) {
  return n - c >= 16 ? __mmask16(0xffff) : __mmask16((1u << unsigned(n - c)) - 1u);
}
#endif

float gelu1(float x) {
  const float h = 0.5f * x;
  return h + h * erf_from_table(x * kInvSqrt2);
}

}  // namespace

float erf_from_table(float z) {
  const float eight_z = std::fabs(z) * 8.0f;
  const float u = eight_z < kLastT ? eight_z : kLastT;  // NaN too: GELU's x / 2 passes it on
  const int k = int(u);
  const float t = u - float(k);
  const float p = kErfTable[0][k] + t * (kErfTable[1][k] + t * (kErfTable[2][k] + t * kErfTable[3][k]));
  return std::copysign(std::min(p, 1.0f), z);
}

void gelu_inplace(float* p, long n) {
#if defined(__AVX512F__)
  const ErfRegisters table;
  long c = 0;
  for (; c + 16 <= n; c += 16) _mm512_storeu_ps(p + c, gelu16(_mm512_loadu_ps(p + c), table));
  if (c < n) {
    const __mmask16 lanes = lanes_below(c, n);
    _mm512_mask_storeu_ps(p + c, lanes, gelu16(_mm512_maskz_loadu_ps(lanes, p + c), table));
  }
#else
  for (long c = 0; c < n; ++c) p[c] = gelu1(p[c]);
#endif
}

void bias_gelu_rows(const Eigen::VectorXf& bias, float* rows, long n) {
  const long d = bias.size();
  const float* b = bias.data();
#if defined(__AVX512F__)
  const ErfRegisters table;
  if (d % 16 == 0) {  // the networks' widths: whole registers
    for (long i = 0; i < n; ++i)
      for (long c = 0; c < d; c += 16) {
        float* at = rows + i * d + c;
        _mm512_storeu_ps(at, gelu16(_mm512_add_ps(_mm512_loadu_ps(at), _mm512_loadu_ps(b + c)), table));
      }
    return;
  }
#endif
  for (long i = 0; i < n; ++i) {
    float* row = rows + i * d;
#if defined(__AVX512F__)
    for (long c = 0; c < d; c += 16) {
      const __mmask16 lanes = lanes_below(c, d);
      const __m512 x = _mm512_add_ps(_mm512_maskz_loadu_ps(lanes, row + c), _mm512_maskz_loadu_ps(lanes, b + c));
      _mm512_mask_storeu_ps(row + c, lanes, gelu16(x, table));
    }
#else
    for (long c = 0; c < d; ++c) row[c] = gelu1(row[c] + b[c]);
#endif
  }
}

bool bias_gelu_rows_to_bf16(const Eigen::VectorXf& bias, const float* rows, long n, uint16_t* out) {
  const long d = bias.size();
#if defined(__AVX512BF16__)
  if (d % 16 != 0) return false;
  const float* b = bias.data();
  const ErfRegisters table;
  for (long i = 0; i < n; ++i)
    for (long c = 0; c < d; c += 16) {
      const __m512 x = _mm512_add_ps(_mm512_loadu_ps(rows + i * d + c), _mm512_loadu_ps(b + c));
      const __m256bh g = _mm512_cvtneps_pbh(gelu16(x, table));
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + i * d + c), reinterpret_cast<const __m256i&>(g));
    }
  return true;
#else
  (void)d, (void)rows, (void)n, (void)out;
  return false;
#endif
}

}  // namespace impulse
