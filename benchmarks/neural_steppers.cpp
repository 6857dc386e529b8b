// Benchmark: ms per step and achieved GFLOP/s of momentum-gnn and mgn (latent
// 128, 20 layers by default, random weights: the cost does not depend on the
// values) on the Armadillo (armadillo13k) and on a 514-vertex cloth, printed
// beside this machine's float32 product peak (libxsmm's kernel on an in-cache
// block of the networks' shape, on every core at once, measured around each
// run), and the
// network's time split into matrix products, pointwise passes and gathers
// (StepStats::neural), with the products' own GFLOP/s.
//
// Usage: neural_steppers [--steps N] [--latent H] [--layers L] [--mesh PATH] [--kernel libxsmm|blas] [--bf16]
// (--kernel blas: every network product on OpenBLAS, neural/matrix_product.hpp;
// --bf16: the products in bfloat16, NeuralOptions::bf16; the peak stays float32's)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>

#include <CLI/CLI.hpp>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include "neural/mesh_graph_net_stepper.hpp"
#include "neural/momentum_gnn_stepper.hpp"
#include "mesh/mesh_generation.hpp"
#include "mesh/tet_mesh_io.hpp"
#include "sim/model_builder.hpp"

#ifndef IMPULSE_MESHES_DIR
#define IMPULSE_MESHES_DIR "assets/meshes"
#endif

using namespace impulse;
using Clock = std::chrono::steady_clock;

namespace {

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

/// The float32 product peak this machine delivers: one in-cache block of
/// kRowBlock rows times an H x H weight (the networks' product shape), repeated on
/// every core at once, through libxsmm's kernel (neural/matrix_product.hpp). It
/// is what the FMA units give, not a bound a lower-level kernel could beat by
/// much: 182-192 GFLOP/s per core here (docs/performance.md, "libxsmm").
double matmul_peak_gflops(int H) {
  const ProductKernel chosen = product_kernel();
  use_product_kernel(ProductKernel::Libxsmm);
  const int threads = tbb::this_task_arena::max_concurrency();
  const long reps = std::max(200L, 400000000L / (2L * kRowBlock * H * H));
  std::vector<double> rates;
  for (int trial = 0; trial < 5; ++trial) {
    const auto t = Clock::now();
    tbb::parallel_for(0, threads, [&](int) {
      const MatrixF x = MatrixF::Ones(kRowBlock, H);
      const WeightMatrix w = WeightMatrix::Constant(H, H, 1e-3f);
      MatrixF y(kRowBlock, H);
      for (long r = 0; r < reps; ++r) gemm_xwt(x.data(), kRowBlock, H, H, w.data(), H, H, 0.0f, y.data(), H);
    }, tbb::static_partitioner());
    rates.push_back(2.0 * kRowBlock * H * H * reps * threads / seconds_since(t) / 1e9);
  }
  use_product_kernel(chosen);
  return median(rates);
}

// The peak is measured again right before and right after each run, and the
// larger of the two is its percentages' base: on a host whose two vCPUs give
// one or two cores' vector throughput by the minute (224 or 436 GFLOP/s here,
// docs/performance.md, "Whole scenes"), a peak from the program's start read
// above 100 %.
void run(const char* label, const Model& model, NetworkKind kind, NetworkBody body, int H, int L,
         int steps, bool bf16) {
  auto w = std::make_shared<const NetworkWeights>(random_weights(kind, body, H, L, 1, 1e-3));
  NeuralOptions options;
  options.bf16 = bf16;
  std::unique_ptr<NeuralStepper> s;
  if (kind == NetworkKind::MomentumGnn) {
    s = std::make_unique<MomentumGnnStepper>(w, options);
  } else {
    options.velocity_projection = options.allow_out_of_range = false;
    s = std::make_unique<MeshGraphNetStepper>(w, options);
  }
  State state = model.rest_state(), next;
  s->step(model, state, &next);  // binds: graph, buffers
  const double peak_before = matmul_peak_gflops(H);
  std::vector<double> ms, matmul, pointwise, gather, momentum, features, impulses, search, rest;
  for (int n = 0; n < steps; ++n) {
    s->step(model, state, &next);
    const NeuralPhaseTimes& t = s->last_stats().neural;
    ms.push_back(s->last_stats().total_ms);
    matmul.push_back(t.matmul_ms);
    pointwise.push_back(t.pointwise_ms);
    gather.push_back(t.gather_scatter_ms);
    momentum.push_back(t.momentum_step_ms);
    features.push_back(t.features_ms);
    impulses.push_back(t.impulse_ms);
    search.push_back(t.line_search_ms);
    rest.push_back(t.contact_ms + t.refine_ms + t.projection_ms);
  }
  const double peak = std::max(peak_before, matmul_peak_gflops(H));
  const double m = median(ms), mm = median(matmul), network = mm + median(pointwise) + median(gather);
  const double gflops = s->last_flops() / (m * 1e-3) / 1e9;
  const double matmul_gflops = s->last_flops() / (mm * 1e-3) / 1e9;
  std::printf("%-14s %-13s %8.1f ms/step %7.2f fps %7.1f GFLOP/step %6.1f GFLOP/s (%.0f%% of peak %.0f)\n",
              label, s->name().c_str(), m, 1000.0 / m, s->last_flops() / 1e9, gflops, 100 * gflops / peak, peak);
  std::printf("%-28s network %.1f ms: matmul %.1f (%.1f GFLOP/s, %.0f%% of peak), pointwise %.1f, gather/scatter %.1f;"
              " network / matmul %.2f\n",
              "", network, mm, matmul_gflops, 100 * matmul_gflops / peak, median(pointwise), median(gather),
              network / mm);
  std::printf("%-28s outside it: momentum step %.1f, features %.1f, impulses %.1f, line search %.1f, contact,"
              " refinement and projection %.1f ms\n",
              "", median(momentum), median(features), median(impulses), median(search), median(rest));
}

}  // namespace

int main(int argc, char** argv) {
  int steps = 3, H = 128, L = 20;
  std::string mesh_path = std::string(IMPULSE_MESHES_DIR) + "/armadillo13k.msh";
  CLI::App cli{"The network steppers at a given size on the Armadillo: ms per step and GFLOP/s"};
  cli.add_option("--steps", steps, "steps to time")->check(CLI::Range(1, 1000000));
  cli.add_option("--latent", H, "latent size")->check(CLI::Range(1, 1000000));
  cli.add_option("--layers", L, "message-passing layers")->check(CLI::Range(1, 1000000));
  cli.add_option("--mesh", mesh_path, "the tet mesh (Gmsh MSH)");
  std::string kernel = "libxsmm";
  cli.add_option("--kernel", kernel, "the networks' product kernel")->check(CLI::IsMember({"libxsmm", "blas"}));
  bool bf16 = false;
  cli.add_flag("--bf16", bf16, "products in bfloat16 (AVX-512 BF16)");
  CLI11_PARSE(cli, argc, argv);
  if (bf16 && !bf16_products_supported()) {
    std::fprintf(stderr, "neural_steppers: --bf16: this CPU has no AVX-512 BF16\n");
    return 2;
  }
  use_product_kernel(kernel == "blas" ? ProductKernel::Blas : ProductKernel::Libxsmm);
  std::printf("float32 product peak (libxsmm, %ld x %d * %d x %d in cache, on %d threads at once): "
              "measured before and after each run, GFLOP/s\n",
              kRowBlock, H, H, H, tbb::this_task_arena::max_concurrency());
  std::printf("networks: latent %d, %d layers, products on %s%s\n\n", H, L, kernel.c_str(), bf16 ? " in bf16" : "");

  TetMesh arm = read_msh_tet_mesh(mesh_path);
  arm.vertices /= arm.vertices.col(1).maxCoeff() - arm.vertices.col(1).minCoeff();
  ModelBuilder a;
  a.add_solid("armadillo", arm.vertices, arm.tets, {1e5, 0.4, 1000.0});
  a.set_time_step(1.0 / 30.0);
  const Model armadillo = a.build();

  PrimitiveSpec sheet;
  sheet.kind = "sheet";
  sheet.size = Vec3(1.0, 0.0, 1.0);
  sheet.resolution = 0.05;
  const TriMesh cloth_mesh = generate_surface_primitive(sheet);
  ModelBuilder c;
  c.add_shell("cloth", cloth_mesh.vertices, cloth_mesh.triangles, {1e5, 0.3, 1e-3, 200.0, 1.0});
  c.set_time_step(1.0 / 100.0);
  const Model cloth = c.build();
  std::printf("armadillo: %d vertices, %ld tets; cloth: %d vertices, %ld triangles\n\n",
              armadillo.vertex_count(), long(arm.tets.rows()), cloth.vertex_count(),
              long(cloth_mesh.triangles.rows()));

  for (NetworkKind k : {NetworkKind::MomentumGnn, NetworkKind::MeshGraphNet}) {
    run("armadillo", armadillo, k, NetworkBody::Solid, H, L, steps, bf16);
    run("cloth (514)", cloth, k, NetworkBody::Shell, H, L, std::max(steps, 10), bf16);
  }
  return 0;
}
