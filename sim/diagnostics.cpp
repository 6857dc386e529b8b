#include "sim/diagnostics.hpp"

#include <cmath>

namespace impulse {

Vec3 linear_momentum(const Eigen::VectorXd& masses, const Positions& v, int begin, int end) {
  Vec3 p = Vec3::Zero();
  for (int i = begin; i < end; ++i) p += masses[i] * v.row(i).transpose();
  return p;
}

Vec3 angular_momentum(const Eigen::VectorXd& masses, const Positions& x, const Positions& v,
                      const Vec3& c, int begin, int end) {
  Vec3 L = Vec3::Zero();
  for (int i = begin; i < end; ++i)
    L += masses[i] * (x.row(i).transpose() - c).cross(v.row(i).transpose());
  return L;
}

Vec3 center_of_mass(const Eigen::VectorXd& masses, const Positions& x, int begin, int end) {
  Vec3 c = Vec3::Zero();
  double m = 0.0;
  for (int i = begin; i < end; ++i) {
    c += masses[i] * x.row(i).transpose();
    m += masses[i];
  }
  return c / m;
}

Diagnostics compute_diagnostics(const Model& model, const State& state) {
  const Eigen::VectorXd& m = model.masses();
  const int n = model.vertex_count();
  Diagnostics d;
  d.t = state.t;
  d.center_of_mass = center_of_mass(m, state.x, 0, n);
  d.linear_momentum = linear_momentum(m, state.v, 0, n);
  d.angular_momentum = angular_momentum(m, state.x, state.v, d.center_of_mass, 0, n);
  d.kinetic = 0.5 * (m.array() * state.v.rowwise().squaredNorm().array()).sum();
  d.elastic = model.elastic_energy(state.x);
  d.gravitational = -(m.array() * (state.x * model.gravity()).array()).sum();
  return d;
}

double position_rms(const Positions& a, const Positions& b) {
  return std::sqrt((a - b).rowwise().squaredNorm().mean());
}

}  // namespace impulse
