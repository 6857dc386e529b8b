#pragma once
// Newton's method on a Potential [Nocedal and Wright 2006, ch. 3]: SPD-projected
// Hessian, CHOLMOD Cholesky, backtracking (Armijo) line search that rejects
// non-finite values and steps that invert elements not inverted at the start of
// the line search. Stops when ||dx||_inf / dt < tolerance * L (L the scene size,
// as in IPC [Li et al. 2020]) or at the iteration cap.
#include <chrono>

#include "sim/cholmod_solver.hpp"
#include "sim/potential.hpp"
#include "sim/stepper.hpp"

namespace impulse {

/// How element Hessians enter the Newton matrix.
enum class HessianProjection {
  Always,    ///< every element Hessian projected to SPD (robust; linear rate near
             ///< solutions where the exact Hessian has negative element modes)
  Never,     ///< exact Hessian (quadratic rate; fails where it is indefinite)
  Adaptive,  ///< projected until the Newton step has shrunk below adaptive_switch
             ///< times the first step of the solve, then exact while CHOLMOD
             ///< accepts the exact matrix as positive definite
  Shifted,   ///< exact Hessian plus lambda M/dt^2, lambda adapted from the ratio of
             ///< actual to predicted decrease (Levenberg-Marquardt, a trust region
             ///< in the mass metric): follows negative curvature (docs/physics.md)
};

struct NewtonOptions {
  double tolerance = 1e-5;   ///< on ||dx||_inf / (dt L), 1/s
  int max_iterations = 50;
  HessianProjection projection = HessianProjection::Adaptive;
  double adaptive_switch = 1e-2;
  double armijo = 1e-4;      ///< sufficient-decrease constant
  /// Adaptive: after this many projected iterations in a row that each shrink
  /// the step by less than half (a long descent through negative curvature,
  /// docs/physics.md), the rest of the solve runs in the Shifted mode.
  int stall_iterations = 5;
  int max_line_search = 40;  ///< halvings before giving up
  /// Wall seconds one solve may take (<= 0: no limit). Checked before each
  /// iteration after the first; past it the solve stops, not converged
  /// (StopReason::TimeLimit). compare gives its gap solves what is left of
  /// their budget this way.
  double time_limit_seconds = 0;
};

class NewtonSolver {
 public:
  explicit NewtonSolver(NewtonOptions options = {}) : options_(options) {}
  const NewtonOptions& options() const { return options_; }
  /// NewtonOptions::time_limit_seconds for the next solves.
  void set_time_limit(double seconds) { options_.time_limit_seconds = seconds; }

  /// Minimizes `potential` starting from *x (pinned vertices stay). dt and the
  /// scene size L scale the stopping test. Fills stats (iterations, residual,
  /// converged, times). Re-analyzes the pattern when `pattern_changed`.
  void minimize(Potential* potential, double dt, double scene_size, bool pattern_changed,
                Positions* x, StepStats* stats);
  /// Vertex masses (kg), the metric of the Shifted mode's shift lambda M/dt^2.
  void set_masses(const Eigen::VectorXd& masses) { masses_ = masses; }

 private:
  /// The Shifted mode's iterations first .. max_iterations - 1 from *x
  /// (potential value phi there).
  void minimize_shifted(Potential* potential, double dt, double stop, double phi, int first, Positions* x,
                        StepStats* stats);
  /// Chord steps from trial_ = x + direction_ (value *phi_trial) with the
  /// current factorization while they lower Phi; trial_, *phi_trial and
  /// direction_ (= trial_ - x) follow. Returns how many were taken.
  int chord_steps(Potential* potential, double* phi_trial);
  /// The Shifted mode's lambda after a step with actual-to-predicted decrease
  /// ratio rho (<= 0: rejected); *growth is the next rejection's factor.
  void update_shift(double rho, double* growth);
  /// Assembles and factorizes the Newton matrix at x; projects element
  /// Hessians as the mode and *use_exact say, and falls back to projection
  /// when the exact matrix is not positive definite. Returns the factorizations done (1 or 2).
  int assemble_and_factorize(Potential* potential, const Positions& x, bool* use_exact,
                             StepStats* stats);

  /// True (stats filled: converged, Tolerance, no iteration) where a bound on
  /// the first projected Newton step from x, from the gradient and the masses
  /// alone, is already below the stopping test `stop`; false otherwise, and in
  /// the Never mode or without masses (set_masses), where no such bound holds.
  bool converged_at_start(Potential* potential, double dt, double stop, const Positions& x, StepStats* stats);
  /// True (and the stop reason set) once this solve has done an iteration and
  /// run past its time limit.
  bool out_of_time(StepStats* stats) const;

  NewtonOptions options_;
  std::chrono::steady_clock::time_point started_;  ///< of the current solve
  CholmodSolver cholmod_;
  Eigen::VectorXd gradient_, direction_, rhs_, corrected_gradient_, correction_;
  std::vector<double> hessian_;
  Positions trial_, corrected_trial_;
  Eigen::VectorXd masses_;
  double shift_ = 0.0;  ///< the Shifted mode's lambda, carried from step to step
  std::vector<std::vector<char>> inverted_before_;
};

}  // namespace impulse
