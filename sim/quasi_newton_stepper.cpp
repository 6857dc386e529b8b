#include "sim/quasi_newton_stepper.hpp"

#include "sim/momentum_step.hpp"

namespace impulse {

QuasiNewtonStepper::QuasiNewtonStepper(QuasiNewtonOptions options) : solver_(options) {}

void QuasiNewtonStepper::bind(const Model& model) {
  step_ = std::make_unique<StepPotential>(model, model.dt());
  rest_inertia_ = std::make_unique<InertiaEnergy>(model.masses(), model.dt());
  rest_inertia_->set_target(model.rest_positions());
  std::vector<const Energy*> terms{rest_inertia_.get()};
  for (const EnergyPtr& e : model.internal_energies()) terms.push_back(e.get());
  rest_potential_ = std::make_unique<Potential>(terms, model.vertex_count());
  factored_ = false;
  bound_model_ = model.id();
}

void QuasiNewtonStepper::update_pins(const Model& model, double t_end, StepStats* stats) {
  if (!step_->update_pins(model, t_end) && factored_) return;
  rest_potential_->set_pinned(step_->pinned());
  // H0 = M/dt^2 + H_elastic(rest), the free dofs numbered as in the step potential.
  Eigen::VectorXd unused_gradient;
  std::vector<double> values;
  rest_potential_->gradient_and_hessian(model.rest_positions(), true, &unused_gradient, &values);
  solver_.factor_initial_hessian(rest_potential_->pattern(), values, stats);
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
