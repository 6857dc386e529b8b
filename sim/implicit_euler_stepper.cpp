#include "sim/implicit_euler_stepper.hpp"

#include "sim/momentum_step.hpp"

namespace impulse {

ImplicitEulerStepper::ImplicitEulerStepper(NewtonOptions options) : newton_(options) {}

Positions ImplicitEulerStepper::momentum_step(const Model& model, const State& state) {
  return free_momentum_step(model, state);
}

void ImplicitEulerStepper::do_step(const Model& model, const State& state, State* next,
                                   StepStats* stats) {
  bool pattern_changed = false;
  if (bound_model_ != model.id() || step_ == nullptr) {
    step_ = std::make_unique<StepPotential>(model, model.dt());
    newton_.set_masses(model.masses());
    bound_model_ = model.id();
    pattern_changed = true;
  }
  const double dt = model.dt(), t_end = state.t + dt;
  pattern_changed = step_->update_pins(model, t_end) || pattern_changed;
  next->x = momentum_step(model, state);
  step_->begin_step(state, t_end, next->x);
  model.apply_pin_targets(t_end, &next->x);
  newton_.minimize(&step_->potential(), dt, model.characteristic_length(), pattern_changed, &next->x, stats);
  next->v = (next->x - state.x) / dt;
  next->t = t_end;
  stats->contact_impulse = step_->contact_impulse(next->x, dt);
}

}  // namespace impulse
