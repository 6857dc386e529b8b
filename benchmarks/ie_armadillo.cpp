// Benchmark: the implicit-Euler stepper on the Armadillo (armadillo13k.msh,
// 13,230 vertices, 54,985 tets) scaled to 1 m tall, Neo-Hookean E = 1e5 Pa,
// nu = 0.4, rho = 1000 kg/m^3, dt = 1/30 s, released from a twisted pose
// without gravity. Prints the median ms per step, Newton iterations and the
// time split, and compares one Newton iteration with one CHOLMOD numeric
// factorization of the same matrix.
//
// Usage: ie_armadillo [--steps N] [--mesh PATH] [--projection always|adaptive|never]
// (CLI11: a bad option or value is an error with exit code 105; --help lists them)
#include <algorithm>
#include <map>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <tbb/global_control.h>
#include <tbb/info.h>

#include "mesh/tet_mesh_io.hpp"
#include "sim/cholmod_solver.hpp"
#include "sim/implicit_euler_stepper.hpp"
#include "sim/inertia_energy.hpp"
#include "sim/model_builder.hpp"

#ifndef IMPULSE_MESHES_DIR
#define IMPULSE_MESHES_DIR "assets/meshes"
#endif

using namespace impulse;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

/// Twist about the vertical axis through the centre: angle = rate * (y - y_mid).
State twisted_state(const Model& model, double rate) {
  State s = model.rest_state();
  const Vec3 lo = s.x.colwise().minCoeff(), hi = s.x.colwise().maxCoeff();
  const Vec3 c = 0.5 * (lo + hi);
  for (int i = 0; i < s.x.rows(); ++i) {
    const Vec3 p = s.x.row(i).transpose() - c;
    const double a = rate * p.y();
    s.x.row(i) << c.x() + std::cos(a) * p.x() - std::sin(a) * p.z(), s.x(i, 1),
        c.z() + std::sin(a) * p.x() + std::cos(a) * p.z();
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  int steps = 10;
  std::string mesh_path = std::string(IMPULSE_MESHES_DIR) + "/armadillo13k.msh";
  NewtonOptions options;
  const std::map<std::string, HessianProjection> projections{
      {"always", HessianProjection::Always}, {"adaptive", HessianProjection::Adaptive}, {"never", HessianProjection::Never}};
  CLI::App cli{"The implicit-Euler stepper on the Armadillo: ms per step and its split"};
  cli.add_option("--steps", steps, "steps to time")->check(CLI::Range(1, 1000000));
  cli.add_option("--mesh", mesh_path, "the tet mesh (Gmsh MSH)");
  cli.add_option("--projection", options.projection, "Hessian projection")
      ->transform(CLI::CheckedTransformer(projections));
  CLI11_PARSE(cli, argc, argv);

  TetMesh mesh;
  try {
    mesh = read_msh_tet_mesh(mesh_path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ie_armadillo: %s\n", e.what());
    return 2;
  }
  const double height = mesh.vertices.col(1).maxCoeff() - mesh.vertices.col(1).minCoeff();
  mesh.vertices /= height;  // 1 m tall

  ModelBuilder builder;
  builder.add_solid("armadillo", mesh.vertices, mesh.tets, {1e5, 0.4, 1000.0});
  builder.set_time_step(1.0 / 30.0);
  const Model model = builder.build();
  std::printf("armadillo: %d vertices, %d tets, %d unknowns, %d threads\n", model.vertex_count(),
              int(mesh.tets.rows()), 3 * model.vertex_count(),
              tbb::this_task_arena::max_concurrency());

  ImplicitEulerStepper ie(options);
  State s = twisted_state(model, 1.5), next;
  std::vector<double> ms, iters, assembly, factor, solve, search, per_iter;
  for (int n = 0; n < steps; ++n) {
    ie.step(model, s, &next);
    std::swap(s, next);
    const StepStats& st = ie.last_stats();
    if (n == 0) std::printf("first step: symbolic analysis %.1f ms\n", st.analysis_ms);
    const double body = st.total_ms - st.analysis_ms;
    ms.push_back(body);
    iters.push_back(st.iterations);
    assembly.push_back(st.assembly_ms / st.iterations);
    factor.push_back(st.factorization_ms / st.iterations);
    solve.push_back(st.solve_ms / st.iterations);
    search.push_back(st.line_search_ms / st.iterations);
    per_iter.push_back(body / st.iterations);
    std::printf("step %2d: %7.1f ms, %2d iterations, residual %.2e%s\n", n, body, st.iterations,
                st.residual, st.converged ? "" : " (not converged)");
  }

  // One numeric factorization of the same (projected) Newton matrix, timed alone.
  InertiaEnergy inertia(model.masses(), model.dt());
  inertia.set_target(s.x);
  std::vector<const Energy*> terms{&inertia, model.internal_energies()[0].get()};
  Potential potential(terms, model.vertex_count());
  Eigen::VectorXd g;
  std::vector<double> H;
  potential.gradient_and_hessian(s.x, true, &g, &H);
  CholmodSolver cholmod;
  cholmod.analyze(potential.pattern());
  std::vector<double> fact;
  for (int k = 0; k < 5; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    cholmod.factorize(H);
    fact.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  const double f = median(fact);
  std::printf("\nmedian over %d steps:\n", steps);
  std::printf("  ms per step            %8.1f\n", median(ms));
  std::printf("  Newton iterations      %8.1f\n", median(iters));
  std::printf("  ms per iteration       %8.1f\n", median(per_iter));
  std::printf("    assembly+projection  %8.1f\n", median(assembly));
  std::printf("    factorization        %8.1f\n", median(factor));
  std::printf("    solve                %8.1f\n", median(solve));
  std::printf("    line search          %8.1f\n", median(search));
  std::printf("  one factorization      %8.1f ms (alone, median of 5; L has %.2fM nonzeros)\n", f,
              cholmod.factor_nonzeros() / 1e6);
  std::printf("  iteration / factorization ratio %.2f (goal <= 1.5)\n", median(per_iter) / f);
  std::printf("  (assembly + line search) / factorization %.2f (goal <= 0.5)\n",
              (median(assembly) + median(search)) / f);
  return 0;
}
