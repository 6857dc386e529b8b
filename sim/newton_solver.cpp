#include "sim/newton_solver.hpp"

#include <chrono>
#include <cmath>

#include "sim/line_search.hpp"

namespace impulse {
namespace {

using Clock = std::chrono::steady_clock;
/// Halvings tried along a Shifted-mode step rejected at full length.
constexpr int kRejectedStepHalvings = 1;
/// Chord steps tried after each Shifted-mode step (NewtonSolver::chord_steps).
constexpr int kChordSteps = 8;
/// The Shifted mode's shift (in units of M/dt^2) past which a solve is stalled,
/// as the factorization's own limit on the shift that makes H positive definite.
constexpr double kStalledShift = 1e8;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

/// Index in the upper-CSC value array of each diagonal entry.
std::vector<int> diagonal_entries(const UpperPattern& p) {
  std::vector<int> diagonal(p.n, -1);
  for (int j = 0; j < p.n; ++j)
    for (int k = p.col_ptr[j]; k < p.col_ptr[j + 1]; ++k)
      if (p.row_idx[k] == j) diagonal[j] = k;
  return diagonal;
}

/// d^T A d for the symmetric matrix whose upper triangle is (p, values).
double quadratic_form(const UpperPattern& p, const std::vector<double>& values, const Eigen::VectorXd& d) {
  double sum = 0.0;
  for (int j = 0; j < p.n; ++j)
    for (int k = p.col_ptr[j]; k < p.col_ptr[j + 1]; ++k) {
      const int i = p.row_idx[k];
      sum += (i == j ? 1.0 : 2.0) * values[k] * d[i] * d[j];
    }
  return sum;
}

/// Each free coordinate's vertex mass (kg), in the potential's reduced order:
/// the diagonal of M on the unknowns.
Eigen::VectorXd reduced_masses(const Potential& potential, const Eigen::VectorXd& masses) {
  Eigen::VectorXd m(potential.free_dof_count());
  for (int v = 0; v < int(masses.size()); ++v)
    if (potential.free_dof(v) >= 0) m.segment<3>(potential.free_dof(v)).setConstant(masses[v]);
  return m;
}

}  // namespace

int NewtonSolver::chord_steps(Potential* potential, double* phi_trial) {
  // Chord (simplified Newton) steps from the trial point with the factorization
  // already made: c = -K^{-1} g(x + d), K = H(x) + lambda M/dt^2, kept while they
  // lower Phi (Shamanskii's method: Kelley 2003, "Solving nonlinear equations with
  // Newton's method", sec. 1.10 and 2.6; Nocedal and Wright 2006, sec. 18.3, for
  // the same second-order correction in SQP). Where the valley a step follows is
  // curved (a sideways step along a buckling mode of a stiff membrane stretches it,
  // quadratically in the step) the first chord step takes back most of that
  // stretch: on the compressed sheets of tests/sim/test_reference_start_corpus.cpp
  // the solves went from 47 and 60 Newton iterations to 31 and 49 with one, 24 and
  // 40 with up to 8 (docs/physics.md, "Hard start states"). Each
  // costs a gradient, a back-solve and a value, against a factorization for a
  // Newton iteration.
  int taken = 0;
  for (; taken < kChordSteps; ++taken) {
    potential->gradient(trial_, &corrected_gradient_);
    rhs_ = -corrected_gradient_;
    cholmod_.solve(rhs_, &correction_);
    potential->apply_step(trial_, correction_, 1.0, &corrected_trial_);
    const double phi = potential->value(corrected_trial_);
    if (!(phi < *phi_trial) || potential->steps_into_inversion(corrected_trial_, inverted_before_)) break;
    trial_.swap(corrected_trial_);
    direction_ += correction_;
    *phi_trial = phi;
  }
  return taken;
}

void NewtonSolver::update_shift(double rho, double* growth) {
  // Nielsen's update (H. B. Nielsen, "Damping parameter in Marquardt's method",
  // IMM-REP-1999-05, DTU; Madsen, Nielsen and Tingleff 2004, eq. 3.16): an accepted
  // step scales lambda by max(1/3, 1 - (2 rho - 1)^3), smoothly from 1/3 at rho = 1
  // to 2 at rho = 0; each rejection in a row multiplies it by 2, 4, 8, ...
  if (rho > 0.0) {
    shift_ *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3));
    if (shift_ < 1e-6) shift_ = 0.0;
    *growth = 2.0;
  } else {
    shift_ = std::max(*growth * shift_, 1e-2);
    *growth *= 2.0;
  }
}

void NewtonSolver::minimize_shifted(Potential* potential, double dt, double stop, double phi, int first,
                                    Positions* x, StepStats* stats) {
  const UpperPattern& pattern = potential->pattern();
  const std::vector<int> diagonal = diagonal_entries(pattern);
  const Eigen::VectorXd metric = reduced_masses(*potential, masses_) / (dt * dt);
  std::vector<double> exact;
  bool moved = true;  // x changed since the last assembly (a rejected step keeps x, gradient and H)
  double growth = 2.0;  // the factor of the next rejection's shift increase
  double noise = 0.0;
  for (int it = first; it < options_.max_iterations; ++it) {
    if (out_of_time(stats)) return;
    auto t0 = Clock::now();
    if (moved) {
      potential->gradient_and_hessian(*x, false, &gradient_, &exact);
      noise = potential->value_noise(*x, phi);
    }
    stats->assembly_ms += ms_since(t0);
    t0 = Clock::now();
    NewtonIteration trace;
    for (;;) {  // the smallest tried shift that makes the matrix positive definite
      hessian_ = exact;
      for (int j = 0; j < pattern.n; ++j) hessian_[diagonal[j]] += shift_ * metric[j];
      ++trace.factorizations;
      if (cholmod_.factorize(hessian_)) break;
      shift_ = std::max(4.0 * shift_, 1e-2);
      if (shift_ > kStalledShift) throw SimulationError("Newton: no shift makes the Hessian positive definite");
    }
    stats->factorization_ms += ms_since(t0);
    t0 = Clock::now();
    rhs_ = -gradient_;
    cholmod_.solve(rhs_, &direction_);
    stats->solve_ms += ms_since(t0);
    stats->iterations = it + 1;

    // Ratio of the actual decrease to the quadratic model's (exact Hessian).
    t0 = Clock::now();
    const double predicted = -(gradient_.dot(direction_) + 0.5 * quadratic_form(pattern, exact, direction_));
    potential->mark_inverted(*x, &inverted_before_);
    potential->apply_step(*x, direction_, 1.0, &trial_);
    double phi_trial = potential->value(trial_);
    const bool valid = std::isfinite(phi_trial) && !potential->steps_into_inversion(trial_, inverted_before_);
    trace.step_inf = direction_.lpNorm<Eigen::Infinity>();  // the Newton step's, before any correction
    if (valid) trace.chord_steps = chord_steps(potential, &phi_trial);
    const double actual = phi - phi_trial;
    const double rho = valid && predicted > 0 ? actual / predicted : -1.0;
    stats->line_search_ms += ms_since(t0);

    trace.exact = shift_ == 0.0;
    trace.shift = shift_;
    trace.gradient_inf = gradient_.lpNorm<Eigen::Infinity>();
    // A predicted decrease below Phi's rounding cannot be checked: accept any
    // step that does not measurably increase Phi (and stop below, if unshifted).
    const bool unresolvable = predicted < noise;
    bool accepted = valid && (unresolvable ? actual > -noise : actual > 0.0);
    if (accepted) {
      x->swap(trial_);
      phi = phi_trial;
      trace.alpha = 1.0;
      trace.decrease = actual;
    }
    update_shift(accepted ? (unresolvable ? 1.0 : rho) : -1.0, &growth);
    const double slope = gradient_.dot(direction_);
    if (!accepted && slope < 0.0) {
      // Rejected at full length: before refactoring with the larger shift, try
      // the shorter steps along this direction (no factorization; a descent
      // direction, the shifted matrix being positive definite).
      const LineSearchResult ls = backtracking_line_search(potential, *x, direction_, phi, slope, noise, options_.armijo,
                                                           kRejectedStepHalvings + 1, &trial_, &inverted_before_);
      if (ls.accepted && ls.alpha < 1.0) {
        accepted = true;
        x->swap(trial_);
        trace.alpha = ls.alpha;
        trace.decrease = phi - ls.phi;
        trace.halvings = ls.halvings;
        phi = ls.phi;
      }
    }
    moved = accepted;
    stats->newton_trace.push_back(trace);
    stats->residual = trace.step_inf / dt;
    stats->residual_history.push_back(stats->residual);
    // A step shifted by lambda is 1/(1 + lambda) of the Newton step or less along
    // the inertia-dominated modes: only a nearly unshifted step tests convergence.
    // (Converged also when the model's decrease is lost in rounding.)
    if (trace.shift <= 1e-2 && (stats->residual < stop || unresolvable)) {
      stats->converged = true;
      stats->stop_reason = stats->residual < stop ? StopReason::Tolerance : StopReason::Rounding;
      return;
    }
    if (shift_ > kStalledShift) {
      // The next step at lambda M/dt^2 would be at most 1/lambda of the
      // inertia-scaled gradient step: no step from here makes measurable
      // progress (every longer one rejected: uphill, non-finite, or inverting
      // from an untangled state), so say so now rather than after the cap's
      // remaining iterations.
      stats->stop_reason = StopReason::Stalled;
      return;
    }
  }
  stats->stop_reason = StopReason::Cap;
}

void NewtonSolver::minimize(Potential* potential, double dt, double scene_size,
                            bool pattern_changed, Positions* x, StepStats* stats) {
  started_ = Clock::now();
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

  if (options_.projection == HessianProjection::Shifted) {
    minimize_shifted(potential, dt, stop, phi, 0, x, stats);
    return;
  }
  if (converged_at_start(potential, dt, stop, *x, stats)) return;
  bool use_exact = options_.projection == HessianProjection::Never;
  double first_residual = 0.0;
  int slow = 0;  // consecutive projected iterations that shrank the step by less than half
  for (int it = 0; it < options_.max_iterations; ++it) {
    if (out_of_time(stats)) return;
    const int factorizations = assemble_and_factorize(potential, *x, &use_exact, stats);
    auto t0 = Clock::now();
    rhs_ = -gradient_;
    cholmod_.solve(rhs_, &direction_);
    stats->solve_ms += ms_since(t0);
    stats->iterations = it + 1;

    const double slope = gradient_.dot(direction_);
    const double noise = potential->value_noise(*x, phi);
    NewtonIteration trace;
    trace.exact = use_exact;
    trace.shift = use_exact ? 0.0 : -1.0;
    trace.factorizations = factorizations;
    trace.gradient_inf = gradient_.lpNorm<Eigen::Infinity>();
    trace.step_inf = direction_.lpNorm<Eigen::Infinity>();

    t0 = Clock::now();
    const LineSearchResult ls = backtracking_line_search(potential, *x, direction_, phi, slope, noise,
                                                         options_.armijo, options_.max_line_search, &trial_,
                                                         &inverted_before_);
    stats->line_search_ms += ms_since(t0);
    trace.halvings = ls.halvings;
    stats->residual = trace.step_inf / dt;
    stats->residual_history.push_back(stats->residual);
    const bool accepted = ls.accepted;
    if (accepted) {
      x->swap(trial_);
      trace.alpha = ls.alpha;
      trace.decrease = phi - ls.phi;
      phi = ls.phi;
    }
    stats->newton_trace.push_back(trace);
    // The quadratic model's decrease -g.d/2 below Phi's rounding: as converged as
    // doubles can tell (docs/physics.md, "Stopping").
    if (below_rounding(-0.5 * slope, noise, accepted, stats->residual_history)) {
      stats->converged = true;
      stats->stop_reason = StopReason::Rounding;
      return;
    }
    if (stats->residual < stop) {
      stats->converged = true;
      stats->stop_reason = StopReason::Tolerance;
      return;
    }
    if (it == 0) first_residual = stats->residual;
    if (options_.projection != HessianProjection::Adaptive) {
      if (!accepted) {  // no decrease possible along the Newton direction
        stats->stop_reason = StopReason::LineSearch;
        return;
      }
      continue;
    }
    if (stats->residual < options_.adaptive_switch * first_residual) use_exact = true;
    const size_t k = stats->residual_history.size();
    // Counted on the matrix this iteration used: once the step is small, every
    // iteration tries the exact Hessian first, and one CHOLMOD rejects falls
    // back to projection (use_exact then reads true again at the next).
    slow = !trace.exact && k >= 2 && stats->residual_history[k - 1] > 0.5 * stats->residual_history[k - 2] ? slow + 1 : 0;
    if (!accepted || slow >= options_.stall_iterations) {  // stalled or blocked: follow the curvature
      minimize_shifted(potential, dt, stop, phi, it + 1, x, stats);
      return;
    }
  }
  stats->stop_reason = StopReason::Cap;
}

bool NewtonSolver::converged_at_start(Potential* potential, double dt, double stop, const Positions& x,
                                      StepStats* stats) {
  // With every element Hessian projected (Always, and Adaptive's first
  // iteration), the Newton matrix is H = M/dt^2 + K with K >= 0, so H >= M/dt^2
  // and the first Newton step d = -H^-1 g satisfies
  //   d^T M d / dt^2 <= d^T H d = g^T H^-1 g <= dt^2 g^T M^-1 g,
  // hence m_i d_i^2 <= d^T M d <= dt^4 g^T M^-1 g for every free coordinate and
  //   ||d||_inf / dt <= dt sqrt(g^T M^-1 g / min_i m_i).
  // Below the stopping test, the first iteration would stop at once: the start
  // (a body in free flight, whose momentum step is its rest shape moved
  // rigidly) is returned without assembling or factorizing the Hessian.
  if (options_.projection == HessianProjection::Never || masses_.size() == 0) return false;
  const auto t0 = Clock::now();
  potential->gradient(x, &gradient_);
  const Eigen::VectorXd m = reduced_masses(*potential, masses_);
  stats->assembly_ms += ms_since(t0);
  const double bound = dt * std::sqrt((gradient_.array().square() / m.array()).sum() / m.minCoeff());
  if (!(bound < stop)) return false;
  stats->converged = true;
  stats->stop_reason = StopReason::Tolerance;
  stats->residual = bound;
  return true;
}

bool NewtonSolver::out_of_time(StepStats* stats) const {
  if (options_.time_limit_seconds <= 0 || stats->iterations == 0 ||  // every solve gets one iteration
      std::chrono::duration<double>(Clock::now() - started_).count() <= options_.time_limit_seconds)
    return false;
  stats->stop_reason = StopReason::TimeLimit;
  return true;
}

int NewtonSolver::assemble_and_factorize(Potential* potential, const Positions& x,
                                         bool* use_exact, StepStats* stats) {
  auto t0 = Clock::now();
  potential->gradient_and_hessian(x, !*use_exact, &gradient_, &hessian_);
  stats->assembly_ms += ms_since(t0);

  t0 = Clock::now();
  bool ok = cholmod_.factorize(hessian_);
  stats->factorization_ms += ms_since(t0);
  if (ok) return 1;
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
  return 2;
}

}  // namespace impulse
