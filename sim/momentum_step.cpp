#include "sim/momentum_step.hpp"

namespace impulse {

Positions free_momentum_step(const Model& model, const State& s) {
  const double dt = model.dt();
  Positions x = s.x + dt * s.v;
  x.rowwise() += (dt * dt * model.gravity()).transpose();
  return x;
}

Positions momentum_step(const Model& model, const State& s, MomentumStepContact* contact) {
  const double t_end = s.t + model.dt();
  Positions x = free_momentum_step(model, s);
  model.apply_pin_targets(t_end, &x);
  if (contact) contact->project(s, t_end, model.pinned_mask(t_end), &x);
  return x;
}

}  // namespace impulse
