#include "sim/quasi_newton_stepper.hpp"

#include "sim/momentum_step.hpp"

namespace impulse {

QuasiNewtonStepper::QuasiNewtonStepper(QuasiNewtonOptions options) : solver_(options) {}

void QuasiNewtonStepper::bind(const Model& model) {
  step_ = std::make_unique<StepPotential>(model, model.dt());
  rest_hessian_ = std::make_unique<RestStepHessian>(model);
  factored_ = false;
  bound_model_ = model.id();
}

void QuasiNewtonStepper::update_pins(const Model& model, double t_end, StepStats* stats) {
  if (!step_->update_pins(model, t_end) && factored_) return;
  // H0 = M/dt^2 + H_elastic(rest), the free dofs numbered as in the step potential.
  const std::vector<double>& values = rest_hessian_->assemble(model, step_->pinned());
  solver_.factor_initial_hessian(rest_hessian_->pattern(), values, stats);
  factored_ = true;
}

void QuasiNewtonStepper::refine(const Model& model, const State& state, int iterations, Positions* x,
                                StepStats* stats) {
  if (bound_model_ != model.id() || step_ == nullptr) bind(model);
  const double t_end = state.t + model.dt();
  update_pins(model, t_end, stats);
  step_->begin_step(state, t_end, free_momentum_step(model, state));
  model.apply_pin_targets(t_end, x);
  solver_.minimize(&step_->potential(), model.dt(), model.characteristic_length(), iterations, x, stats);
}

void QuasiNewtonStepper::do_step(const Model& model, const State& state, State* next, StepStats* stats) {
  const double dt = model.dt();
  next->x = free_momentum_step(model, state);
  refine(model, state, solver_.options().iterations, &next->x, stats);
  next->v = (next->x - state.x) / dt;
  next->t = state.t + dt;
  stats->contact_impulse = step_->contact_impulse(next->x, dt);
}

}  // namespace impulse
