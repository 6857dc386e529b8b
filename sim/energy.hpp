#pragma once
// A term of the time-step potential: a sum over fixed-size stencils (elements,
// hinges, vertices). IPC Toolkit habit: each concrete energy implements value,
// gradient and Hessian for one stencil; StencilEnergy<N> does the parallel
// evaluation over all stencils into per-stencil buffers; Potential sums and
// scatters them deterministically.
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Sparse>

#include "sim/types.hpp"

namespace impulse {

class Energy {
 public:
  virtual ~Energy() = default;

  /// Short name, e.g. "neo_hookean".
  virtual std::string name() const = 0;
  /// Vertices per stencil (N).
  virtual int stencil_size() const = 0;
  /// Number of stencils.
  virtual int stencil_count() const = 0;
  /// Global vertex indices of stencil s (stencil_size() entries).
  virtual const int* stencil_vertices(int s) const = 0;

  /// Per-stencil values, written to values[0 .. stencil_count()).
  virtual void evaluate_values(const Positions& x, double* values) const = 0;
  /// Per-stencil gradients (3N each) and, if hessians != nullptr, Hessians
  /// ((3N)^2 each, column-major), projected to SPD when project_spd is set.
  virtual void evaluate_derivatives(const Positions& x, bool project_spd, double* gradients,
                                    double* hessians) const = 0;

  /// Per-stencil values and slopes grad E_s(x) . d (d one row per vertex, as
  /// x), in one pass: what a line search along d needs (neural/network_line_search).
  virtual void evaluate_values_and_slopes(const Positions& x, const Positions& d, double* values,
                                          double* slopes) const = 0;
  /// The same at x (values0, slopes0) and at x + d (values1, slopes1), in one
  /// pass where the energy can: a line search's first two points. x + d is
  /// computed as x + 1.0 * d would be, so the numbers are bitwise those of two
  /// evaluate_values_and_slopes calls. The default makes those two calls.
  virtual void evaluate_values_and_slopes_at_both_ends(const Positions& x, const Positions& d, double* values0,
                                                       double* slopes0, double* values1, double* slopes1) const;

  /// Marks stencils that are inverted at x (only meaningful for volumetric
  /// elements; the default marks none).
  virtual void mark_inverted(const Positions& x, std::vector<char>* inverted) const {
    inverted->assign(stencil_count(), 0);
  }

  // ---- Convenience (tests, diagnostics): full-size results, not for hot loops.
  double value(const Positions& x) const;
  /// Gradient, 3#V.
  Eigen::VectorXd gradient(const Positions& x) const;
  /// Hessian, 3#V by 3#V (sparse, both triangles).
  Eigen::SparseMatrix<double> hessian(const Positions& x, bool project_spd) const;
};

using EnergyPtr = std::shared_ptr<const Energy>;

}  // namespace impulse
