#include "sim/implicit_euler_stepper.hpp"

#include "sim/contact_system.hpp"
#include "sim/momentum_step.hpp"

namespace impulse {

ImplicitEulerStepper::ImplicitEulerStepper(NewtonOptions options) : newton_(options) {}

Positions ImplicitEulerStepper::momentum_step(const Model& model, const State& state) {
  return free_momentum_step(model, state);
}

void ImplicitEulerStepper::bind(const Model& model) {
  inertia_ = std::make_unique<InertiaEnergy>(model.masses(), model.dt());
  std::vector<const Energy*> terms{inertia_.get()};
  for (const EnergyPtr& e : model.internal_energies()) terms.push_back(e.get());
  step_terms_.clear();
  if (model.contact()) step_terms_ = model.contact()->make_step_terms(model);
  for (const auto& t : step_terms_) terms.push_back(&t->energy());
  potential_ = std::make_unique<Potential>(terms, model.vertex_count());
  newton_.set_masses(model.masses());
  bound_model_ = &model;
}

void ImplicitEulerStepper::do_step(const Model& model, const State& state, State* next,
                                   StepStats* stats) {
  bool pattern_changed = false;
  if (bound_model_ != &model || potential_ == nullptr) {
    bind(model);
    pattern_changed = true;
  }
  const double dt = model.dt(), t_end = state.t + dt;
  const std::vector<char> pinned = model.pinned_mask(t_end);
  if (pinned != potential_->pinned()) {
    potential_->set_pinned(pinned);
    pattern_changed = true;
  }

  inertia_->set_target(momentum_step(model, state));
  for (const auto& t : step_terms_) t->begin_step(state, t_end);
  next->x = inertia_->target();
  model.apply_pin_targets(t_end, &next->x);
  newton_.minimize(potential_.get(), dt, model.characteristic_length(), pattern_changed, &next->x,
                   stats);
  next->v = (next->x - state.x) / dt;
  next->t = t_end;
  stats->contact_impulse = net_step_term_impulse(step_terms_, next->x, dt);
}

}  // namespace impulse
