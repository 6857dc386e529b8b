#include "sim/quasi_newton_stepper.hpp"

#include "sim/contact_system.hpp"
#include "sim/momentum_step.hpp"

namespace impulse {

QuasiNewtonStepper::QuasiNewtonStepper(QuasiNewtonOptions options) : solver_(options) {}
QuasiNewtonStepper::~QuasiNewtonStepper() = default;

void QuasiNewtonStepper::bind(const Model& model) {
  inertia_ = std::make_unique<InertiaEnergy>(model.masses(), model.dt());
  std::vector<const Energy*> terms{inertia_.get()};
  for (const EnergyPtr& e : model.internal_energies()) terms.push_back(e.get());
  rest_potential_ = std::make_unique<Potential>(terms, model.vertex_count());
  step_terms_.clear();
  if (model.contact()) step_terms_ = model.contact()->make_step_terms(model);
  for (const auto& t : step_terms_) terms.push_back(&t->energy());
  potential_ = std::make_unique<Potential>(terms, model.vertex_count());
  factored_ = false;
  bound_model_ = &model;
}

void QuasiNewtonStepper::update_pins(const Model& model, double t_end, StepStats* stats) {
  const std::vector<char> pinned = model.pinned_mask(t_end);
  if (factored_ && pinned == potential_->pinned()) return;
  potential_->set_pinned(pinned);
  rest_potential_->set_pinned(pinned);
  // H0 = M/dt^2 + H_elastic(rest): the inertia Hessian does not depend on its target.
  inertia_->set_target(model.rest_positions());
  Eigen::VectorXd unused_gradient;
  std::vector<double> values;
  rest_potential_->gradient_and_hessian(model.rest_positions(), true, &unused_gradient, &values);
  solver_.factor_initial_hessian(rest_potential_->pattern(), values, stats);
  factored_ = true;
}

void QuasiNewtonStepper::refine(const Model& model, const State& state, int iterations, Positions* x,
                                StepStats* stats) {
  if (bound_model_ != &model || potential_ == nullptr) bind(model);
  const double t_end = state.t + model.dt();
  update_pins(model, t_end, stats);
  inertia_->set_target(free_momentum_step(model, state));
  for (const auto& t : step_terms_) t->begin_step(state, t_end);
  model.apply_pin_targets(t_end, x);
  solver_.minimize(potential_.get(), model.dt(), model.characteristic_length(), iterations, x, stats);
}

void QuasiNewtonStepper::do_step(const Model& model, const State& state, State* next, StepStats* stats) {
  const double dt = model.dt();
  next->x = free_momentum_step(model, state);
  refine(model, state, solver_.options().iterations, &next->x, stats);
  next->v = (next->x - state.x) / dt;
  next->t = state.t + dt;
  stats->contact_impulse = net_step_term_impulse(step_terms_, next->x, dt);
}

}  // namespace impulse
