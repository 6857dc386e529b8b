#include "sim/nonnegative_qp.hpp"

#include <algorithm>

#include <Eigen/Cholesky>
#include <vector>

namespace impulse {
namespace {

/// z on the free set F: A_FF z_F = -q_F, zero elsewhere.
Eigen::VectorXd free_set_solution(const Eigen::MatrixXd& A, const Eigen::VectorXd& q,
                                  const std::vector<char>& free) {
  std::vector<int> index;
  for (int i = 0; i < int(free.size()); ++i)
    if (free[i]) index.push_back(i);
  const int k = int(index.size());
  Eigen::MatrixXd AFF(k, k);
  Eigen::VectorXd qF(k);
  for (int a = 0; a < k; ++a) {
    qF[a] = q[index[a]];
    for (int b = 0; b < k; ++b) AFF(a, b) = A(index[a], index[b]);
  }
  const Eigen::VectorXd zF = AFF.llt().solve(-qF);
  Eigen::VectorXd z = Eigen::VectorXd::Zero(q.size());
  for (int a = 0; a < k; ++a) z[index[a]] = zF[a];
  return z;
}

}  // namespace

NonnegativeQpResult solve_nonnegative_qp(const Eigen::MatrixXd& A, const Eigen::VectorXd& q,
                                         double tolerance) {
  const int n = int(q.size());
  NonnegativeQpResult r;
  r.f = Eigen::VectorXd::Zero(n);
  if (n == 0) {
    r.converged = true;
    return r;
  }
  const double tol = tolerance * std::max(q.lpNorm<Eigen::Infinity>(), 1e-300);
  std::vector<char> free(size_t(n), 0);
  const int cap = 10 * n + 10;
  while (r.iterations < cap) {
    // The most violated constraint among the fixed unknowns: the steepest descent -w.
    const Eigen::VectorXd w = A * r.f + q;
    int j = -1;
    for (int i = 0; i < n; ++i)
      if (!free[i] && w[i] < -tol && (j < 0 || w[i] < w[j])) j = i;
    if (j < 0) {
      r.converged = true;
      return r;
    }
    free[j] = 1;
    while (r.iterations < cap) {
      ++r.iterations;
      const Eigen::VectorXd z = free_set_solution(A, q, free);
      double alpha = 1.0;
      int blocking = -1;
      for (int i = 0; i < n; ++i)
        if (free[i] && z[i] <= 0.0) {
          const double a = r.f[i] / (r.f[i] - z[i]);
          if (blocking < 0 || a < alpha) alpha = a, blocking = i;
        }
      if (blocking < 0) {
        r.f = z;
        break;
      }
      r.f += alpha * (z - r.f);
      r.f[blocking] = 0.0;
      for (int i = 0; i < n; ++i)
        if (free[i] && r.f[i] <= 0.0) free[i] = 0, r.f[i] = 0.0;
    }
  }
  return r;
}

}  // namespace impulse
