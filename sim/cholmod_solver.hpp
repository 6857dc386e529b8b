#pragma once
// Sparse Cholesky through CHOLMOD's supernodal factorization [Chen et al.
// 2008]. The symbolic analysis (fill-reducing ordering and supernode structure)
// is done once per sparsity pattern and reused for every numeric factorization
// of the same pattern (every Newton iteration of every step until pins change).
#include <memory>

#include <Eigen/Core>

#include "sim/potential.hpp"

namespace impulse {

class CholmodSolver {
 public:
  CholmodSolver();
  ~CholmodSolver();
  CholmodSolver(const CholmodSolver&) = delete;
  CholmodSolver& operator=(const CholmodSolver&) = delete;

  /// Symbolic analysis of the symmetric matrix whose upper triangle is `pattern`.
  void analyze(const UpperPattern& pattern);
  bool analyzed() const;
  /// Numeric factorization with values on the analyzed pattern. Returns false if
  /// the matrix is not positive definite.
  bool factorize(const std::vector<double>& values);
  /// Solves A x = b with the last factorization.
  void solve(const Eigen::VectorXd& b, Eigen::VectorXd* x);
  /// Nonzeros of the factor L (after factorize).
  double factor_nonzeros() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace impulse
