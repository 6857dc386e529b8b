#include "sim/inertia_energy.hpp"

namespace impulse {

InertiaEnergy::InertiaEnergy(const Eigen::VectorXd& masses, double dt)
    : scale_(masses / (dt * dt)), target_(Positions::Zero(masses.size(), 3)) {
  stencils_.resize(masses.size());
  for (int i = 0; i < masses.size(); ++i) stencils_[i] = {i};
}

}  // namespace impulse
