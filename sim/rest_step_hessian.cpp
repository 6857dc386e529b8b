#include "sim/rest_step_hessian.hpp"

#include "sim/model.hpp"

namespace impulse {

RestStepHessian::RestStepHessian(const Model& model) {
  inertia_ = std::make_unique<InertiaEnergy>(model.masses(), model.dt());
  inertia_->set_target(model.rest_positions());
  std::vector<const Energy*> terms{inertia_.get()};
  for (const EnergyPtr& e : model.internal_energies()) terms.push_back(e.get());
  potential_ = std::make_unique<Potential>(terms, model.vertex_count());
}

const std::vector<double>& RestStepHessian::assemble(const Model& model, const std::vector<char>& pinned) {
  potential_->set_pinned(pinned);
  Eigen::VectorXd unused_gradient;
  potential_->gradient_and_hessian(model.rest_positions(), true, &unused_gradient, &values_);
  return values_;
}

}  // namespace impulse
