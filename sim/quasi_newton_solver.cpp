#include "sim/quasi_newton_solver.hpp"

#include <chrono>
#include <cmath>

#include "sim/line_search.hpp"

namespace impulse {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace

void QuasiNewtonSolver::factor_initial_hessian(const UpperPattern& pattern, const std::vector<double>& values,
                                               StepStats* stats) {
  auto t0 = Clock::now();
  cholmod_.analyze(pattern);
  stats->analysis_ms += ms_since(t0);
  t0 = Clock::now();
  const bool ok = cholmod_.factorize(values);
  stats->factorization_ms += ms_since(t0);
  if (!ok) throw SimulationError("ie-qn: the rest-state Hessian M/dt^2 + H(rest) is not positive definite");
}

void QuasiNewtonSolver::two_loop_direction(const Eigen::VectorXd& gradient, Eigen::VectorXd* direction) {
  // Nocedal and Wright 2006, Algorithm 7.4: r = H g, newest pair first, then back.
  Eigen::VectorXd q = gradient;
  alphas_.resize(Eigen::Index(history_.size()));
  for (int i = int(history_.size()) - 1; i >= 0; --i) {
    alphas_[i] = history_[i].rho * history_[i].s.dot(q);
    q -= alphas_[i] * history_[i].y;
  }
  Eigen::VectorXd r;
  cholmod_.solve(q, &r);  // H0^{-1} q
  for (size_t i = 0; i < history_.size(); ++i) {
    const double beta = history_[i].rho * history_[i].y.dot(r);
    r += (alphas_[Eigen::Index(i)] - beta) * history_[i].s;
  }
  *direction = -r;
}

void QuasiNewtonSolver::minimize(Potential* potential, double dt, double scene_size, int iterations,
                                 Positions* x, StepStats* stats) {
  history_.clear();
  stats->converged = false;
  if (potential->free_dof_count() == 0) {
    stats->converged = true;
    return;
  }
  const double stop = options_.tolerance * scene_size;
  const int cap = iterations > 0 ? iterations : options_.max_iterations;
  stats->residual_history.reserve(size_t(cap) + 1);
  stats->newton_trace.reserve(size_t(cap) + 1);
  auto t0 = Clock::now();
  double phi = potential->value(*x);
  if (!std::isfinite(phi)) throw SimulationError("ie-qn: the potential is not finite at the initial guess");
  potential->gradient(*x, &gradient_);
  stats->assembly_ms += ms_since(t0);

  for (int it = 0; it < cap; ++it) {
    t0 = Clock::now();
    two_loop_direction(gradient_, &direction_);
    double slope = gradient_.dot(direction_);
    if (!(slope < 0.0) && !history_.empty()) {  // not a descent direction: restart from H0
      history_.clear();
      two_loop_direction(gradient_, &direction_);
      slope = gradient_.dot(direction_);
    }
    stats->solve_ms += ms_since(t0);
    stats->iterations = it + 1;
    NewtonIteration trace;
    trace.shift = -1.0;
    trace.gradient_inf = gradient_.lpNorm<Eigen::Infinity>();
    trace.step_inf = direction_.lpNorm<Eigen::Infinity>();
    stats->residual = trace.step_inf / dt;
    stats->residual_history.push_back(stats->residual);

    t0 = Clock::now();
    const double noise = potential->value_noise(*x, phi);  // the last gradient was at x
    const LineSearchResult ls = backtracking_line_search(potential, *x, direction_, phi, slope, noise,
                                                         options_.armijo, options_.max_line_search, &trial_,
                                                         &inverted_before_);
    stats->line_search_ms += ms_since(t0);
    trace.halvings = ls.halvings;
    const bool accepted = ls.accepted;
    if (accepted) {
      x->swap(trial_);
      trace.alpha = ls.alpha;
      trace.decrease = phi - ls.phi;
      phi = ls.phi;
      t0 = Clock::now();
      potential->gradient(*x, &trial_gradient_);
      stats->assembly_ms += ms_since(t0);
      Pair pair{ls.alpha * direction_, trial_gradient_ - gradient_, 0.0};
      const double sy = pair.s.dot(pair.y);
      if (sy > 1e-12 * pair.s.norm() * pair.y.norm()) {  // curvature condition; else skip the pair
        pair.rho = 1.0 / sy;
        history_.push_back(std::move(pair));
        if (int(history_.size()) > options_.window) history_.pop_front();
      }
      gradient_.swap(trial_gradient_);
    }
    stats->newton_trace.push_back(trace);
    if (below_rounding(-0.5 * slope, noise, accepted, stats->residual_history)) {  // as NewtonSolver
      stats->converged = true;
      stats->stop_reason = StopReason::Rounding;
      return;
    }
    if (iterations == 0 && stats->residual < stop) {  // a fixed count runs whole (or to rounding)
      stats->converged = true;
      stats->stop_reason = StopReason::Tolerance;
      return;
    }
    if (!accepted) {
      if (history_.empty()) {  // no decrease along -H0^{-1} g either
        stats->stop_reason = StopReason::LineSearch;
        return;
      }
      history_.clear();  // the history misled the direction: restart from H0
    }
  }
  // A fixed count is what was asked for: not a failure (the residual says how close it came).
  stats->stop_reason = iterations > 0 ? StopReason::Fixed : StopReason::Cap;
  stats->converged = iterations > 0;
}

}  // namespace impulse
