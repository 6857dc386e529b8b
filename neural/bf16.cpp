#include "neural/bf16.hpp"

#include <cstring>

#if defined(__AVX512BF16__)
#include <immintrin.h>
#endif

namespace impulse {

uint16_t to_bf16(float f) {
  uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  if ((u & 0x7fffffffu) > 0x7f800000u) return uint16_t((u >> 16) | 0x40u);  // a quiet NaN
  u += 0x7fffu + ((u >> 16) & 1u);
  return uint16_t(u >> 16);
}

float from_bf16(uint16_t b) {
  const uint32_t u = uint32_t(b) << 16;
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
}

#if defined(__AVX512BF16__)
namespace {

/// Up to 16 bf16 numbers (lanes) from b, as floats.
__m512 load_bf16(const uint16_t* b, __mmask16 lanes) {
  return _mm512_castsi512_ps(_mm512_slli_epi32(_mm512_cvtepu16_epi32(_mm256_maskz_loadu_epi16(lanes, b)), 16));
}

void store_bf16(uint16_t* out, __m512 x, __mmask16 lanes) {
  const __m256bh b = _mm512_cvtneps_pbh(x);
  _mm256_mask_storeu_epi16(out, lanes, reinterpret_cast<const __m256i&>(b));
}

__mmask16 lanes_left(long n, long c) { return n - c >= 16 ? __mmask16(0xffff) : __mmask16((1u << (n - c)) - 1u); }

}  // namespace
#endif

void floats_to_bf16(const float* x, long n, uint16_t* out) {
#if defined(__AVX512BF16__)
  long c = 0;
  for (; c + 32 <= n; c += 32) {
    const __m512bh b = _mm512_cvtne2ps_pbh(_mm512_loadu_ps(x + c + 16), _mm512_loadu_ps(x + c));
    _mm512_storeu_si512(out + c, reinterpret_cast<const __m512i&>(b));
  }
  for (; c < n; c += 16) {
    const __mmask16 lanes = lanes_left(n, c);
    store_bf16(out + c, _mm512_maskz_loadu_ps(lanes, x + c), lanes);
  }
#else
  for (long c = 0; c < n; ++c) out[c] = to_bf16(x[c]);
#endif
}

void bf16_to_floats(const uint16_t* b, long n, float* out) {
#if defined(__AVX512BF16__)
  for (long c = 0; c < n; c += 16) {
    const __mmask16 lanes = lanes_left(n, c);
    _mm512_mask_storeu_ps(out + c, lanes, load_bf16(b + c, lanes));
  }
#else
  for (long c = 0; c < n; ++c) out[c] = from_bf16(b[c]);
#endif
}

void add_into_bf16(const float* m, long n, uint16_t* s) {
#if defined(__AVX512BF16__)
  for (long c = 0; c < n; c += 16) {
    const __mmask16 lanes = lanes_left(n, c);
    store_bf16(s + c, _mm512_add_ps(load_bf16(s + c, lanes), _mm512_maskz_loadu_ps(lanes, m + c)), lanes);
  }
#else
  for (long c = 0; c < n; ++c) s[c] = to_bf16(from_bf16(s[c]) + m[c]);
#endif
}

}  // namespace impulse
