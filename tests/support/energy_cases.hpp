#pragma once
// Every energy of sim/, instantiated on a small mesh, for the generic
// derivative and invariance tests (PolyFEM habit: one checker over all forms).
#include <functional>
#include <string>
#include <vector>

#include "sim/energy.hpp"

namespace impulse::testing {

struct EnergyCase {
  std::string name;
  Positions rest;
  EnergyPtr energy;
  bool internal;  ///< internal (rigid-motion invariant, zero at rest) energy
};

std::vector<EnergyCase> all_energy_cases();

/// A random deformed state of `rest`: an affine stretch or compression with
/// factor `scale` (1.5 stretched, 0.6 compressed), a random rotation, and a
/// random perturbation of relative size `noise`.
Positions deformed_state(const Positions& rest, unsigned seed, double scale, double noise);

}  // namespace impulse::testing
