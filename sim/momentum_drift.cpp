#include "sim/momentum_drift.hpp"

#include "sim/diagnostics.hpp"

namespace impulse {

MomentumDriftTracker::MomentumDriftTracker(const Model& model, const State& initial,
                                           bool exchanges_momentum)
    : model_(model), t0_(initial.t) {
  const int n = model.vertex_count();
  const Vec3 c = center_of_mass(model.masses(), model.rest_positions(), 0, n);
  const double R = (model.rest_positions().rowwise() - c.transpose()).rowwise().norm().maxCoeff();
  const double M = model.total_mass();
  drift_.applicable = !exchanges_momentum;
  drift_.linear_scale = M * R / model.dt();
  drift_.angular_scale = M * R * R / model.dt();
  p0_ = linear_momentum(model.masses(), initial.v, 0, n);
  L0_ = angular_momentum(model.masses(), initial.x, initial.v,
                         center_of_mass(model.masses(), initial.x, 0, n), 0, n);
}

void MomentumDriftTracker::add(const State& s) {
  const int n = model_.vertex_count();
  const Vec3 expected_p = p0_ + (s.t - t0_) * model_.total_mass() * model_.gravity();
  const Vec3 p = linear_momentum(model_.masses(), s.v, 0, n);
  const Vec3 L = angular_momentum(model_.masses(), s.x, s.v, center_of_mass(model_.masses(), s.x, 0, n),
                                  0, n);
  drift_.max_linear_abs = std::max(drift_.max_linear_abs, (p - expected_p).norm());
  drift_.max_angular_abs = std::max(drift_.max_angular_abs, (L - L0_).norm());
}

}  // namespace impulse
