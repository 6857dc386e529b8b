#include "sim/step_potential.hpp"

#include "sim/model.hpp"

namespace impulse {

StepPotential::StepPotential(const Model& model, double inertia_dt)
    : inertia_(std::make_unique<InertiaEnergy>(model.masses(), inertia_dt)) {
  std::vector<const Energy*> terms{inertia_.get()};
  for (const EnergyPtr& e : model.internal_energies()) terms.push_back(e.get());
  if (model.contact()) step_terms_ = model.contact()->make_step_terms(model);
  for (const auto& t : step_terms_) terms.push_back(&t->energy());
  potential_ = std::make_unique<Potential>(terms, model.vertex_count());
}

bool StepPotential::update_pins(const Model& model, double t_end) {
  const std::vector<char> pinned = model.pinned_mask(t_end);
  if (pinned == potential_->pinned()) return false;
  potential_->set_pinned(pinned);
  return true;
}

void StepPotential::begin_step(const State& start, double t_end, const Positions& inertia_target) {
  inertia_->set_target(inertia_target);
  for (const auto& t : step_terms_) t->begin_step(start, t_end);
}

}  // namespace impulse
