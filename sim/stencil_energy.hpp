#pragma once
// StencilEnergy<N>: an Energy over stencils of N vertices. A derived class
// implements the three per-stencil functions on fixed-size vectors; this class
// gathers the stencil's coordinates and runs them in parallel (TBB). Each stencil
// writes only its own slot of the output buffers, so results do not depend on
// the thread count.
#include <array>

#include <tbb/parallel_for.h>

#include "sim/energy.hpp"

namespace impulse {

template <int N>
class StencilEnergy : public Energy {
 public:
  static constexpr int kDofs = 3 * N;
  using LocalVector = Eigen::Matrix<double, kDofs, 1>;
  using LocalMatrix = Eigen::Matrix<double, kDofs, kDofs>;
  using Stencil = std::array<int, N>;

  int stencil_size() const final { return N; }
  int stencil_count() const final { return static_cast<int>(stencils_.size()); }
  const int* stencil_vertices(int s) const final { return stencils_[s].data(); }
  const std::vector<Stencil>& stencils() const { return stencils_; }

  /// Energy of stencil s at local coordinates xs (3N: x of vertex 0, then 1, ...).
  virtual double local_value(int s, const LocalVector& xs) const = 0;
  /// Gradient of local_value (3N).
  virtual LocalVector local_gradient(int s, const LocalVector& xs) const = 0;
  /// local_value and local_gradient together (*gradient: 3N); a derived class
  /// overrides it where the two share work.
  virtual double local_value_and_gradient(int s, const LocalVector& xs, LocalVector* gradient) const {
    *gradient = local_gradient(s, xs);
    return local_value(s, xs);
  }
  /// Hessian of local_value (3N by 3N), projected to SPD when asked.
  virtual LocalMatrix local_hessian(int s, const LocalVector& xs, bool project_spd) const = 0;

  LocalVector gather(const Positions& x, int s) const {
    LocalVector xs;
    for (int i = 0; i < N; ++i) xs.template segment<3>(3 * i) = x.row(stencils_[s][i]).transpose();
    return xs;
  }

  void evaluate_values(const Positions& x, double* values) const override {
    tbb::parallel_for(0, stencil_count(), [&](int s) { values[s] = local_value(s, gather(x, s)); });
  }

  void evaluate_values_and_slopes(const Positions& x, const Positions& d, double* values,
                                  double* slopes) const override {
    tbb::parallel_for(0, stencil_count(), [&](int s) {
      LocalVector gradient;
      values[s] = local_value_and_gradient(s, gather(x, s), &gradient);
      slopes[s] = gradient.dot(gather(d, s));
    });
  }
  /// One gather of each stencil's x and d for both points: the line search's
  /// first two evaluations had a parallel pass, a gather and a full x + alpha d
  /// each.
  void evaluate_values_and_slopes_at_both_ends(const Positions& x, const Positions& d, double* values0,
                                               double* slopes0, double* values1,
                                               double* slopes1) const override {
    tbb::parallel_for(0, stencil_count(), [&](int s) {
      const LocalVector xs = gather(x, s), ds = gather(d, s);
      LocalVector gradient;
      values0[s] = local_value_and_gradient(s, xs, &gradient);
      slopes0[s] = gradient.dot(ds);
      values1[s] = local_value_and_gradient(s, xs + ds, &gradient);
      slopes1[s] = gradient.dot(ds);
    });
  }
  void evaluate_derivatives(const Positions& x, bool project_spd, double* gradients,
                            double* hessians) const override {
    tbb::parallel_for(0, stencil_count(), [&](int s) {
      const LocalVector xs = gather(x, s);
      Eigen::Map<LocalVector>(gradients + size_t(s) * kDofs) = local_gradient(s, xs);
      if (hessians)
        Eigen::Map<LocalMatrix>(hessians + size_t(s) * kDofs * kDofs) =
            local_hessian(s, xs, project_spd);
    });
  }

 protected:
  std::vector<Stencil> stencils_;
};

}  // namespace impulse
