#pragma once
// The contact terms of the implicit-Euler potential, one stencil per vertex.
//
// Penalty [the C1 penalty; cf. IPC's barrier, Li et al. 2020]:
//   E_i = \sum_c \frac{m_i \kappa}{2} (\hat d - d_c(x_i))^2  for d_c < \hat d, else 0,
// with \kappa the stiffness per unit mass (1/s^2) and \hat d the contact
// thickness (m). C1 in x, with Hessian m \kappa (\nabla d \nabla d^T - (\hat d - d) \nabla^2 d).
//
// Lagged Coulomb friction with IPC's smooth mollifier [Li et al. 2020, sec. 5]:
//   D_i = \sum_c \mu_c \lambda_c f_0(\| T_c (x_i - a_c) \|),
// with, from the start of the step, the normal force \lambda_c = m \kappa (\hat d - d_c),
// the tangent projector T_c = I - n n^T, and a_c the start position carried by
// the collider's motion to the end of the step (so a moving collider drags).
//   f_0(y) = -y^3/(3 \epsilon^2) + y^2/\epsilon + \epsilon/3 for y < \epsilon, y otherwise,
// \epsilon = \epsilon_v dt. The friction force magnitude never exceeds \mu \lambda.
#include <memory>
#include <vector>

#include "contact/collider.hpp"
#include "sim/stencil_energy.hpp"

namespace impulse {

struct ContactParameters {
  double stiffness = 1e5;           ///< kappa, per unit mass (1/s^2)
  double thickness = 0.005;         ///< d_hat (m)
  double friction_velocity = 1e-3;  ///< epsilon_v (m/s): below it friction is static-like
};

using ColliderList = std::vector<std::shared_ptr<const Collider>>;

class PenaltyContactEnergy final : public StencilEnergy<1> {
 public:
  PenaltyContactEnergy(ColliderList colliders, const ContactParameters& p,
                       const Eigen::VectorXd& masses);
  std::string name() const override { return "contact"; }
  /// Collider poses are those at time t.
  void set_time(double t) { t_ = t; }
  double local_value(int s, const LocalVector& x) const override;
  LocalVector local_gradient(int s, const LocalVector& x) const override;
  LocalMatrix local_hessian(int s, const LocalVector& x, bool project_spd) const override;

 private:
  ColliderList colliders_;
  ContactParameters params_;
  Eigen::VectorXd masses_;
  double t_ = 0.0;
};

class FrictionEnergy final : public StencilEnergy<1> {
 public:
  struct Lagged {
    double weight = 0.0;  ///< mu * lambda (N)
    Mat3 tangent = Mat3::Zero();
    Vec3 anchor = Vec3::Zero();
  };
  FrictionEnergy(ColliderList colliders, const ContactParameters& p, const Eigen::VectorXd& masses,
                 double dt);
  std::string name() const override { return "friction"; }
  /// Lags normal forces and tangent frames at the step's start (x at t0) and
  /// carries anchors to t1.
  void lag(const Positions& x, double t0, double t1);
  double local_value(int s, const LocalVector& x) const override;
  LocalVector local_gradient(int s, const LocalVector& x) const override;
  LocalMatrix local_hessian(int s, const LocalVector& x, bool project_spd) const override;

 private:
  ColliderList colliders_;
  ContactParameters params_;
  Eigen::VectorXd masses_;
  double epsilon_;
  std::vector<std::vector<Lagged>> lagged_;  ///< per vertex, active contacts
};

/// The mollifier f0 of IPC friction and its derivative.
double friction_f0(double y, double epsilon);
double friction_f1(double y, double epsilon);

}  // namespace impulse
