#pragma once
// The eq. 9 step potential of one model, as the implicit steppers (`ie`,
// `ie-qn`, `midpoint`) build it: the inertia term at a time scale (dt for
// implicit Euler, dt/2 for the midpoint rule), the model's internal energies,
// and the contact and friction terms refreshed each step; the free vertices
// follow the pins at the end of each step.
#include <memory>
#include <vector>

#include "sim/contact_system.hpp"
#include "sim/inertia_energy.hpp"
#include "sim/potential.hpp"

namespace impulse {

class Model;

class StepPotential {
 public:
  /// inertia_dt: the h of the inertia term m/(2 h^2) |x - target|^2.
  StepPotential(const Model& model, double inertia_dt);

  /// Frees the vertices not pinned at t_end; true when that changed the set
  /// (the sparsity pattern then changed too).
  bool update_pins(const Model& model, double t_end);
  /// The step from `start`: the inertia target, and the contact terms' state.
  void begin_step(const State& start, double t_end, const Positions& inertia_target);

  Potential& potential() { return *potential_; }
  const std::vector<char>& pinned() const { return potential_->pinned(); }
  /// |net contact + friction force at x| dt (N s).
  double contact_impulse(const Positions& x, double dt) const { return net_step_term_impulse(step_terms_, x, dt); }

 private:
  std::unique_ptr<InertiaEnergy> inertia_;
  std::vector<std::unique_ptr<StepTerm>> step_terms_;
  std::unique_ptr<Potential> potential_;
};

}  // namespace impulse
