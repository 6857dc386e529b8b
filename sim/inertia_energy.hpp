#pragma once
// The inertia term of the implicit-Euler potential (paper eq. 9):
//   E = \frac{1}{2 \Delta t^2} \| x - x_m \|_M^2 = \sum_i \frac{m_i}{2 \Delta t^2} |x_i - x_{m,i}|^2
// around the momentum-step positions x_m, which the stepper sets each step.
#include "sim/stencil_energy.hpp"

namespace impulse {

class InertiaEnergy final : public StencilEnergy<1> {
 public:
  InertiaEnergy(const Eigen::VectorXd& masses, double dt);

  std::string name() const override { return "inertia"; }
  /// Sets the momentum-step positions x_m (#V by 3).
  void set_target(const Positions& momentum_step) { target_ = momentum_step; }
  const Positions& target() const { return target_; }

  double local_value(int s, const LocalVector& xs) const override {
    return 0.5 * scale_[s] * (xs - target_.row(s).transpose()).squaredNorm();
  }
  LocalVector local_gradient(int s, const LocalVector& xs) const override {
    return scale_[s] * (xs - target_.row(s).transpose());
  }
  LocalMatrix local_hessian(int s, const LocalVector&, bool) const override {
    return scale_[s] * LocalMatrix::Identity();
  }

 private:
  Eigen::VectorXd scale_;  ///< m_i / dt^2
  Positions target_;
};

}  // namespace impulse
