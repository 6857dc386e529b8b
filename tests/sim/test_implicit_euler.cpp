// The reference implicit-Euler stepper against closed forms and the properties
// implicit Euler must have.
#include <sstream>

#include <gtest/gtest.h>

#include "sim/diagnostics.hpp"
#include "sim/implicit_euler_stepper.hpp"
#include "sim/model_builder.hpp"
#include "tests/support/test_meshes.hpp"

namespace impulse::testing {
namespace {

State twisted(const Model& model, double angle_per_m, const Vec3& center) {
  State s = model.rest_state();
  for (int i = 0; i < s.x.rows(); ++i) {
    const Vec3 p = s.x.row(i).transpose() - center;
    const double a = angle_per_m * p.y();
    s.x.row(i) << center.x() + std::cos(a) * p.x() - std::sin(a) * p.z(), center.y() + p.y(),
        center.z() + std::sin(a) * p.x() + std::cos(a) * p.z();
  }
  return s;
}

void spin(State* s, const Model& model, const Vec3& v, const Vec3& w) {
  const Vec3 c = center_of_mass(model.masses(), s->x, 0, model.vertex_count());
  for (int i = 0; i < s->x.rows(); ++i)
    s->v.row(i) = (v + w.cross(s->x.row(i).transpose() - c)).transpose();
}

TEST(ImplicitEuler, FreeFallMatchesClosedForm) {
  const Vec3 g(0.0, -9.81, 0.0);
  const double dt = 0.01;
  const Model model = cube_model(2, 0.2, {1e5, 0.3, 1000.0}, dt, g);
  ImplicitEulerStepper ie;
  State s = model.rest_state(), next;
  const int steps = 50;
  for (int n = 0; n < steps; ++n) {
    ie.step(model, s, &next);
    std::swap(s, next);
  }
  // Implicit Euler: v_n = n dt g, x_n = x_0 + dt^2 g n (n + 1) / 2.
  const Vec3 expected_shift = dt * dt * g * steps * (steps + 1) / 2.0;
  for (int i = 0; i < s.x.rows(); ++i) {
    const Vec3 shift = (s.x.row(i) - model.rest_positions().row(i)).transpose();
    EXPECT_NEAR((shift - expected_shift).norm(), 0.0, 1e-10 * expected_shift.norm());
    EXPECT_NEAR((s.v.row(i).transpose() - steps * dt * g).norm(), 0.0, 1e-9);
  }
  EXPECT_GT(expected_shift.norm(), 0.1);
}

TEST(ImplicitEuler, NewtonConvergesQuadraticallyOnStiffBar) {
  const TetMesh bar = box_tet_mesh(2, 8, 2, Vec3(0.05, 0.5, 0.05));
  ModelBuilder b;
  b.add_solid("bar", bar.vertices, bar.tets, {1e8, 0.3, 1000.0});
  b.set_time_step(1.0 / 30.0);
  const Model model = b.build();
  NewtonOptions opt;
  opt.tolerance = 1e-10;
  opt.max_iterations = 30;
  // Near rest, stable Neo-Hookean's element Hessians have slightly negative
  // rotation modes; clamping them on every iteration (HessianProjection::Always)
  // converges only linearly. The default, Adaptive, switches to the exact
  // Hessian near the solution, where it is positive definite.
  ASSERT_EQ(opt.projection, HessianProjection::Adaptive);
  ImplicitEulerStepper ie(opt);
  State s = twisted(model, 0.8, Vec3(0.025, 0.25, 0.025)), next;
  ie.step(model, s, &next);
  const auto& r = ie.last_stats().residual_history;
  ASSERT_GE(r.size(), 4u);
  // Quadratic convergence: with e_k = r_k / r_0, once e_k is small,
  // e_{k+1} <= C e_k^2 (C = 10 here), i.e. the number of correct digits doubles.
  std::ostringstream os;
  for (double rk : r) os << rk / r[0] << " ";
  const std::string history = os.str();
  RecordProperty("relative_step_history", history);
  std::cout << "  Newton ||dx||_inf/dt relative to the first step: " << history << "\n";
  bool quadratic = false;
  for (size_t k = 0; k + 1 < r.size(); ++k) {
    const double ek = r[k] / r[0], next = r[k + 1] / r[0];
    if (ek < 1e-3 && next < 10.0 * ek * ek && next < 1e-3 * ek) quadratic = true;
  }
  EXPECT_TRUE(quadratic) << history;
  EXPECT_TRUE(ie.last_stats().converged);

  // The per-iteration trace (docs/physics.md): one entry per iteration, each
  // accepted step lowers the potential, the gradient falls by orders of
  // magnitude, and the exact Hessian is in use by the end (the Adaptive switch).
  const auto& trace = ie.last_stats().newton_trace;
  ASSERT_EQ(trace.size(), r.size());
  for (size_t k = 0; k < trace.size(); ++k) {
    EXPECT_DOUBLE_EQ(trace[k].step_inf / model.dt(), r[k]);
    if (trace[k].alpha > 0) EXPECT_GE(trace[k].decrease, 0.0) << k;
  }
  EXPECT_GT(trace.front().gradient_inf, 0.0);
  EXPECT_GT(trace.front().decrease, 0.0);
  EXPECT_EQ(trace.front().alpha, 1.0);
  EXPECT_FALSE(trace.front().exact);
  EXPECT_TRUE(trace.back().exact);
  EXPECT_LT(trace.back().gradient_inf, 1e-4 * trace.front().gradient_inf);
}

// A sheet squeezed to 90 % in-plane, with out-of-plane noise: the compressed
// StVK membrane has negative curvature along its buckling modes, where the
// projected Newton takes only gradient-like steps (docs/physics.md, "Why the
// reference stalls from network states"). The adaptive mode's fallback to the
// shifted (Levenberg-Marquardt) iterations must converge where projection alone
// does not.
/// A 1 m sheet of the paper cloth's material (24 x 24 cells, dt 0.01 s).
Model cloth_sheet_model() { return sheet_model(24, 24, 1.0, 1.0); }

/// The sheet squeezed in its plane to `x_factor` and `z_factor` of its size
/// around its centre, with 1 mm of out-of-plane noise: a buckling start.
State squeezed_sheet(const Model& model, double x_factor, double z_factor) {
  State s = model.rest_state();
  const Vec3 c = s.x.colwise().mean();
  const Eigen::VectorXd noise = random_vector(int(s.x.rows()), 7, 1e-3);
  for (int i = 0; i < s.x.rows(); ++i) {
    s.x(i, 0) = c.x() + x_factor * (s.x(i, 0) - c.x());
    s.x(i, 2) = c.z() + z_factor * (s.x(i, 2) - c.z());
    s.x(i, 1) += noise[i];
  }
  return s;
}

TEST(ImplicitEuler, TheShiftedFallbackConvergesOnACompressedSheet) {
  const Model model = cloth_sheet_model();
  const State s = squeezed_sheet(model, 0.9, 0.9);
  State next;
  NewtonOptions opt;
  opt.tolerance = 1e-6;
  opt.max_iterations = 200;
  ImplicitEulerStepper adaptive(opt);
  adaptive.step(model, s, &next);
  const StepStats& a = adaptive.last_stats();
  EXPECT_TRUE(a.converged) << a.iterations << " iterations, residual " << a.residual;
  int shifted = 0;
  for (const NewtonIteration& it : a.newton_trace) shifted += it.shift >= 0.0 && !it.exact;
  EXPECT_GT(shifted, 0) << "the fallback never ran";
  std::cout << "  adaptive with the shifted fallback: " << a.iterations << " iterations (" << shifted
            << " shifted)\n";

  opt.projection = HessianProjection::Always;
  opt.max_iterations = a.iterations;
  ImplicitEulerStepper projected(opt);
  projected.step(model, s, &next);
  EXPECT_FALSE(projected.last_stats().converged)
      << "projection alone converged in " << projected.last_stats().iterations << " iterations";
}

// A wall-time limit stops a solve that needs more than one iteration after its
// first (any positive time exceeds 1e-12 s), not converged and with its reason;
// without the limit the same solve converges. In both Newton modes' loops.
TEST(ImplicitEuler, ATimeLimitStopsTheSolveWithItsReason) {
  const Model model = cloth_sheet_model();
  const State s = squeezed_sheet(model, 0.9, 1.0);
  State next;
  for (HessianProjection mode : {HessianProjection::Adaptive, HessianProjection::Shifted}) {
    NewtonOptions opt;
    opt.tolerance = 1e-6;
    opt.max_iterations = 200;
    opt.projection = mode;
    ImplicitEulerStepper unlimited(opt);
    unlimited.step(model, s, &next);
    ASSERT_TRUE(unlimited.last_stats().converged);
    ASSERT_GT(unlimited.last_stats().iterations, 2);
    opt.time_limit_seconds = 1e-12;
    ImplicitEulerStepper limited(opt);
    limited.step(model, s, &next);
    EXPECT_FALSE(limited.last_stats().converged);
    EXPECT_EQ(limited.last_stats().stop_reason, StopReason::TimeLimit);
    EXPECT_STREQ(stop_reason_name(limited.last_stats().stop_reason), "time_limit");
    EXPECT_LE(limited.last_stats().iterations, 1) << "it stops before its second iteration";
    limited.set_time_limit(0);
    limited.step(model, s, &next);
    EXPECT_TRUE(limited.last_stats().converged) << "a limit of 0 is no limit";
  }
}

TEST(ImplicitEuler, AnUndeformedBodyInFreeFlightNeedsNoFactorization) {
  // Its momentum step is the rest shape moved rigidly: the elastic gradient is
  // rounding, and NewtonSolver::converged_at_start's bound stops the solve there.
  const Model model = cube_model(3, 0.3, {1e5, 0.3, 1000.0}, 0.01, Vec3(0.0, -9.81, 0.0));
  ImplicitEulerStepper ie;
  State s = model.rest_state(), next;
  for (int i = 0; i < s.v.rows(); ++i) s.v.row(i) << 0.4, 1.5, -0.2;
  for (int n = 0; n < 5; ++n) {
    ie.step(model, s, &next);
    const StepStats& st = ie.last_stats();
    EXPECT_TRUE(st.converged);
    EXPECT_EQ(st.iterations, 0) << "step " << n;
    EXPECT_EQ(st.factorization_ms, 0.0);
    EXPECT_TRUE(next.x == ImplicitEulerStepper::momentum_step(model, s)) << "step " << n;
    std::swap(s, next);
  }
}

TEST(ImplicitEuler, TheStartIsReturnedOnlyWithinTheTolerance) {
  // Stretched by 1 + eps: where the bound takes the start as converged, the
  // tightly converged solution is within the stopping test's distance of it
  // (tolerance * L * dt); larger stretches are solved as before.
  const Model model = cube_model(3, 0.3, {1e5, 0.3, 1000.0}, 0.01, Vec3::Zero());
  NewtonOptions tight;
  tight.tolerance = 1e-12;
  ImplicitEulerStepper ie, reference(tight);
  const double allowed = NewtonOptions{}.tolerance * model.characteristic_length() * model.dt();
  int at_start = 0, solved = 0;
  for (double eps : {1e-14, 1e-12, 1e-10, 1e-8, 1e-6, 1e-4}) {
    State s = stretched_spinning(model, 1.0 + eps), next, converged;
    for (int i = 0; i < s.v.rows(); ++i) s.v.row(i) << 0.4, 1.5, -0.2;  // translating: stretch is the only stress
    ie.step(model, s, &next);
    reference.step(model, s, &converged);
    ASSERT_TRUE(ie.last_stats().converged);
    const double distance = (next.x - converged.x).cwiseAbs().maxCoeff();
    std::cout << "  stretch 1 + " << eps << ": " << ie.last_stats().iterations << " iterations, " << distance
              << " m from the tight solution (allowed at the start: " << allowed << ")\n";
    if (ie.last_stats().iterations == 0) {
      ++at_start;
      EXPECT_LE(distance, allowed) << "eps " << eps << ": the start was taken " << distance << " m from the solution";
    } else {
      ++solved;
    }
  }
  EXPECT_GT(at_start, 0) << "no stretch was small enough for the bound: the test would be trivial";
  EXPECT_GT(solved, 0) << "every stretch was taken as converged at the start";
}

TEST(ImplicitEuler, SpinningCubeKeepsLinearMomentum) {
  const Model model = cube_model(3, 0.3, {5e4, 0.4, 1000.0}, 1.0 / 60.0, Vec3::Zero());
  ImplicitEulerStepper ie;
  State s = model.rest_state(), next;
  spin(&s, model, Vec3(0.5, 0.2, -0.1), Vec3(1.0, 4.0, 2.0));
  const Diagnostics d0 = compute_diagnostics(model, s);
  double worst = 0.0;
  for (int n = 0; n < 200; ++n) {
    ie.step(model, s, &next);
    std::swap(s, next);
    const Diagnostics d = compute_diagnostics(model, s);
    worst = std::max(worst, (d.linear_momentum - d0.linear_momentum).norm() /
                                d0.linear_momentum.norm());
  }
  std::cout << "  max relative linear momentum drift over 200 steps: " << worst << "\n";
  EXPECT_LT(worst, 1e-10);
  // The cube really deformed and rotated (the test is not trivial).
  EXPECT_GT(compute_diagnostics(model, s).elastic, 0.0);
}

TEST(ImplicitEuler, ATolerancePastRoundingStopsAtRoundingNotAtTheCap) {
  // At 1e-15 the stopping test asks for steps of 5e-18 m, below the rounding of
  // the coordinates themselves; Phi's changes there are far below its rounding, so
  // the Armijo test used to accept or reject noise until the cap. Now the full
  // steps go on while they shrink, then the solve stops ("rounding").
  const Model model = cube_model(3, 0.3, {5e4, 0.4, 1000.0}, 1.0 / 60.0, Vec3::Zero());
  NewtonOptions options;
  options.tolerance = 1e-15;
  options.max_iterations = 50;
  ImplicitEulerStepper ie(options);
  State s = model.rest_state(), next;
  spin(&s, model, Vec3(0.5, 0.2, -0.1), Vec3(1.0, 4.0, 2.0));
  int worst = 0, rounding = 0;
  for (int n = 0; n < 30; ++n) {
    ie.step(model, s, &next);
    const StepStats& st = ie.last_stats();
    ASSERT_TRUE(st.converged) << "step " << n << " stopped: " << stop_reason_name(st.stop_reason) << " after "
                              << st.iterations;
    worst = std::max(worst, st.iterations);
    rounding += st.stop_reason == StopReason::Rounding;
    std::swap(s, next);
  }
  std::cout << "  most iterations in a step: " << worst << "; " << rounding << " of 30 stopped at rounding\n";
  EXPECT_LE(worst, 10);
  EXPECT_GT(rounding, 0) << "no step reached Phi's rounding: the test does not exercise the stop";
}

TEST(ImplicitEuler, ReleasedTwistedCubeLosesEnergy) {
  const Model model = cube_model(3, 0.3, {5e4, 0.4, 1000.0}, 1.0 / 60.0, Vec3::Zero());
  ImplicitEulerStepper ie;
  State s = twisted(model, 3.0, Vec3(0.15, 0.15, 0.15)), next;
  const double e0 = compute_diagnostics(model, s).total_energy();
  ASSERT_GT(e0, 0.0);
  double previous = e0, max_increase = 0.0;
  for (int n = 0; n < 120; ++n) {
    ie.step(model, s, &next);
    std::swap(s, next);
    const double e = compute_diagnostics(model, s).total_energy();
    max_increase = std::max(max_increase, (e - previous) / e0);
    previous = e;
  }
  std::cout << "  energy after 120 steps: " << previous / e0
            << " of initial; largest one-step increase " << max_increase << " of initial\n";
  // Implicit Euler dissipates: the total energy falls, and no step may add more
  // than 1e-3 of the initial energy (the incremental potential only bounds the
  // energy for convex elasticity; Neo-Hookean is not convex).
  EXPECT_LT(previous, 0.8 * e0);
  EXPECT_LT(max_increase, 1e-3);
}

}  // namespace
}  // namespace impulse::testing
