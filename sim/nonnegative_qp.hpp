#pragma once
// A small dense convex quadratic program with nonnegative unknowns,
//   min_f 1/2 f^T A f + q^T f   subject to f >= 0,   A symmetric positive definite,
// equivalently the linear complementarity problem
//   w = A f + q >= 0,  f >= 0,  f . w = 0.
// Solved exactly by the active-set method of Lawson and Hanson's NNLS ("Solving
// Least Squares Problems", 1974, ch. 23, Algorithm NNLS), with the normal
// equations A and -q in place of E^T E and E^T f: a free set grows by the most
// violated constraint, each inner step solves the free set's system by Cholesky
// and steps back to the first unknown that would turn negative. It ends after
// finitely many steps; the cap only guards against rounding cycles.
#include <Eigen/Core>

namespace impulse {

struct NonnegativeQpResult {
  Eigen::VectorXd f;
  int iterations = 0;  ///< free-set systems solved
  bool converged = false;
};

/// tolerance: on the complementarity, relative to |q|_inf (w_j >= -tol for f_j = 0).
NonnegativeQpResult solve_nonnegative_qp(const Eigen::MatrixXd& A, const Eigen::VectorXd& q,
                                         double tolerance = 1e-12);

}  // namespace impulse
