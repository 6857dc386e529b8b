#include "neural/matrix_product.hpp"

#include <atomic>
#include <cstring>
#include <future>

#if defined(__AVX512BF16__)
#include <immintrin.h>
#endif

#include <libxsmm.h>

extern "C" void sgemm_(const char* transa, const char* transb, const int* m, const int* n, const int* k,
                       const float* alpha, const float* a, const int* lda, const float* b, const int* ldb,
                       const float* beta, float* c, const int* ldc);

namespace impulse {
namespace {

std::atomic<ProductKernel> chosen_kernel{ProductKernel::Libxsmm};

/// libxsmm_init on its own thread, started by the first call (a function-local
/// static, so started once whichever thread asks first).
const std::shared_future<void>& libxsmm_setup() {
  static const std::shared_future<void> done = std::async(std::launch::async, [] { libxsmm_init(); }).share();
  return done;
}

void wait_for_libxsmm() { libxsmm_setup().wait(); }

// libxsmm's column-major C (m x n) = A (m x k) B (k x n) + beta C, a kernel JIT-
// compiled once per shape and kept in libxsmm's own thread-safe registry. Only
// beta 0 and 1 are generated; nullptr means "no kernel for this shape".
libxsmm_smmfunction libxsmm_kernel(int m, int n, int k, int lda, int ldb, int ldc, float beta) {
  static const bool initialized = (wait_for_libxsmm(), true);
  (void)initialized;
  if (beta != 0.0f && beta != 1.0f) return nullptr;
  const float alpha = 1.0f;
  return libxsmm_smmdispatch(m, n, k, &lda, &ldb, &ldc, &alpha, &beta, nullptr, nullptr);
}

/// float -> bfloat16, round to nearest even (the upper 16 bits of the float
/// after adding half an ulp of bf16 and the tie-breaking bit); NaN stays NaN.
uint16_t to_bf16(float f) {
  uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  if ((u & 0x7fffffffu) > 0x7f800000u) return uint16_t((u >> 16) | 0x40u);  // a quiet NaN
  u += 0x7fffu + ((u >> 16) & 1u);
  return uint16_t(u >> 16);
}

/// n floats to bf16, round to nearest even. With AVX-512 BF16, vcvtne2ps2bf16
/// 32 at a time and vcvtneps2bf16 on a masked tail, so that every element
/// goes through the same instruction: it treats float denormals as zero and
/// flushes bf16 denormals (|x| < 1.2e-38), where to_bf16 keeps them; the two
/// agree everywhere else. to_bf16 in a loop (vectorized by the compiler into
/// shifts, masks and permutes) took 16 % of the Armadillo's bf16 product time
/// at latent 128 (docs/performance.md).
void row_to_bf16(const float* x, long n, uint16_t* out) {
#if defined(__AVX512BF16__)
  long c = 0;
  for (; c + 32 <= n; c += 32) {
    const __m512bh b = _mm512_cvtne2ps_pbh(_mm512_loadu_ps(x + c + 16), _mm512_loadu_ps(x + c));
    _mm512_storeu_si512(out + c, reinterpret_cast<const __m512i&>(b));
  }
  for (; c < n; c += 16) {
    const __mmask16 lanes = n - c >= 16 ? __mmask16(0xffff) : __mmask16((1u << (n - c)) - 1u);
    const __m256bh b = _mm512_cvtneps_pbh(_mm512_maskz_loadu_ps(lanes, x + c));
    _mm256_mask_storeu_epi16(out + c, lanes, reinterpret_cast<const __m256i&>(b));
  }
#else
  for (long c = 0; c < n; ++c) out[c] = to_bf16(x[c]);
#endif
}

}  // namespace

void start_matrix_kernel_setup() { libxsmm_setup(); }

bool bf16_products_supported() {
  static const bool supported = (wait_for_libxsmm(), libxsmm_get_target_archid() >= LIBXSMM_X86_AVX512_CPX);
  return supported;
}

std::vector<uint16_t> pack_bf16_vnni(const float* W, long out, long in, long ldw) {
  const long pairs = (in + 1) / 2;
  std::vector<uint16_t> packed(size_t(pairs) * 2 * out, 0);
  for (long c = 0; c < in; ++c)
    for (long o = 0; o < out; ++o) packed[((c / 2) * out + o) * 2 + c % 2] = to_bf16(W[c * ldw + o]);
  return packed;
}

bool gemm_xwt_bf16(const float* X, long rows, long k, long ldx, const uint16_t* Wb, long out, float beta, float* Y,
                   long ldy) {
  if (rows == 0 || out == 0) return true;
  if (k % 2 != 0 || (beta != 0.0f && beta != 1.0f) || !bf16_products_supported()) return false;
  const int m = int(out), n = int(rows), kk = int(k), lda = m, ldb = kk, ldc = int(ldy);
  const float alpha = 1.0f;
  const int flags = LIBXSMM_GEMM_FLAG_VNNI_A;
  const libxsmm_bsmmfunction kernel = libxsmm_bsmmdispatch(m, n, kk, &lda, &ldb, &ldc, &alpha, &beta, &flags, nullptr);
  if (!kernel) return false;
  // This block's X in bf16, rows of k (libxsmm's column-major B, k x rows).
  thread_local std::vector<uint16_t> xb;
  if (xb.size() < size_t(n) * size_t(kk)) xb.resize(size_t(n) * size_t(kk));
  for (long r = 0; r < rows; ++r) row_to_bf16(X + r * ldx, k, xb.data() + r * k);
  kernel(reinterpret_cast<const libxsmm_bfloat16*>(Wb), reinterpret_cast<const libxsmm_bfloat16*>(xb.data()), Y);
  return true;
}

void use_product_kernel(ProductKernel kernel) { chosen_kernel.store(kernel); }
ProductKernel product_kernel() { return chosen_kernel.load(); }

void gemm_xwt(const float* X, long rows, long k, long ldx, const float* W, long out, long ldw, float beta, float* Y,
              long ldy) {
  if (rows == 0 || out == 0) return;
  const int m = int(out), n = int(rows), kk = int(k), lda = int(ldw), ldb = int(ldx), ldc = int(ldy);
  if (chosen_kernel.load(std::memory_order_relaxed) == ProductKernel::Libxsmm)
    if (libxsmm_smmfunction kernel = libxsmm_kernel(m, n, kk, lda, ldb, ldc, beta)) {
      kernel(W, X, Y);
      return;
    }
  const float one = 1.0f;
  sgemm_("N", "N", &m, &n, &kk, &one, W, &lda, X, &ldb, &beta, Y, &ldc);
}

}  // namespace impulse
