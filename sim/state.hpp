#pragma once
// The mutable simulation state (MuJoCo habit: an immutable Model, a mutable State).
#include "sim/types.hpp"

namespace impulse {

struct State {
  double t = 0.0;   ///< time (s)
  Positions x;      ///< #V by 3 positions (m)
  Positions v;      ///< #V by 3 velocities (m/s)
};

}  // namespace impulse
