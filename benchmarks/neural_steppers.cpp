// Benchmark: ms per step and achieved GFLOP/s of momentum-gnn and mgn (latent
// 128, 20 layers by default, random weights: the cost does not depend on the
// values) on the Armadillo (armadillo13k) and on a 514-vertex cloth, printed
// beside this machine's float32 matrix-product peak measured with the same
// library (OpenBLAS sgemm) on a product of the networks' shape, and the
// network's time split into matrix products, pointwise passes and gathers
// (StepStats::neural), with the products' own GFLOP/s.
//
// Usage: neural_steppers [--steps N] [--latent H] [--layers L] [--mesh PATH]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>

#include <CLI/CLI.hpp>
#include <tbb/task_arena.h>

#include "neural/mesh_graph_net_stepper.hpp"
#include "neural/momentum_gnn_stepper.hpp"
#include "scenes/mesh_generation.hpp"
#include "scenes/tet_mesh_io.hpp"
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

/// Float32 GEMM throughput on a (rows x 3H) * (3H x H) product, the edge MLP's first layer.
double matmul_peak_gflops(int H) {
  Linear l;
  l.weight = MatrixF::Random(H, 3 * H);
  l.bias = VectorF::Zero(H);
  const MatrixF a = MatrixF::Random(40000, 3 * H);
  MatrixF c;
  l.apply(a, &c);  // warm up
  std::vector<double> rates;
  for (int k = 0; k < 5; ++k) {
    const auto t = Clock::now();
    l.apply(a, &c);
    rates.push_back(l.flops(a.rows()) / seconds_since(t) / 1e9);
  }
  return median(rates);
}

void run(const char* label, const Model& model, NetworkKind kind, NetworkBody body, int H, int L,
         int steps, double peak) {
  auto w = std::make_shared<const NetworkWeights>(random_weights(kind, body, H, L, 1, 1e-3));
  std::unique_ptr<NeuralStepper> s;
  if (kind == NetworkKind::MomentumGnn) s = std::make_unique<MomentumGnnStepper>(w, NeuralOptions{});
  else s = std::make_unique<MeshGraphNetStepper>(w, NeuralOptions{false, false});
  State state = model.rest_state(), next;
  s->step(model, state, &next);  // binds: graph, buffers
  std::vector<double> ms, matmul, pointwise, gather;
  for (int n = 0; n < steps; ++n) {
    s->step(model, state, &next);
    const NeuralPhaseTimes& t = s->last_stats().neural;
    ms.push_back(s->last_stats().total_ms);
    matmul.push_back(t.matmul_ms);
    pointwise.push_back(t.pointwise_ms);
    gather.push_back(t.gather_scatter_ms);
  }
  const double m = median(ms), mm = median(matmul), network = mm + median(pointwise) + median(gather);
  const double gflops = s->last_flops() / (m * 1e-3) / 1e9;
  const double matmul_gflops = s->last_flops() / (mm * 1e-3) / 1e9;
  std::printf("%-14s %-13s %8.1f ms/step %7.2f fps %7.1f GFLOP/step %6.1f GFLOP/s (%.0f%% of peak)\n",
              label, s->name().c_str(), m, 1000.0 / m, s->last_flops() / 1e9, gflops, 100 * gflops / peak);
  std::printf("%-28s network %.1f ms: matmul %.1f (%.1f GFLOP/s, %.0f%% of peak), pointwise %.1f, gather/scatter %.1f;"
              " network / matmul %.2f\n",
              "", network, mm, matmul_gflops, 100 * matmul_gflops / peak, median(pointwise), median(gather),
              network / mm);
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
  CLI11_PARSE(cli, argc, argv);
  const double peak = matmul_peak_gflops(H);
  std::printf("float32 matrix-product peak (OpenBLAS sgemm through impulse's Linear, %d threads, 40000x%d * %dx%d): %.1f GFLOP/s\n",
              tbb::this_task_arena::max_concurrency(), 3 * H, 3 * H, H, peak);
  std::printf("networks: latent %d, %d layers\n\n", H, L);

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
    run("armadillo", armadillo, k, NetworkBody::Solid, H, L, steps, peak);
    run("cloth (514)", cloth, k, NetworkBody::Shell, H, L, std::max(steps, 10), peak);
  }
  return 0;
}
