#pragma once
// The rest-state Hessian of the time-step potential,
//   H0 = M/dt^2 + H_elastic(rest),   pinned vertices removed,
// assembled on the reduced dofs of a Potential (upper triangle, ready for
// CHOLMOD). ie-qn factors it once per model and pin set as L-BFGS's initial
// Hessian (Liu, Bouaziz and Kavan 2017); the neural steppers' compliant
// contact solve uses its inverse as the body's linear response to contact
// forces (neural/contact_compliance.hpp).
#include <memory>
#include <vector>

#include "sim/inertia_energy.hpp"
#include "sim/potential.hpp"

namespace impulse {

class Model;

class RestStepHessian {
 public:
  explicit RestStepHessian(const Model& model);
  /// Assembles H0 of `model` (the one constructed with) with `pinned`
  /// removed: its values on pattern().
  const std::vector<double>& assemble(const Model& model, const std::vector<char>& pinned);
  const UpperPattern& pattern() const { return potential_->pattern(); }
  /// The reduced dofs' numbering (Potential::free_dof).
  const Potential& layout() const { return *potential_; }

 private:
  std::unique_ptr<InertiaEnergy> inertia_;  ///< its target is irrelevant to the Hessian
  std::unique_ptr<Potential> potential_;    ///< inertia + internal energies
  std::vector<double> values_;
};

}  // namespace impulse
