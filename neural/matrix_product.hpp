#pragma once
// The networks' dense products, Y = beta Y + X W^T, on one thread per call (the
// row-blocked kernels of neural/mlp.hpp call it from every TBB thread).
//
// Small products (a block of 128 rows times a latent-32 to -128 weight) go to
// libxsmm's JIT-generated kernels [Heinecke et al. 2016], the rest to the system
// BLAS's sgemm (OpenBLAS). On this CPU, one core, a 128-row block times a
// 32 x 32 weight ran 182 GFLOP/s in libxsmm against 51 in OpenBLAS, 128 x 128
// 171 against 80 (docs/performance.md, "libxsmm products, serial CHOLMOD
// teams, edges in vertex order").
//
// Layouts: X (rows x k) and Y (rows x out) are row-major with leading dimensions
// ldx and ldy; W (out x k) is column-major with leading dimension ldw >= out
// (Linear::weight, neural/mlp.hpp), so a block of W's columns is W.data() + c * ldw.
// In BLAS terms this is the column-major Y^T = W X^T with no transposition.
namespace impulse {

void gemm_xwt(const float* X, long rows, long k, long ldx, const float* W, long out, long ldw, float beta, float* Y,
              long ldy);

/// Which kernel gemm_xwt uses (for the benchmarks and the tests).
enum class ProductKernel { Libxsmm, Blas };
/// The process-wide choice; the default is Libxsmm. Blas forces OpenBLAS for
/// every product (benchmarks/neural_steppers --blas compares the two).
void use_product_kernel(ProductKernel kernel);
ProductKernel product_kernel();

}  // namespace impulse
