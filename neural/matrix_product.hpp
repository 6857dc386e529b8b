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
#include <cstdint>
#include <vector>

namespace impulse {

/// Starts libxsmm's one-time set-up on another thread and returns at once: it
/// takes about 4 ms (libxsmm 1.17 zeroes its kernel registry, page by page),
/// which a program can hide behind reading its scene and weights; the first
/// product waits for it. Calling it again, or never, is fine.
void start_matrix_kernel_setup();

/// With next_X, libxsmm's kernel also asks for the next call's X (the same
/// shape) to be brought into L2 as it runs (its BL2_VIA_C prefetch): the
/// edge latents each layer's first product reads come from memory.
void gemm_xwt(const float* X, long rows, long k, long ldx, const float* W, long out, long ldw, float beta, float* Y,
              long ldy, const float* next_X = nullptr);

// Optional bfloat16 products (NeuralOptions::bf16, off by default): X is
// rounded to bf16 (round to nearest even) block by block, W is a bf16 copy made
// once, and libxsmm's AVX-512 BF16 kernel accumulates in float32 (vdpbf16ps:
// two bf16 products per float lane and instruction, so twice the float32 rate).
// libxsmm takes the weight in its VNNI-2 layout: input columns in pairs, the
// two entries of a pair adjacent, element (o, c) of W (out x in) at
// ((c / 2) * out + o) * 2 + c % 2; a column block that starts at an even
// column c starts at element c * out, as in the float32 layout with ldw = out.

/// Whether this CPU runs libxsmm's bf16 kernels natively (AVX-512 BF16).
bool bf16_products_supported();

/// W (out x in, column-major, ldw) in bf16, VNNI-2 layout (above); an odd `in`
/// gets a zero column.
std::vector<uint16_t> pack_bf16_vnni(const float* W, long out, long in, long ldw);

/// Y = beta Y + bf16(X) Wb^T with float32 accumulation, Wb the packed column
/// block of k columns (k even) of a weight with `out` rows. Returns false,
/// computing nothing, where libxsmm has no kernel for the shape (odd k, beta not
/// 0 or 1, a CPU without AVX-512 BF16); the caller then uses gemm_xwt.
bool gemm_xwt_bf16(const float* X, long rows, long k, long ldx, const uint16_t* Wb, long out, float beta, float* Y,
                   long ldy);

/// gemm_xwt_bf16 on an X already in bf16 (rows x k, leading dimension ldx);
/// with next_X, the kernel also asks for the next call's X (the same shape)
/// to be brought into L2 as it runs (libxsmm's BL2_VIA_C prefetch).
bool gemm_bf16_xwt(const uint16_t* Xb, long rows, long k, long ldx, const uint16_t* Wb, long out, float beta, float* Y,
                   long ldy, const uint16_t* next_X = nullptr);

/// Which kernel gemm_xwt uses (for the benchmarks and the tests).
enum class ProductKernel { Libxsmm, Blas };
/// The process-wide choice; the default is Libxsmm. Blas forces OpenBLAS for
/// every product (benchmarks/neural_steppers --blas compares the two).
void use_product_kernel(ProductKernel kernel);
ProductKernel product_kernel();

}  // namespace impulse
