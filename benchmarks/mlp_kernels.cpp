// Benchmark: one network MLP (Linear -> GELU -> Linear -> LayerNorm, the
// paper's 2-layer MLP, sec. 5.1) on a whole edge set, through impulse's
// row-blocked kernels (neural/mlp.hpp: libxsmm or OpenBLAS products, bias and
// GELU and LayerNorm on each 128-row block while it is in cache, TBB) against
// oneDNN 2.6 (Debian's libdnnl, OpenMP): two matmul primitives, the first with
// bias and a GELU (erf) post-op fused, the second with bias, then the
// layer-normalization primitive in place. Same inputs, same two cores; the
// outputs are compared (max abs difference printed).
//
// Shapes: rows = 2E (directed edges; --rows), input 3H (an edge MLP's
// [edge, receiver, sender] latents), hidden and output H, for H = 32, 64, 128.
// Prints the median ms of --repeats runs and GFLOP/s of the two products.
//
// Usage: mlp_kernels [--rows N] [--repeats K]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <vector>

#include <CLI/CLI.hpp>
#include <oneapi/dnnl/dnnl.hpp>

#include "neural/mlp.hpp"
#include "sim/library_threads.hpp"

using namespace impulse;
using Clock = std::chrono::steady_clock;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

template <class F>
double median_ms(int repeats, F&& f) {
  f();  // warm-up: JIT kernels, primitive creation, first-touch pages
  std::vector<double> ms;
  for (int k = 0; k < repeats; ++k) {
    const auto t = Clock::now();
    f();
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t).count());
  }
  return median(ms);
}

Linear random_linear(int out, int in, std::mt19937& rng) {
  std::normal_distribution<float> n(0.0f, 1.0f / std::sqrt(float(in)));
  Linear l;
  l.weight = WeightMatrix::NullaryExpr(out, in, [&] { return n(rng); });
  l.bias = VectorF::NullaryExpr(out, [&] { return 0.1f * n(rng); });
  return l;
}

Mlp random_mlp(int in, int h, std::mt19937& rng) {
  Mlp m;
  m.hidden = random_linear(h, in, rng);
  m.output = random_linear(h, h, rng);
  m.has_norm = true;
  std::normal_distribution<float> n(1.0f, 0.1f);
  m.norm.gamma = VectorF::NullaryExpr(h, [&] { return n(rng); });
  m.norm.beta = VectorF::NullaryExpr(h, [&] { return n(rng) - 1.0f; });
  return m;
}

/// The same MLP as oneDNN primitives over all rows at once.
class OnednnMlp {
 public:
  OnednnMlp(const Mlp& m, long rows) : engine_(dnnl::engine::kind::cpu, 0), stream_(engine_) {
    using tag = dnnl::memory::format_tag;
    using dt = dnnl::memory::data_type;
    const long in = m.in(), h = m.hidden.out(), out = m.out();
    // oneDNN's matmul is dst = src * weights with weights (in x out); impulse's
    // column-major W (out x in) is exactly that matrix in row-major "ab" order.
    auto md = [](long r, long c, tag t = tag::ab) { return dnnl::memory::desc({r, c}, dt::f32, t); };
    x_ = dnnl::memory(md(rows, in), engine_);
    w1_ = dnnl::memory(md(in, h), engine_, const_cast<float*>(m.hidden.weight.data()));
    b1_ = dnnl::memory(md(1, h), engine_, const_cast<float*>(m.hidden.bias.data()));
    hidden_ = dnnl::memory(md(rows, h), engine_);
    w2_ = dnnl::memory(md(h, out), engine_, const_cast<float*>(m.output.weight.data()));
    b2_ = dnnl::memory(md(1, out), engine_, const_cast<float*>(m.output.bias.data()));
    y_ = dnnl::memory(md(rows, out), engine_);
    dnnl::post_ops gelu;
    gelu.append_eltwise(1.0f, dnnl::algorithm::eltwise_gelu_erf, 0.0f, 0.0f);
    dnnl::primitive_attr attr;
    attr.set_post_ops(gelu);
    first_ = dnnl::matmul(dnnl::matmul::primitive_desc(
        dnnl::matmul::desc(x_.get_desc(), w1_.get_desc(), b1_.get_desc(), hidden_.get_desc()), attr, engine_));
    second_ = dnnl::matmul(dnnl::matmul::primitive_desc(
        dnnl::matmul::desc(hidden_.get_desc(), w2_.get_desc(), b2_.get_desc(), y_.get_desc()), engine_));
    // Layer normalization over the last axis with separate scale and shift.
    scale_ = dnnl::memory({{out}, dt::f32, tag::a}, engine_, const_cast<float*>(m.norm.gamma.data()));
    shift_ = dnnl::memory({{out}, dt::f32, tag::a}, engine_, const_cast<float*>(m.norm.beta.data()));
    const auto flags = dnnl::normalization_flags::use_scale | dnnl::normalization_flags::use_shift;
    norm_pd_ = dnnl::layer_normalization_forward::primitive_desc(
        dnnl::layer_normalization_forward::desc(dnnl::prop_kind::forward_inference, y_.get_desc(), m.norm.eps, flags),
        engine_);
    norm_ = dnnl::layer_normalization_forward(norm_pd_);
  }

  float* input() { return static_cast<float*>(x_.get_data_handle()); }
  const float* output() const { return static_cast<const float*>(y_.get_data_handle()); }

  /// The products only (no GELU post-op in the timing sense: it is fused).
  void products() {
    first_.execute(stream_, {{DNNL_ARG_SRC, x_}, {DNNL_ARG_WEIGHTS, w1_}, {DNNL_ARG_BIAS, b1_}, {DNNL_ARG_DST, hidden_}});
    second_.execute(stream_, {{DNNL_ARG_SRC, hidden_}, {DNNL_ARG_WEIGHTS, w2_}, {DNNL_ARG_BIAS, b2_}, {DNNL_ARG_DST, y_}});
  }
  void run() {
    products();
    norm_.execute(stream_, {{DNNL_ARG_SRC, y_}, {DNNL_ARG_DST, y_}, {DNNL_ARG_SCALE, scale_}, {DNNL_ARG_SHIFT, shift_}});
    stream_.wait();
  }

 private:
  dnnl::engine engine_;
  dnnl::stream stream_;
  dnnl::memory x_, w1_, b1_, hidden_, w2_, b2_, y_, scale_, shift_;
  dnnl::matmul first_, second_;
  dnnl::layer_normalization_forward::primitive_desc norm_pd_;
  dnnl::layer_normalization_forward norm_;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"impulse's MLP kernels against oneDNN on the networks' shapes"};
  long rows = 2 * 60000;  // about the Armadillo's directed edges at latent 32 (benchmarks/neural_steppers)
  int repeats = 9;
  app.add_option("--rows", rows, "rows (directed edges)")->check(CLI::PositiveNumber);
  app.add_option("--repeats", repeats, "timed runs per kernel (median)")->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  use_single_threaded_blas();  // as every impulse stepper does (sim/library_threads.hpp)

  std::printf("MLP 3H -> H -> H + LayerNorm on %ld rows; median ms of %d runs (GFLOP/s of the two products)\n", rows,
              repeats);
  std::printf("%5s %22s %22s %22s %12s\n", "H", "impulse, libxsmm", "impulse, OpenBLAS", "oneDNN 2.6", "max |diff|");
  std::mt19937 rng(7);
  for (int H : {32, 64, 128}) {
    const Mlp mlp = random_mlp(3 * H, H, rng);
    const MatrixF x = MatrixF::NullaryExpr(rows, 3 * H, [&] { return std::normal_distribution<float>()(rng); });
    MatrixF y;
    MlpWorkspace ws;
    OnednnMlp dnn(mlp, rows);
    std::copy(x.data(), x.data() + x.size(), dnn.input());
    double ms[3];
    for (int k = 0; k < 2; ++k) {
      use_product_kernel(k == 0 ? ProductKernel::Libxsmm : ProductKernel::Blas);
      ms[k] = median_ms(repeats, [&] { mlp.apply(x, &y, &ws); });
    }
    use_product_kernel(ProductKernel::Libxsmm);
    ms[2] = median_ms(repeats, [&] { dnn.run(); });
    mlp.apply(x, &y, &ws);
    float diff = 0;
    for (long i = 0; i < y.size(); ++i) diff = std::max(diff, std::abs(y.data()[i] - dnn.output()[i]));
    const double gflop = mlp.flops(rows) * 1e-9;
    std::printf("%5d", H);
    for (double t : ms) std::printf(" %11.2f (%6.1f GF)", t, gflop / (t * 1e-3));
    std::printf(" %12.2e\n", diff);
  }
  return 0;
}
