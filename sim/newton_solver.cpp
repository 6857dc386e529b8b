#include "sim/newton_solver.hpp"

#include <chrono>
#include <cmath>

namespace impulse {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace

void NewtonSolver::minimize(Potential* potential, double dt, double scene_size,
                            bool pattern_changed, Positions* x, StepStats* stats) {
  stats->residual_history.reserve(options_.max_iterations + 1);
  stats->newton_trace.reserve(options_.max_iterations + 1);
  stats->converged = false;
  if (potential->free_dof_count() == 0) {
    stats->converged = true;
    return;
  }
  if (pattern_changed || !cholmod_.analyzed()) {
    const auto t0 = Clock::now();
    cholmod_.analyze(potential->pattern());
    stats->analysis_ms += ms_since(t0);
  }
  const double stop = options_.tolerance * scene_size;
  double phi = potential->value(*x);
  if (!std::isfinite(phi))
    throw SimulationError("Newton: the potential is not finite at the initial guess");

  bool use_exact = options_.projection == HessianProjection::Never;
  double first_residual = 0.0;
  for (int it = 0; it < options_.max_iterations; ++it) {
    assemble_and_factorize(potential, *x, &use_exact, stats);
    auto t0 = Clock::now();
    rhs_ = -gradient_;
    cholmod_.solve(rhs_, &direction_);
    stats->solve_ms += ms_since(t0);
    stats->iterations = it + 1;

    // Backtracking line search on the potential.
    t0 = Clock::now();
    const double slope = gradient_.dot(direction_);
    potential->mark_inverted(*x, &inverted_before_);
    double alpha = 1.0, phi_trial = phi;
    bool accepted = false;
    NewtonIteration trace;
    trace.exact = use_exact;
    trace.gradient_inf = gradient_.lpNorm<Eigen::Infinity>();
    for (int ls = 0; ls < options_.max_line_search; ++ls, alpha *= 0.5) {
      trace.halvings = ls;
      potential->apply_step(*x, direction_, alpha, &trial_);
      phi_trial = potential->value(trial_);
      if (!std::isfinite(phi_trial)) continue;
      if (phi_trial > phi + options_.armijo * alpha * slope) continue;
      if (potential->newly_inverted(trial_, inverted_before_) > 0) continue;
      accepted = true;
      break;
    }
    stats->line_search_ms += ms_since(t0);

    const double step_inf = direction_.lpNorm<Eigen::Infinity>();
    stats->residual = step_inf / dt;
    stats->residual_history.push_back(stats->residual);
    trace.step_inf = step_inf;
    if (accepted) {
      x->swap(trial_);
      trace.alpha = alpha;
      trace.decrease = phi - phi_trial;
      phi = phi_trial;
    }
    stats->newton_trace.push_back(trace);
    if (stats->residual < stop) {
      stats->converged = true;
      break;
    }
    if (it == 0) first_residual = stats->residual;
    if (options_.projection == HessianProjection::Adaptive &&
        stats->residual < options_.adaptive_switch * first_residual)
      use_exact = true;
    if (!accepted) break;  // no decrease possible along the Newton direction
  }
}

void NewtonSolver::assemble_and_factorize(Potential* potential, const Positions& x,
                                          bool* use_exact, StepStats* stats) {
  auto t0 = Clock::now();
  potential->gradient_and_hessian(x, !*use_exact, &gradient_, &hessian_);
  stats->assembly_ms += ms_since(t0);

  t0 = Clock::now();
  bool ok = cholmod_.factorize(hessian_);
  stats->factorization_ms += ms_since(t0);
  if (ok) return;
  if (options_.projection == HessianProjection::Never)
    throw SimulationError(
        "Newton: the exact Hessian is not positive definite (use projection 'always' or "
        "'adaptive')");
  // The exact Hessian is indefinite here: project from now on. With projection
  // the matrix is M/dt^2 plus PSD terms, hence positive definite.
  *use_exact = false;
  t0 = Clock::now();
  potential->gradient_and_hessian(x, true, &gradient_, &hessian_);
  stats->assembly_ms += ms_since(t0);
  t0 = Clock::now();
  ok = cholmod_.factorize(hessian_);
  stats->factorization_ms += ms_since(t0);
  if (!ok) throw SimulationError("Newton: the projected Hessian is not positive definite");
}

}  // namespace impulse
