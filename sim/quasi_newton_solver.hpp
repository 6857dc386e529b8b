#pragma once
// L-BFGS on the time-step potential with a prefactored initial Hessian, after
// Liu, Bouaziz and Kavan 2017, "Quasi-Newton Methods for Real-time Simulation of
// Hyperelastic Materials" (ACM TOG 36(3)), Algorithm 1:
//
//   H0 = M/dt^2 + H_elastic(rest), pins removed     (CHOLMOD, factored once)
//   d  = -H g by the two-loop recursion [Nocedal and Wright 2006, Alg. 7.4]
//        over the last `window` pairs s_k = x_{k+1} - x_k, y_k = g_{k+1} - g_k,
//        with H0^{-1} as the innermost product
//   x  <- x + alpha d, alpha by backtracking (Armijo) as NewtonSolver's line search
//
// The rest-state Hessian is a constant: it is assembled and factored once per
// model and set of pinned vertices, and each iteration costs one gradient, two
// triangular solves and 4 window dot products, against Newton's assembly and
// numeric factorization. Contact and friction enter the gradient but not H0
// (their per-vertex curvature comes and goes with the contact set).
//
// Linear momentum: Phi's elastic part is translation invariant, so with H0 T =
// M T / dt^2 for a rigid translation T, every direction keeps T^T M (x - x_m) = 0:
// without pins and contact the step conserves linear momentum exactly, as IE's
// optimum does (docs/physics.md).
#include <deque>

#include "sim/cholmod_solver.hpp"
#include "sim/potential.hpp"
#include "sim/stepper.hpp"

namespace impulse {

struct QuasiNewtonOptions {
  /// Fixed iterations per step (the real-time use); 0: iterate to `tolerance`.
  int iterations = 0;
  double tolerance = 1e-5;    ///< on ||d||_inf / (dt L), 1/s, as NewtonOptions::tolerance
  int max_iterations = 1000;  ///< the cap when iterating to the tolerance
  int window = 5;             ///< L-BFGS history pairs
  double armijo = 1e-4;       ///< sufficient-decrease constant
  int max_line_search = 40;   ///< halvings before giving up
};

class QuasiNewtonSolver {
 public:
  explicit QuasiNewtonSolver(QuasiNewtonOptions options = {}) : options_(options) {}
  const QuasiNewtonOptions& options() const { return options_; }

  /// Analyzes and factors the initial Hessian H0 (upper triangle on `pattern`,
  /// the reduced dofs of the potential minimize() will be given). Throws
  /// SimulationError when H0 is not positive definite.
  void factor_initial_hessian(const UpperPattern& pattern, const std::vector<double>& values, StepStats* stats);
  bool has_initial_hessian() const { return cholmod_.analyzed(); }

  /// Runs `iterations` L-BFGS iterations on `potential` from *x (pinned vertices
  /// stay; fewer only when the step reaches Phi's rounding), or, with
  /// iterations = 0, runs to the tolerance or the cap. dt and the scene size L
  /// scale the stopping test. The history starts empty.
  void minimize(Potential* potential, double dt, double scene_size, int iterations, Positions* x,
                StepStats* stats);

 private:
  /// d = -H g by the two-loop recursion over history_.
  void two_loop_direction(const Eigen::VectorXd& gradient, Eigen::VectorXd* direction);

  struct Pair {
    Eigen::VectorXd s, y;
    double rho;  ///< 1 / (y . s)
  };
  QuasiNewtonOptions options_;
  CholmodSolver cholmod_;
  std::deque<Pair> history_;
  Eigen::VectorXd gradient_, trial_gradient_, direction_, alphas_;
  Positions trial_;
  std::vector<std::vector<char>> inverted_before_;
};

}  // namespace impulse
