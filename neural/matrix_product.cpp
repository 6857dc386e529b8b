#include "neural/matrix_product.hpp"

#include <atomic>

#include <libxsmm.h>

extern "C" void sgemm_(const char* transa, const char* transb, const int* m, const int* n, const int* k,
                       const float* alpha, const float* a, const int* lda, const float* b, const int* ldb,
                       const float* beta, float* c, const int* ldc);

namespace impulse {
namespace {

std::atomic<ProductKernel> chosen_kernel{ProductKernel::Libxsmm};

// libxsmm's column-major C (m x n) = A (m x k) B (k x n) + beta C, a kernel JIT-
// compiled once per shape and kept in libxsmm's own thread-safe registry. Only
// beta 0 and 1 are generated; nullptr means "no kernel for this shape".
libxsmm_smmfunction libxsmm_kernel(int m, int n, int k, int lda, int ldb, int ldc, float beta) {
  static const bool initialized = (libxsmm_init(), true);
  (void)initialized;
  if (beta != 0.0f && beta != 1.0f) return nullptr;
  const float alpha = 1.0f;
  return libxsmm_smmdispatch(m, n, k, &lda, &ldb, &ldc, &alpha, &beta, nullptr, nullptr);
}

}  // namespace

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
