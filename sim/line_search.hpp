#pragma once
// Backtracking line search on the time-step potential, shared by NewtonSolver
// and QuasiNewtonSolver [Nocedal and Wright 2006, Alg. 3.1]: from alpha = 1,
// halve until Phi(x + alpha d) is finite, no stencil that was not inverted at x
// is inverted, and
//
//   Phi(x + alpha d) <= Phi(x) + c alpha g.d + noise          (Armijo, c = armijo)
//
// with `noise` the rounding error of Phi (Potential::value_noise): a change of
// Phi below it is not a measurable increase. Without that allowance the test
// accepts or rejects rounding near the optimum and the solve spends its cap
// on steps of 1e-10 m (docs/physics.md, "Stopping"); the same allowance is
// Hager and Zhang's approximate Armijo condition (SIAM J. Optim. 16(1), 2005).
#include <vector>

#include "sim/potential.hpp"

namespace impulse {

struct LineSearchResult {
  bool accepted = false;
  double alpha = 0.0;  ///< the step length accepted (0: none)
  double phi = 0.0;    ///< Phi at the accepted point
  int halvings = 0;
};

/// On acceptance *trial holds x + alpha d. `inverted_before` is scratch.
LineSearchResult backtracking_line_search(Potential* potential, const Positions& x, const Eigen::VectorXd& d,
                                          double phi, double slope, double noise, double armijo,
                                          int max_halvings, Positions* trial,
                                          std::vector<std::vector<char>>* inverted_before);

/// The stop for rounding: the model's decrease of this iteration's step is below
/// Phi's rounding (`noise`), and the step no longer shrinks (it is not below half
/// the previous one) or was not accepted. Until then the full steps go on, checked
/// only against a measurable increase: the gradient, unlike Phi, still has digits
/// there (Phi loses half of them: its changes are quadratic in the error).
bool below_rounding(double predicted_decrease, double noise, bool accepted,
                    const std::vector<double>& residual_history);

}  // namespace impulse
