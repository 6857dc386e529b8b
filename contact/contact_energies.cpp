#include "contact/contact_energies.hpp"

#include "sim/spd_projection.hpp"

namespace impulse {

double friction_f0(double y, double e) {
  return y < e ? -y * y * y / (3 * e * e) + y * y / e + e / 3 : y;
}
double friction_f1(double y, double e) { return y < e ? -y * y / (e * e) + 2 * y / e : 1.0; }

PenaltyContactEnergy::PenaltyContactEnergy(ColliderList colliders, const ContactParameters& p,
                                           const Eigen::VectorXd& masses)
    : colliders_(std::move(colliders)), params_(p), masses_(masses) {
  stencils_.resize(masses.size());
  for (int i = 0; i < masses.size(); ++i) stencils_[i] = {i};
}

double PenaltyContactEnergy::local_value(int s, const LocalVector& x) const {
  double e = 0.0;
  for (const auto& c : colliders_) {
    const double gap = params_.thickness - c->sample(x, t_).distance;
    if (gap > 0) e += 0.5 * masses_[s] * params_.stiffness * gap * gap;
  }
  return e;
}

PenaltyContactEnergy::LocalVector PenaltyContactEnergy::local_gradient(int s,
                                                                      const LocalVector& x) const {
  LocalVector g = LocalVector::Zero();
  for (const auto& c : colliders_) {
    const DistanceSample d = c->sample(x, t_);
    const double gap = params_.thickness - d.distance;
    if (gap > 0) g -= masses_[s] * params_.stiffness * gap * d.gradient;
  }
  return g;
}

PenaltyContactEnergy::LocalMatrix PenaltyContactEnergy::local_hessian(int s, const LocalVector& x,
                                                                     bool project_spd) const {
  LocalMatrix H = LocalMatrix::Zero();
  for (const auto& c : colliders_) {
    const DistanceSample d = c->sample(x, t_);
    const double gap = params_.thickness - d.distance;
    if (gap > 0)
      H += masses_[s] * params_.stiffness * (d.gradient * d.gradient.transpose() - gap * d.hessian);
  }
  return project_spd ? project_to_psd<3>(H) : H;
}

FrictionEnergy::FrictionEnergy(ColliderList colliders, const ContactParameters& p,
                               const Eigen::VectorXd& masses, double dt)
    : colliders_(std::move(colliders)), params_(p), masses_(masses),
      epsilon_(p.friction_velocity * dt), lagged_(masses.size()) {
  stencils_.resize(masses.size());
  for (int i = 0; i < masses.size(); ++i) stencils_[i] = {i};
}

void FrictionEnergy::lag(const Positions& x, double t0, double t1) {
  for (int i = 0; i < x.rows(); ++i) {
    lagged_[i].clear();
    const Vec3 p = x.row(i).transpose();
    for (const auto& c : colliders_) {
      if (!(c->friction() > 0)) continue;
      const DistanceSample d = c->sample(p, t0);
      const double gap = params_.thickness - d.distance;
      if (!(gap > 0) || !(d.gradient.norm() > 0)) continue;
      const Vec3 n = d.gradient.normalized();
      Lagged l;
      l.weight = c->friction() * masses_[i] * params_.stiffness * gap;
      l.tangent = Mat3::Identity() - n * n.transpose();
      l.anchor = c->motion().carry(p, t0, t1);
      lagged_[i].push_back(l);
    }
  }
}

double FrictionEnergy::local_value(int s, const LocalVector& x) const {
  double e = 0.0;
  for (const Lagged& l : lagged_[s]) e += l.weight * friction_f0((l.tangent * (x - l.anchor)).norm(), epsilon_);
  return e;
}

FrictionEnergy::LocalVector FrictionEnergy::local_gradient(int s, const LocalVector& x) const {
  LocalVector g = LocalVector::Zero();
  for (const Lagged& l : lagged_[s]) {
    const Vec3 u = l.tangent * (x - l.anchor);
    const double y = u.norm();
    // f1(y)/y, finite as y -> 0 (= 2/eps).
    const double f1_over_y = y < epsilon_ ? 2.0 / epsilon_ - y / (epsilon_ * epsilon_) : 1.0 / y;
    g += l.weight * f1_over_y * u;
  }
  return g;
}

FrictionEnergy::LocalMatrix FrictionEnergy::local_hessian(int s, const LocalVector& x,
                                                         bool project_spd) const {
  LocalMatrix H = LocalMatrix::Zero();
  for (const Lagged& l : lagged_[s]) {
    const Vec3 u = l.tangent * (x - l.anchor);
    const double y = u.norm();
    if (y < epsilon_) {
      // d/dy (f1/y) / y = -1/(eps^2 y): times u u^T gives -(y/eps^2) s s^T.
      H += l.weight * (2.0 / epsilon_ - y / (epsilon_ * epsilon_)) * l.tangent;
      if (y > 0) H -= l.weight / (epsilon_ * epsilon_ * y) * u * u.transpose();
    } else {
      H += l.weight / y * (l.tangent - u * u.transpose() / (y * y));
    }
  }
  return project_spd ? project_to_psd<3>(H) : H;
}

}  // namespace impulse
