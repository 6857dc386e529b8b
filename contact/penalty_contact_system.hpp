#pragma once
// The ContactSystem of impulse: penalty contact and lagged friction against a
// list of colliders (contact/contact_energies.hpp), for both the implicit-Euler
// potential and the neural steppers' momentum step.
#include "contact/contact_energies.hpp"
#include "sim/contact_system.hpp"

namespace impulse {

class PenaltyContactSystem final : public ContactSystem {
 public:
  PenaltyContactSystem(ColliderList colliders, const ContactParameters& params)
      : colliders_(std::move(colliders)), params_(params) {}

  int collider_count() const override { return static_cast<int>(colliders_.size()); }
  const ColliderList& colliders() const { return colliders_; }
  const ContactParameters& parameters() const { return params_; }

  std::vector<std::unique_ptr<StepTerm>> make_step_terms(const Model& model) const override;
  std::unique_ptr<MomentumStepContact> make_momentum_step_contact(const Model& model) const override;
  ContactStats statistics(const Positions& x, double t) const override;

 private:
  ColliderList colliders_;
  ContactParameters params_;
};

}  // namespace impulse
