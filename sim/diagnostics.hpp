#pragma once
// Per-step diagnostics (docs/design.md, Metrics): linear momentum P = sum m v,
// angular momentum L about the centre of mass, the centre of mass, kinetic,
// elastic and gravitational energy.
#include "sim/model.hpp"

namespace impulse {

struct Diagnostics {
  double t = 0.0;
  Vec3 linear_momentum = Vec3::Zero();   ///< kg m/s
  Vec3 angular_momentum = Vec3::Zero();  ///< kg m^2/s, about the centre of mass
  Vec3 center_of_mass = Vec3::Zero();    ///< m
  double kinetic = 0.0;                  ///< J
  double elastic = 0.0;                  ///< J
  double gravitational = 0.0;            ///< J, -sum m g.x (zero at the origin)
  double total_energy() const { return kinetic + elastic + gravitational; }
};

/// Diagnostics of the whole model.
Diagnostics compute_diagnostics(const Model& model, const State& state);

/// Linear momentum sum m v over vertices [begin, end).
Vec3 linear_momentum(const Eigen::VectorXd& masses, const Positions& v, int begin, int end);
/// Angular momentum sum m (x - c) x v over vertices [begin, end) about point c.
Vec3 angular_momentum(const Eigen::VectorXd& masses, const Positions& x, const Positions& v,
                      const Vec3& c, int begin, int end);
/// Centre of mass of vertices [begin, end).
Vec3 center_of_mass(const Eigen::VectorXd& masses, const Positions& x, int begin, int end);
/// Root mean square over vertices of |a_i - b_i| (m): sqrt(mean_i |a_i - b_i|^2).
double position_rms(const Positions& a, const Positions& b);

}  // namespace impulse
