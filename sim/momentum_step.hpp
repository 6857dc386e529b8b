#pragma once
// The momentum step of the paper's eq. 8 as the neural steppers, ie-constrained
// and the training loss all use it: x_m = x_n + dt v_n + dt^2 g, pinned vertices
// at their prescribed positions at t + dt, and, when a contact resolver is given,
// contact resolved per vertex (sim/contact_system.hpp).
#include "sim/contact_system.hpp"
#include "sim/model.hpp"

namespace impulse {

/// x_n + dt v_n + dt^2 g (#V by 3), pins not applied (the inertia target of eq. 9).
Positions free_momentum_step(const Model& model, const State& start);

/// The momentum step with pins and (if `contact` is not null) contact.
Positions momentum_step(const Model& model, const State& start, MomentumStepContact* contact);

}  // namespace impulse
