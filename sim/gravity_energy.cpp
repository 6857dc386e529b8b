#include "sim/gravity_energy.hpp"

namespace impulse {

GravityEnergy::GravityEnergy(const Eigen::VectorXd& masses, const Vec3& g)
    : masses_(masses), g_(g) {
  stencils_.resize(masses.size());
  for (int i = 0; i < masses.size(); ++i) stencils_[i] = {i};
}

}  // namespace impulse
