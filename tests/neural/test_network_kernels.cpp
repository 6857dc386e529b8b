// The row-blocked network kernels (neural/mlp.hpp, neural/graph_network.cpp):
// both product kernels (libxsmm, OpenBLAS) compute the same products; the
// blocks compute the plain, unblocked MLP within float rounding; the steppers give
// bitwise the same step for any number of threads (also with the optional bf16
// products, which equal the product of bf16-rounded inputs); and once each thread has its
// buffers, the network allocates nothing (this binary counts operator new).
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <cstring>
#include <random>

#include <tbb/global_control.h>
#include <tbb/task_arena.h>
#include <unsupported/Eigen/SpecialFunctions>

#include "neural/bf16.hpp"
#include "neural/graph_network.hpp"
#include "neural/mesh_graph_net_stepper.hpp"
#include "neural/momentum_gnn_stepper.hpp"
#include "scenes/scene_builder.hpp"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace impulse::testing {
namespace {

MatrixF random_matrix(long rows, long cols, unsigned seed, float scale = 1.0f) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> n(0.0f, scale);
  MatrixF m(rows, cols);
  for (long i = 0; i < m.size(); ++i) m.data()[i] = n(rng);
  return m;
}

/// The MLP written out on whole matrices, as PyTorch's nn.Sequential evaluates it.
MatrixF plain_mlp(const Mlp& mlp, const MatrixF& x) {
  MatrixF h = (x * mlp.hidden.weight.transpose()).rowwise() + mlp.hidden.bias.transpose();
  h = (0.5f * h.array() * (1.0f + (h.array() * float(M_SQRT1_2)).erf())).matrix();
  MatrixF y = (h * mlp.output.weight.transpose()).rowwise() + mlp.output.bias.transpose();
  if (!mlp.has_norm) return y;
  for (long i = 0; i < y.rows(); ++i) {
    auto r = y.row(i).array();
    const float mean = r.mean(), var = (r - mean).square().mean();
    y.row(i) = ((r - mean) / std::sqrt(var + mlp.norm.eps) * mlp.norm.gamma.transpose().array() +
                mlp.norm.beta.transpose().array()).matrix();
  }
  return y;
}

Mlp random_mlp(int in, int width, int out, bool norm, unsigned seed) {
  Mlp m;
  m.hidden.weight = random_matrix(width, in, seed, 0.3f);
  m.hidden.bias = random_matrix(width, 1, seed + 1, 0.3f);
  m.output.weight = random_matrix(out, width, seed + 2, 0.3f);
  m.output.bias = random_matrix(out, 1, seed + 3, 0.3f);
  m.has_norm = norm;
  if (norm) {
    m.norm.gamma = random_matrix(out, 1, seed + 4, 1.0f);
    m.norm.beta = random_matrix(out, 1, seed + 5, 1.0f);
  }
  return m;
}

/// Restores the process-wide product kernel when a test ends.
struct KernelChoice {
  ProductKernel saved = product_kernel();
  explicit KernelChoice(ProductKernel k) { use_product_kernel(k); }
  ~KernelChoice() { use_product_kernel(saved); }
};

TEST(NetworkKernels, BothProductKernelsComputeYPlusXWTransposed) {
  // A column block (columns 5 .. 5 + k) of a wider weight, full and partial row
  // blocks, and beta 0 and 1, as the message MLP's split first layer uses them.
  for (ProductKernel kernel : {ProductKernel::Libxsmm, ProductKernel::Blas})
    for (long rows : {kRowBlock, 45L})
      for (long k : {7L, 32L})
        for (long out : {32L, 128L})
          for (float beta : {0.0f, 1.0f}) {
            const KernelChoice choice(kernel);
            const MatrixF x = random_matrix(rows, k, 1);
            const WeightMatrix wide = random_matrix(out, k + 9, 2);
            MatrixF y = random_matrix(rows, out, 3);
            const MatrixF expected = beta * y + x * wide.middleCols(5, k).transpose();
            gemm_xwt(x.data(), rows, k, k, wide.data() + 5 * wide.rows(), out, wide.rows(), beta, y.data(), out);
            ASSERT_GT(expected.cwiseAbs().maxCoeff(), 0.5f);
            EXPECT_LE((y - expected).cwiseAbs().maxCoeff(), 1e-5f * expected.cwiseAbs().maxCoeff())
                << (kernel == ProductKernel::Libxsmm ? "libxsmm" : "OpenBLAS") << ": " << rows << " x " << k
                << " times " << k << " x " << out << ", beta " << beta;
          }
}

TEST(NetworkKernels, BlockedMlpEqualsThePlainMlp) {
  // 300 rows: two full blocks of kRowBlock and a partial one.
  for (bool norm : {false, true})
    for (int width : {16, 20, 32, 128}) {  // 20: the run-time-width path
      const Mlp mlp = random_mlp(7, width, width, norm, 11);
      const MatrixF x = random_matrix(300, 7, 3);
      MatrixF y;
      MlpWorkspace ws;
      mlp.apply(x, &y, &ws);
      const MatrixF expected = plain_mlp(mlp, x);
      ASSERT_EQ(y.rows(), 300);
      ASSERT_GT(expected.cwiseAbs().maxCoeff(), 0.1f) << "outputs must not vanish";
      EXPECT_LE((y - expected).cwiseAbs().maxCoeff(), 2e-5f * expected.cwiseAbs().maxCoeff())
          << "width " << width << (norm ? " with" : " without") << " LayerNorm";
    }
}

TEST(NetworkKernels, OneOutputMlpsEqualThePlainMlpAndRowsDoNotDependOnTheirPlace) {
  // The decoders' one-output layer as dot products (neural/mlp.cpp,
  // one_output_rows): 300 rows (a partial last group of 16), and rows 5 ..
  // 299 on their own bitwise as among all 300; 20: the general product.
  for (int width : {16, 20, 32, 128}) {
    const Mlp mlp = random_mlp(7, width, 1, false, 13);
    const MatrixF x = random_matrix(300, 7, 4);
    MatrixF y, tail;
    MlpWorkspace ws;
    mlp.apply(x, &y, &ws);
    const MatrixF expected = plain_mlp(mlp, x);
    ASSERT_EQ(y.cols(), 1);
    ASSERT_GT(expected.cwiseAbs().maxCoeff(), 0.1f) << "outputs must not vanish";
    EXPECT_LE((y - expected).cwiseAbs().maxCoeff(), 2e-5f * expected.cwiseAbs().maxCoeff()) << "width " << width;
    mlp.apply(MatrixF(x.bottomRows(295)), &tail, &ws);
    if (width != 20) EXPECT_EQ(tail, MatrixF(y.bottomRows(295))) << "width " << width;
  }
}

TEST(NetworkKernels, GeluIsWithin4e7OfTheExactOne) {
  // Against GELU in double precision on 2M + 1 points of [-8, 8], the vector
  // path (gelu_inplace) and the scalar table (erf_from_table) alike; the
  // table's erf is odd, 0 at 0 and 1 from 4 on (neural/gelu.hpp).
  const long n = 2000001;
  std::vector<float> x(static_cast<size_t>(n));
  for (long i = 0; i < n; ++i) x[size_t(i)] = float(-8.0 + 16.0 * double(i) / double(n - 1));
  std::vector<float> y = x;
  gelu_inplace(y.data(), n);
  double worst = 0, worst_scalar = 0, largest = 0;
  for (long i = 0; i < n; ++i) {
    const double xi = x[size_t(i)], exact = 0.5 * xi * (1.0 + std::erf(xi * M_SQRT1_2));
    const double scalar = 0.5 * xi + 0.5 * xi * double(erf_from_table(x[size_t(i)] * float(M_SQRT1_2)));
    worst = std::max(worst, std::abs(double(y[size_t(i)]) - exact));
    worst_scalar = std::max(worst_scalar, std::abs(scalar - exact));
    largest = std::max(largest, std::abs(double(y[size_t(i)])));
  }
  EXPECT_GT(largest, 7.9) << "GELU(8) is 8";
#if defined(__AVX512F__)
  EXPECT_LT(worst, 4e-7);
#else
  EXPECT_LT(worst, 5e-7) << "a build without AVX-512 (IMPULSE_NATIVE=OFF) rounds h erf and h + . apart";
#endif
  EXPECT_LT(worst_scalar, 4e-7);
  EXPECT_EQ(erf_from_table(0.0f), 0.0f);
  EXPECT_EQ(erf_from_table(4.0f), 1.0f);
  EXPECT_EQ(erf_from_table(-30.0f), -1.0f);
  for (float z : {0.01f, 0.3f, 1.7f, 3.2f}) EXPECT_EQ(erf_from_table(-z), -erf_from_table(z)) << z;
}

TEST(NetworkKernels, FusedBiasPassesAreBitwiseTheTwoPassesAndRowsDoNotDependOnTheirPlace) {
  // GELU(x + b) and LayerNorm(x + b) in one pass over each row, against the
  // bias add and then the pointwise pass; 20: the run-time-width path.
  for (int width : {16, 20, 32, 64, 128}) {
    const long rows = 37;
    const MatrixF x = random_matrix(rows, width, 7, 2.0f);
    const VectorF bias = random_matrix(width, 1, 8, 0.5f);
    LayerNorm norm;
    norm.gamma = random_matrix(width, 1, 9, 1.0f);
    norm.beta = random_matrix(width, 1, 10, 1.0f);
    MatrixF fused = x, two_passes = x;
    bias_gelu_rows(bias, fused.data(), rows);
    add_bias_rows(bias, two_passes.data(), rows);
    gelu_inplace(two_passes.data(), rows * width);
    ASSERT_GT(fused.cwiseAbs().maxCoeff(), 0.5f) << "outputs must not vanish";
    EXPECT_EQ(0, std::memcmp(fused.data(), two_passes.data(), sizeof(float) * size_t(fused.size())))
        << "bias + GELU, width " << width;
    // With AVX-512 BF16, GELU's output rounded to bf16 as it is written is
    // bitwise the GELU pass and then the rounding pass of a bf16 product.
    std::vector<uint16_t> in_one(size_t(x.size())), rounded(size_t(x.size()));
    if (bias_gelu_rows_to_bf16(bias, x.data(), rows, in_one.data())) {
      floats_to_bf16(two_passes.data(), two_passes.size(), rounded.data());
      EXPECT_EQ(in_one, rounded) << "bias + GELU to bf16, width " << width;
    } else {
#if defined(__AVX512BF16__)
      EXPECT_NE(width % 16, 0) << "width " << width;
#endif
    }
    fused = x, two_passes = x;
    norm.apply_rows_after_bias(bias, fused.data(), rows);
    add_bias_rows(bias, two_passes.data(), rows);
    norm.apply_rows(two_passes.data(), rows);
    ASSERT_GT(fused.cwiseAbs().maxCoeff(), 0.5f) << "outputs must not vanish";
    EXPECT_EQ(0, std::memcmp(fused.data(), two_passes.data(), sizeof(float) * size_t(fused.size())))
        << "bias + LayerNorm, width " << width;
    // At the networks' widths a row's LayerNorm does not depend on where it
    // sits among the rows (groups of 16 rows and a padded remainder with
    // AVX-512): rows 5 .. 36 normalized on their own equal the same rows
    // normalized among all 37. (At a run-time width Eigen's sums start their
    // packets at the row's alignment, so there they may differ.)
    if (width == 20) continue;
    MatrixF tail = x.bottomRows(rows - 5), all = x;
    norm.apply_rows(tail.data(), tail.rows());
    norm.apply_rows(all.data(), rows);
    const MatrixF all_tail = all.bottomRows(rows - 5);
    EXPECT_EQ(0, std::memcmp(tail.data(), all_tail.data(), sizeof(float) * size_t(tail.size())))
        << "LayerNorm of the same rows at other positions, width " << width;
  }
}

/// A box of about 1,300 vertices: more node and edge rows than one block holds.
BuiltScene fine_twisted_box() {
  nlohmann::json scene = {
      {"time", {{"dt", 0.01}, {"steps", 2}}},
      {"bodies",
       {{{"type", "solid"},
         {"mesh", {{"primitive", "box"}, {"size", {0.3, 0.3, 0.3}}, {"resolution", 0.03}}},
         {"initial_velocity", {{"linear", {0.3, 0.1, -0.2}}, {"angular", {0.5, 1.5, -1.0}}}},
         {"initial_deformation", {{"type", "twist"}, {"rate", 1.0}}}}}}};
  return build_scene(parse_scene(scene, "t.json"));
}

/// A bent sheet of about 1,300 vertices (hinges: the shell network's bending decoder).
BuiltScene bent_sheet() {
  nlohmann::json scene = {
      {"time", {{"dt", 0.01}, {"steps", 2}}},
      {"bodies",
       {{{"type", "shell"},
         {"mesh", {{"primitive", "sheet"}, {"size", {0.6, 0.6}}, {"resolution", 0.017}}},
         {"initial_velocity", {{"linear", {0.0, 0.1, 0.0}}, {"angular", {0.5, 1.5, -1.0}}}}}}}};
  return build_scene(parse_scene(scene, "t.json"));
}

template <class StepperType>
Positions two_steps_on(int threads, const BuiltScene& scene, NetworkKind kind, NetworkBody body = NetworkBody::Solid,
                       bool bf16 = false) {
  auto w = std::make_shared<const NetworkWeights>(random_weights(kind, body, 32, 3, 5, 0.3));
  NeuralOptions options;
  options.allow_out_of_range = true;
  options.bf16 = bf16;
  StepperType stepper(w, options);
  State s = scene.initial, next;
  // More threads than this machine's cores, too: the global limit allows them.
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  tbb::task_arena arena(threads);
  arena.execute([&] {
    for (int n = 0; n < 2; ++n) {
      stepper.step(scene.model, s, &next);
      std::swap(s, next);
    }
  });
  return s.x;
}

TEST(NetworkKernels, StepsAreBitwiseEqualForAnyThreadCount) {
  const BuiltScene scene = fine_twisted_box();
  ASSERT_GT(scene.model.vertex_count(), 2 * kRowBlock);
  const Positions one = two_steps_on<MomentumGnnStepper>(1, scene, NetworkKind::MomentumGnn);
  ASSERT_GT((one - scene.initial.x).cwiseAbs().maxCoeff(), 1e-4) << "the bodies must move";
  for (int threads : {2, 3, 8})
    EXPECT_EQ(two_steps_on<MomentumGnnStepper>(threads, scene, NetworkKind::MomentumGnn), one)
        << "momentum-gnn with " << threads << " threads";
  const Positions mgn_one = two_steps_on<MeshGraphNetStepper>(1, scene, NetworkKind::MeshGraphNet);
  for (int threads : {2, 8})
    EXPECT_EQ(two_steps_on<MeshGraphNetStepper>(threads, scene, NetworkKind::MeshGraphNet), mgn_one)
        << "mgn with " << threads << " threads";
  const BuiltScene sheet = bent_sheet();
  ASSERT_GT(sheet.model.vertex_count(), 2 * kRowBlock);
  const Positions shell_one = two_steps_on<MomentumGnnStepper>(1, sheet, NetworkKind::MomentumGnn, NetworkBody::Shell);
  ASSERT_GT((shell_one - sheet.initial.x).cwiseAbs().maxCoeff(), 1e-4) << "the sheet must move";
  for (int threads : {2, 8})
    EXPECT_EQ(two_steps_on<MomentumGnnStepper>(threads, sheet, NetworkKind::MomentumGnn, NetworkBody::Shell), shell_one)
        << "momentum-gnn on a shell with " << threads << " threads";
}

/// bfloat16 of a float, round to nearest even, as a float.
float bf16_rounded(float f) {
  uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  u = (u + 0x7fffu + ((u >> 16) & 1u)) & 0xffff0000u;
  std::memcpy(&f, &u, sizeof u);
  return f;
}

// The bf16 products (NeuralOptions::bf16) equal the float32 product of the
// bf16-rounded inputs to float32 accumulation rounding, on the shapes the
// network uses (a column block at an even column, full and partial row blocks,
// beta 0 and 1), and refuse what they do not generate (odd k) so that the
// float32 path takes it.
TEST(NetworkKernels, Bf16ProductsComputeTheProductOfRoundedInputs) {
  if (!bf16_products_supported()) GTEST_SKIP() << "this CPU has no AVX-512 BF16";
  for (long rows : {kRowBlock, 45L})
    for (long k : {2L, 18L, 32L, 64L})  // 2 and 18: rows that end in a partial 16- or 32-float conversion
      for (long out : {32L, 128L})
        for (float beta : {0.0f, 1.0f}) {
          const MatrixF x = random_matrix(rows, k, 1);
          const WeightMatrix wide = random_matrix(out, k + 10, 2);
          const std::vector<uint16_t> packed = pack_bf16_vnni(wide.data(), out, k + 10, wide.rows());
          MatrixF y = random_matrix(rows, out, 3);
          const MatrixF xr = x.unaryExpr(&bf16_rounded);
          const WeightMatrix wr = wide.middleCols(6, k).unaryExpr(&bf16_rounded);
          const MatrixF expected = beta * y + xr * wr.transpose();
          const MatrixF exact = beta * y + x * wide.middleCols(6, k).transpose();
          ASSERT_TRUE(gemm_xwt_bf16(x.data(), rows, k, k, packed.data() + 6 * out, out, beta, y.data(), out));
          const float scale = expected.cwiseAbs().maxCoeff();
          ASSERT_GT(scale, 0.5f);
          EXPECT_LE((y - expected).cwiseAbs().maxCoeff(), 1e-5f * scale) << rows << " x " << k << " x " << out;
          EXPECT_GT((y - exact).cwiseAbs().maxCoeff(), 0.0f) << "bf16 rounding shows";
          EXPECT_LE((y - exact).cwiseAbs().maxCoeff(), 2e-2f * scale) << "and stays at bf16's precision";
        }
  const MatrixF x = random_matrix(8, 7, 1);
  const WeightMatrix w = random_matrix(32, 7, 2);
  const std::vector<uint16_t> packed = pack_bf16_vnni(w.data(), 32, 7, 32);
  MatrixF y(8, 32);
  EXPECT_FALSE(gemm_xwt_bf16(x.data(), 8, 7, 7, packed.data(), 32, 0.0f, y.data(), 32)) << "odd k: float32's job";
}

// With bf16 products a network step stays bitwise equal for any thread count
// and differs from the float32 step by bf16's rounding only.
TEST(NetworkKernels, Bf16StepsAreDeterministicAndCloseToFloat32) {
  if (!bf16_products_supported()) GTEST_SKIP() << "this CPU has no AVX-512 BF16";
  const BuiltScene scene = fine_twisted_box();
  const Positions f32 = two_steps_on<MomentumGnnStepper>(1, scene, NetworkKind::MomentumGnn);
  const Positions one = two_steps_on<MomentumGnnStepper>(1, scene, NetworkKind::MomentumGnn, NetworkBody::Solid, true);
  for (int threads : {2, 8})
    EXPECT_EQ(two_steps_on<MomentumGnnStepper>(threads, scene, NetworkKind::MomentumGnn, NetworkBody::Solid, true), one)
        << "bf16 momentum-gnn with " << threads << " threads";
  const double motion = (f32 - scene.initial.x).cwiseAbs().maxCoeff();
  ASSERT_GT(motion, 1e-4);
  EXPECT_GT((one - f32).cwiseAbs().maxCoeff(), 0.0) << "the products did run in bf16";
  EXPECT_LT((one - f32).cwiseAbs().maxCoeff(), 0.05 * motion);
}

// The pooled edge latents a layer hands out (GraphNetwork::PooledEdges, which
// MomentumGNN's stretch head reads in the edge pass) are max(s_2e, s_2e+1) of
// the layer's output edge latents, every edge exactly once, in blocks of
// kRowBlock / 2 edges.
TEST(NetworkKernels, EachLayerHandsOutEveryEdgesPooledLatentsOnce) {
  const BuiltScene scene = fine_twisted_box();
  const NetworkWeights w = random_weights(NetworkKind::MomentumGnn, NetworkBody::Solid, 32, 2, 5, 0.3);
  const MeshGraph graph = build_mesh_graph(scene.model);
  const long E = long(graph.edges.size()), H = w.latent;
  ASSERT_GT(E, 3 * kRowBlock);
  GraphNetwork network(w, graph);
  const int gdim = w.layers[0].edge.in() - 3 * w.latent;
  network.encode(random_matrix(graph.nodes, w.node_encoder.in(), 1),
                 random_matrix(graph.directed_edge_count(), w.edge_encoder.in(), 2));
  const MatrixF geometry = random_matrix(graph.directed_edge_count(), gdim, 3);
  for (int l = 0; l < w.layer_count(); ++l) {
    MatrixF pooled = MatrixF::Constant(E, H, std::nanf(""));
    std::vector<std::atomic<int>> seen(static_cast<size_t>(E));
    std::atomic<bool> block_ok{true};
    network.process(l, geometry, [&](long begin, long end, const float* rows, StageTimes&) {
      if (begin % (kRowBlock / 2) != 0 || end - begin > kRowBlock / 2 || end <= begin) block_ok = false;
      std::memcpy(pooled.data() + begin * H, rows, sizeof(float) * size_t((end - begin) * H));
      for (long e = begin; e < end; ++e) ++seen[size_t(e)];
    });
    EXPECT_TRUE(block_ok) << "blocks of kRowBlock / 2 edges at multiples of it";
    for (long e = 0; e < E; ++e) ASSERT_EQ(seen[size_t(e)].load(), 1) << "edge " << e << ", layer " << l;
    const MatrixF& s = network.edges();
    MatrixF expected(E, H);
    for (long e = 0; e < E; ++e) expected.row(e) = s.row(2 * e).cwiseMax(s.row(2 * e + 1));
    ASSERT_GT(expected.cwiseAbs().maxCoeff(), 0.1f);
    EXPECT_EQ(pooled, expected) << "layer " << l;
  }
}

// Every layer equals eqs. 1-3 written out on whole matrices (the
// concatenated inputs through plain_mlp, messages summed at the receivers
// after all edges), whatever order the node blocks' updates run in after
// their edges (neural/graph_network.hpp), including node blocks without any
// incoming edge: 300 isolated nodes appended to the box's graph.
TEST(NetworkKernels, LayersEqualTheEquationsWrittenOutWithIsolatedNodes) {
  const BuiltScene scene = fine_twisted_box();
  const NetworkWeights w = random_weights(NetworkKind::MomentumGnn, NetworkBody::Solid, 32, 3, 5, 0.3);
  MeshGraph graph = build_mesh_graph(scene.model);
  const int box_nodes = graph.nodes;
  graph.nodes += 300;
  const long N = graph.nodes, D = graph.directed_edge_count(), H = w.latent;
  ASSERT_GT(D, 4 * kRowBlock);
  GraphNetwork network(w, graph);
  const int gdim = w.layers[0].edge.in() - 3 * w.latent;
  const MatrixF node_features = random_matrix(N, w.node_encoder.in(), 1);
  const MatrixF edge_features = random_matrix(D, w.edge_encoder.in(), 2);
  const MatrixF geometry = random_matrix(D, gdim, 3);
  network.encode(node_features, edge_features);
  MatrixF r = network.nodes(), s = network.edges();
  const MatrixF encoded = r;
  for (int l = 0; l < w.layer_count(); ++l) {
    network.process(l, geometry);
    MatrixF edge_in(D, 3 * H + gdim);
    for (long d = 0; d < D; ++d)
      edge_in.row(d) << s.row(d), r.row(graph.receiver(int(d))), r.row(graph.sender(int(d))), geometry.row(d);
    const MatrixF m = plain_mlp(w.layers[size_t(l)].edge, edge_in);
    s += m;
    MatrixF node_in = MatrixF::Zero(N, 2 * H);
    node_in.leftCols(H) = r;
    for (long d = 0; d < D; ++d) node_in.row(graph.receiver(int(d))).rightCols(H) += m.row(d);
    r += plain_mlp(w.layers[size_t(l)].node, node_in);
    const float scale = r.cwiseAbs().maxCoeff();
    ASSERT_GT(scale, 0.1f);
    EXPECT_LT((network.nodes() - r).cwiseAbs().maxCoeff(), 2e-5f * scale) << "layer " << l;
    EXPECT_LT((network.edges() - s).cwiseAbs().maxCoeff(), 2e-5f * s.cwiseAbs().maxCoeff()) << "layer " << l;
  }
  const long isolated = N - box_nodes;
  EXPECT_GT((network.nodes().bottomRows(isolated) - encoded.bottomRows(isolated)).cwiseAbs().maxCoeff(), 0.01f)
      << "the isolated nodes were updated too";
}

// With bf16 products the network keeps its edge latents in bf16
// (neural/graph_network.hpp): after every layer each latent is a bf16 number,
// and the layers follow the float32 network's to bf16's precision.
TEST(NetworkKernels, Bf16EdgeLatentsAreBf16NumbersAndFollowTheFloat32Network) {
  if (!bf16_products_supported()) GTEST_SKIP() << "this CPU has no AVX-512 BF16";
  const BuiltScene scene = fine_twisted_box();
  const NetworkWeights w32 = random_weights(NetworkKind::MomentumGnn, NetworkBody::Solid, 32, 3, 5, 0.3);
  const NetworkWeights w16 = with_bf16_products(w32);
  const MeshGraph graph = build_mesh_graph(scene.model);
  GraphNetwork f32(w32, graph), b16(w16, graph);
  const MatrixF node_features = random_matrix(graph.nodes, w32.node_encoder.in(), 1);
  const MatrixF edge_features = random_matrix(graph.directed_edge_count(), w32.edge_encoder.in(), 2);
  const MatrixF geometry = random_matrix(graph.directed_edge_count(), w32.layers[0].edge.in() - 3 * w32.latent, 3);
  f32.encode(node_features, edge_features);
  b16.encode(node_features, edge_features);
  for (int l = 0; l < w32.layer_count(); ++l) {
    f32.process(l, geometry);
    b16.process(l, geometry);
    const MatrixF s = b16.edges(), s32 = f32.edges();
    EXPECT_EQ(s, s.unaryExpr(&bf16_rounded)) << "layer " << l << ": stored in bf16";
    const float scale = s32.cwiseAbs().maxCoeff();
    ASSERT_GT(scale, 0.1f);
    EXPECT_GT((s - s32).cwiseAbs().maxCoeff(), 0.0f) << "layer " << l;
    EXPECT_LT((s - s32).cwiseAbs().maxCoeff(), 0.03f * scale) << "layer " << l;
    EXPECT_LT((b16.nodes() - f32.nodes()).cwiseAbs().maxCoeff(), 0.03f * f32.nodes().cwiseAbs().maxCoeff())
        << "layer " << l;
  }
}

// One row block in kTimedBlockEvery times its stages, the first always, so
// that a kernel of any size reports its split; outside the blocks stages are
// timed as before.
TEST(NetworkKernels, StagesAreTimedInEveryKthRowBlock) {
  const long blocks = 3 * kTimedBlockEvery + 5;
  std::vector<char> timed(size_t(blocks), 2);
  for_each_row_block(blocks * kRowBlock - 7, [&](long begin, long) { timed[size_t(begin / kRowBlock)] = t_stages_timed; });
  for (long k = 0; k < blocks; ++k) EXPECT_EQ(timed[size_t(k)], k % kTimedBlockEvery == 0) << "block " << k;
  EXPECT_TRUE(t_stages_timed) << "the calling thread times its stages again after the kernel";
}

TEST(NetworkKernels, TheNetworkAllocatesNothingAfterItsFirstPass) {
  const BuiltScene scene = fine_twisted_box();
  const NetworkWeights w = random_weights(NetworkKind::MomentumGnn, NetworkBody::Solid, 32, 3, 5, 0.3);
  const MeshGraph graph = build_mesh_graph(scene.model);
  GraphNetwork network(w, graph);
  const MatrixF nodes = random_matrix(graph.nodes, w.node_encoder.in(), 1);
  const MatrixF edges = random_matrix(graph.directed_edge_count(), w.edge_encoder.in(), 2);
  const int gdim = w.layers[0].edge.in() - 3 * w.latent;
  const MatrixF geometry = random_matrix(graph.directed_edge_count(), gdim, 3);
  NeuralPhaseTimes times;
  network.set_times(&times);
  MatrixF pooled(graph.edges.size(), w.latent);
  auto pass = [&] {
    network.encode(nodes, edges);
    for (int l = 0; l < w.layer_count(); ++l) {
      // A callback that captures more than two words (std::function would put
      // it on the heap): PooledEdges must not copy it.
      const long H = w.latent;
      std::atomic<long> edges_seen{0};
      network.process(l, geometry, [&, H](long begin, long end, const float* rows, StageTimes&) {
        std::memcpy(pooled.data() + begin * H, rows, sizeof(float) * size_t((end - begin) * H));
        edges_seen += end - begin;
      });
      EXPECT_EQ(edges_seen.load(), long(graph.edges.size())) << "layer " << l;
    }
  };
  pass();
  const MatrixF first = network.nodes();
  // A second warm-up pass: on a loaded machine TBB's worker may first join
  // the arena during the first pass's last loops and allocate its own task
  // state then (seen once in about 10 runs beside a training job).
  pass();
  const long before = g_allocations.load();
  pass();
  EXPECT_EQ(g_allocations.load() - before, 0) << "operator new calls in the second pass";
  EXPECT_EQ(network.nodes(), first) << "the same inputs give the same outputs";
  EXPECT_GT(first.cwiseAbs().maxCoeff(), 0.1f);
  EXPECT_GT(times.matmul_ms, 0.0);
  EXPECT_GT(times.gather_scatter_ms, 0.0);
}

}  // namespace
}  // namespace impulse::testing
