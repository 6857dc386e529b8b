#include "neural/matrix_product.hpp"

#include <atomic>
#include <cstring>
#include <future>

#include <libxsmm.h>

#include "neural/bf16.hpp"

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
libxsmm_smmfunction libxsmm_kernel(int m, int n, int k, int lda, int ldb, int ldc, float beta, bool prefetch_b) {
  static const bool initialized = (wait_for_libxsmm(), true);
  (void)initialized;
  if (beta != 0.0f && beta != 1.0f) return nullptr;
  const float alpha = 1.0f;
  const int prefetch = prefetch_b ? LIBXSMM_GEMM_PREFETCH_BL2_VIA_C : LIBXSMM_GEMM_PREFETCH_NONE;
  return libxsmm_smmdispatch(m, n, k, &lda, &ldb, &ldc, &alpha, &beta, nullptr, &prefetch);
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
  // This block's X in bf16, rows of k (libxsmm's column-major B, k x rows).
  thread_local std::vector<uint16_t> xb;
  if (xb.size() < size_t(rows) * size_t(k)) xb.resize(size_t(rows) * size_t(k));
  for (long r = 0; r < rows; ++r) floats_to_bf16(X + r * ldx, k, xb.data() + r * k);
  return gemm_bf16_xwt(xb.data(), rows, k, k, Wb, out, beta, Y, ldy, nullptr);
}

bool gemm_bf16_xwt(const uint16_t* Xb, long rows, long k, long ldx, const uint16_t* Wb, long out, float beta, float* Y,
                   long ldy, const uint16_t* next_X) {
  if (rows == 0 || out == 0) return true;
  if (k % 2 != 0 || (beta != 0.0f && beta != 1.0f) || !bf16_products_supported()) return false;
  const int m = int(out), n = int(rows), kk = int(k), lda = m, ldb = int(ldx), ldc = int(ldy);
  const float alpha = 1.0f;
  const int flags = LIBXSMM_GEMM_FLAG_VNNI_A;
  const int prefetch = next_X ? LIBXSMM_GEMM_PREFETCH_BL2_VIA_C : LIBXSMM_GEMM_PREFETCH_NONE;
  const libxsmm_bsmmfunction kernel = libxsmm_bsmmdispatch(m, n, kk, &lda, &ldb, &ldc, &alpha, &beta, &flags, &prefetch);
  if (!kernel) return false;
  const auto* a = reinterpret_cast<const libxsmm_bfloat16*>(Wb);
  if (next_X) {
    kernel(a, reinterpret_cast<const libxsmm_bfloat16*>(Xb), Y, a, reinterpret_cast<const libxsmm_bfloat16*>(next_X), Y);
  } else {
    kernel(a, reinterpret_cast<const libxsmm_bfloat16*>(Xb), Y);
  }
  return true;
}

void use_product_kernel(ProductKernel kernel) { chosen_kernel.store(kernel); }
ProductKernel product_kernel() { return chosen_kernel.load(); }

void gemm_xwt(const float* X, long rows, long k, long ldx, const float* W, long out, long ldw, float beta, float* Y,
              long ldy, const float* next_X) {
  if (rows == 0 || out == 0) return;
  const int m = int(out), n = int(rows), kk = int(k), lda = int(ldw), ldb = int(ldx), ldc = int(ldy);
  if (chosen_kernel.load(std::memory_order_relaxed) == ProductKernel::Libxsmm)
    if (libxsmm_smmfunction kernel = libxsmm_kernel(m, n, kk, lda, ldb, ldc, beta, next_X != nullptr)) {
      if (next_X) {
        kernel(W, X, Y, W, next_X, Y);
      } else {
        kernel(W, X, Y);
      }
      return;
    }
  const float one = 1.0f;
  sgemm_("N", "N", &m, &n, &kk, &one, W, &lda, X, &ldb, &beta, Y, &ldc);
}

}  // namespace impulse
