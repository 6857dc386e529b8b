#pragma once
// Potential of a uniform acceleration field g (gravity, or the gravity-like
// forces of the pinned-cloth datasets): E = -\sum_i m_i g \cdot x_i.
// Linear in x, so its Hessian is zero. The implicit-Euler stepper folds the
// same force into the momentum step (x_m = x + dt v + dt^2 g); this term gives
// the gravitational energy of the diagnostics.
#include "sim/stencil_energy.hpp"

namespace impulse {

class GravityEnergy final : public StencilEnergy<1> {
 public:
  /// masses: #V lumped masses (kg); g: acceleration (m/s^2).
  GravityEnergy(const Eigen::VectorXd& masses, const Vec3& g);

  std::string name() const override { return "gravity"; }
  double local_value(int s, const LocalVector& xs) const override {
    return -masses_[s] * g_.dot(xs);
  }
  LocalVector local_gradient(int s, const LocalVector& xs) const override {
    return -masses_[s] * g_;
  }
  LocalMatrix local_hessian(int, const LocalVector&, bool) const override {
    return LocalMatrix::Zero();
  }

 private:
  Eigen::VectorXd masses_;
  Vec3 g_;
};

}  // namespace impulse
