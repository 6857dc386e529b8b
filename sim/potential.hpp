#pragma once
// The time-step potential as a sum of forms (PolyFEM habit):
//   Phi(x) = \sum_t E_t(x)
// over the free degrees of freedom (pinned vertices are removed from the
// unknowns, not held by springs). Evaluates the value, the reduced gradient and
// the upper triangle of the reduced Hessian in compressed-column form, ready for
// CHOLMOD. The sparsity pattern and a gather map (for every nonzero, the
// per-stencil Hessian entries that sum into it) are built once per set of free
// vertices; each evaluation then computes stencil Hessians in parallel and
// gathers them in parallel in a fixed order, so results are bitwise
// reproducible for any thread count.
#include <cstdint>
#include <vector>

#include "sim/energy.hpp"

namespace impulse {

/// Upper-triangular compressed-column sparsity pattern (row <= col).
struct UpperPattern {
  int n = 0;
  std::vector<int> col_ptr;  ///< n + 1
  std::vector<int> row_idx;  ///< nnz
  int nonzeros() const { return static_cast<int>(row_idx.size()); }
};

class Potential {
 public:
  /// terms: energies summed by the potential (not owned; they must outlive it).
  explicit Potential(std::vector<const Energy*> terms, int vertex_count);

  /// Sets the free vertices (pinned[v] != 0 removes v) and rebuilds the layout.
  void set_pinned(const std::vector<char>& pinned);
  const std::vector<char>& pinned() const { return pinned_; }
  /// Index of the first reduced DOF of vertex v, or -1 if pinned.
  int free_dof(int v) const { return free_dof_[v]; }
  int free_dof_count() const { return free_dofs_; }
  const UpperPattern& pattern() const { return pattern_; }
  const std::vector<const Energy*>& terms() const { return terms_; }

  double value(const Positions& x);
  /// A bound on the rounding error of value(x), from the last derivative
  /// evaluation, which must have been at x: each stencil value is computed from
  /// coordinates rounded to eps |x|, so it carries an error up to about
  /// |g_s|_1 eps max|x|, and the sum adds eps |Phi|:
  ///   noise = 4 eps (|Phi| + max|x| sum_s |g_s|_1).
  /// Differences of Phi below it are rounding, not descent (the small-strain
  /// energies lose their digits in C - I; docs/physics.md, "Stopping").
  double value_noise(const Positions& x, double phi) const;
  /// The reduced gradient (free_dof_count()) alone, without the Hessian.
  void gradient(const Positions& x, Eigen::VectorXd* gradient);
  /// Reduced gradient (free_dof_count()) and Hessian values on pattern().
  void gradient_and_hessian(const Positions& x, bool project_spd, Eigen::VectorXd* gradient,
                            std::vector<double>* hessian_values);
  /// x = x0 + alpha * dx on the free vertices (dx reduced); pinned ones keep x0.
  void apply_step(const Positions& x0, const Eigen::VectorXd& dx, double alpha,
                  Positions* x) const;
  /// Number of stencils inverted at x that were not inverted in `reference`.
  int newly_inverted(const Positions& x, const std::vector<std::vector<char>>& reference);
  /// The line searches' inversion guard (docs/physics.md, "The inversion
  /// guard"): true when `reference` (the marks of the state a step starts
  /// from) has no inverted stencil and x inverts one. From a state that is
  /// already tangled every trial passes, since there a step that turns one tet
  /// back pushes a neighbour through, and a guard on the others blocks every
  /// step (the Armadillo's network states stalled on it).
  bool steps_into_inversion(const Positions& x, const std::vector<std::vector<char>>& reference);
  /// Inverted-stencil marks of every term at x.
  void mark_inverted(const Positions& x, std::vector<std::vector<char>>* marks) const;

 private:
  void build_layout();
  /// Sums the per-stencil gradients in grads_ into the reduced gradient.
  void gather_gradient(Eigen::VectorXd* gradient) const;

  std::vector<const Energy*> terms_;
  int vertex_count_;
  std::vector<char> pinned_;
  std::vector<int> free_dof_;
  int free_dofs_ = 0;
  UpperPattern pattern_;
  std::vector<int64_t> gather_ptr_;  ///< nnz + 1
  std::vector<int64_t> gather_idx_;  ///< offsets into hess_
  std::vector<size_t> value_offset_, grad_offset_, hess_offset_;
  std::vector<double> values_, grads_, hess_;
  std::vector<std::vector<char>> inverted_scratch_;
};

}  // namespace impulse
