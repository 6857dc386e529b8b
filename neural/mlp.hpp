#pragma once
// Float32 multilayer perceptrons with the layout of PyTorch's nn.Linear
// (weight: out x in, y = x W^T + b), GELU (exact erf form, PyTorch's default)
// and LayerNorm (eps 1e-5). Activations are (rows x features) row-major, one row
// per node or edge; an MLP runs over fixed blocks of rows in parallel (below).
#include <algorithm>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "neural/gelu.hpp"
#include "neural/matrix_product.hpp"
#include "neural/stage_times.hpp"
#include "sim/stepper.hpp"

namespace impulse {

using MatrixF = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using VectorF = Eigen::VectorXf;
/// A layer's weight, out x in, stored column-major: the layout the product
/// kernels take without a transposition (neural/matrix_product.hpp).
using WeightMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor>;

struct Linear {
  WeightMatrix weight;  ///< out x in
  VectorF bias;    ///< out
  /// The weight in bf16 (pack_bf16_vnni, neural/matrix_product.hpp) when the
  /// network runs its products in bf16 (NeuralOptions::bf16); empty otherwise.
  std::vector<uint16_t> weight_bf16;
  int in() const { return int(weight.cols()); }
  int out() const { return int(weight.rows()); }
  /// y = x W^T + b.
  void apply(const MatrixF& x, MatrixF* y) const;
  /// Y (rows x out, leading dimension ldy) = beta Y + X W[:, first, first + k)^T,
  /// X rows x k with leading dimension ldx: in bf16 where this layer holds a bf16
  /// copy and the block allows it (even first and k), else in float32.
  void product(const float* X, long rows, long ldx, long first, long k, float beta, float* Y, long ldy,
               const float* next_X = nullptr) const;
  /// product() on an X already in bf16 (neural/bf16.hpp), for a layer that
  /// holds a bf16 copy, on a CPU that runs bf16 products (even first and k);
  /// throws std::logic_error elsewhere.
  void product(const uint16_t* X, long rows, long ldx, long first, long k, float beta, float* Y, long ldy,
               const uint16_t* next_X = nullptr) const;
  /// Fills weight_bf16 (on CPUs without AVX-512 BF16 the products stay float32).
  void use_bf16();
  /// Whether product() takes a bf16 X here (a bf16 copy, on a CPU that runs it).
  bool takes_bf16_input() const;
  double flops(long rows) const { return 2.0 * rows * in() * out(); }
};

struct LayerNorm {
  VectorF gamma, beta;
  float eps = 1e-5f;
  /// Normalizes n contiguous rows of gamma.size() floats in place, on the calling thread.
  void apply_rows(float* rows, long n) const;
  /// rows[i] += bias, then normalizes them: one pass, bitwise add_bias_rows and
  /// apply_rows one after the other.
  void apply_rows_after_bias(const VectorF& bias, float* rows, long n) const;
};

/// rows[i] += bias for n contiguous rows of bias.size() floats, on the calling thread.
void add_bias_rows(const VectorF& bias, float* rows, long n);

/// Rows per block of the row-blocked kernels below. Fixed, so that which rows
/// share a matrix product, and hence every rounding, does not depend on the
/// number of threads (results are bitwise identical for any thread count); 128
/// rows of latent 128 (64 KiB) stay in L2 between the stages of a block.
constexpr long kRowBlock = 128;

/// Calls block(begin, end) for the fixed row blocks [k kRowBlock, (k + 1) kRowBlock)
/// of rows [0, rows), in parallel (TBB), each block on one thread; the stages
/// of blocks k = 0, kTimedBlockEvery, ... are timed (neural/stage_times.hpp).
template <class Block>
void for_each_row_block(long rows, Block&& block) {
  const long blocks = (rows + kRowBlock - 1) / kRowBlock;
  tbb::parallel_for(tbb::blocked_range<long>(0, blocks, 1), [&](const tbb::blocked_range<long>& r) {
    const bool outer = t_stages_timed;
    for (long k = r.begin(); k < r.end(); ++k) {
      t_stages_timed = outer && k % kTimedBlockEvery == 0;
      block(k * kRowBlock, std::min(rows, (k + 1) * kRowBlock));
    }
    t_stages_timed = outer;
  });
}

/// Per-thread buffers of the row-blocked kernels. A caller keeps one across
/// steps, so that a step allocates nothing once each thread has its buffer.
struct MlpWorkspace {
  tbb::enumerable_thread_specific<std::vector<float>> hidden;
  tbb::enumerable_thread_specific<std::vector<uint16_t>> hidden_bf16;  // GELU's output, for bf16 products
  /// This thread's buffer, grown (never shrunk) to at least n floats.
  float* local(size_t n);
  /// This thread's bf16 buffer, grown (never shrunk) to at least n numbers.
  uint16_t* local_bf16(size_t n);
};

/// Linear -> GELU -> Linear [-> LayerNorm]: the 2-layer MLP of the paper (sec. 5.1).
///
/// Evaluated in parallel over blocks of kRowBlock rows, each block through the
/// whole MLP before the next (hidden product, bias and GELU, output product,
/// bias and LayerNorm), so that the hidden activations never leave the cache
/// and every stage, the matrix products included, runs on all cores.
struct Mlp {
  Linear hidden, output;
  bool has_norm = false;
  LayerNorm norm;
  int in() const { return hidden.in(); }
  int out() const { return output.out(); }
  /// y = MLP(x); with `times`, adds its products and its pointwise work there.
  void apply(const MatrixF& x, MatrixF* y, MlpWorkspace* ws, NeuralPhaseTimes* times = nullptr) const;
  double flops(long rows) const { return hidden.flops(rows) + output.flops(rows); }
  /// Both layers' products in bf16 from now on (Linear::use_bf16).
  void use_bf16() {
    hidden.use_bf16();
    output.use_bf16();
  }

  /// One block of apply() on the calling thread, for inputs that are not
  /// one matrix (the split first layer of the message MLP,
  /// neural/graph_network.hpp) or a kernel that decides itself when a block's
  /// inputs are ready: `pre_activation(h)` writes the block's n <= kRowBlock
  /// rows of x W_hidden^T, without the bias, into h (row-major, hidden width
  /// per row; timed with StageTimes::Scope); the rest of the MLP writes the n
  /// rows y_rows.
  template <class PreActivation>
  void apply_block(long n, PreActivation&& pre_activation, float* y_rows, MlpWorkspace* ws, StageTimes& stages) const {
    float* h = ws->local(size_t(kRowBlock) * size_t(hidden.out()));
    pre_activation(h);
    finish_block(n, h, y_rows, ws, stages);
  }

  /// y = MLP(x) for n <= kRowBlock contiguous rows x (in() floats each) into
  /// y (out() floats each), on the calling thread, the same computation as
  /// one block of apply() (for an MLP run inside another kernel's block).
  void apply_rows(const float* x, long n, float* y, MlpWorkspace* ws, StageTimes& stages) const;

 private:
  /// Bias + GELU on the hidden block h (n rows), the output product into the
  /// n rows y_rows, bias and LayerNorm there.
  void finish_block(long n, float* h, float* y_rows, MlpWorkspace* ws, StageTimes& stages) const;
  /// The output's bias and LayerNorm on the n rows y_rows.
  void finish_output(long n, float* y_rows, StageTimes& stages) const;
};

}  // namespace impulse
