#pragma once
// Linear and angular momentum of a range of vertices (one body), about the
// origin: the quantities the velocity projection (paper eqs. 21-26) and the
// momentum-conserving optimum (ie-constrained) hold fixed.
//   P = sum_i m_i v_i,    L = sum_i m_i x_i x v_i
#include "sim/types.hpp"

namespace impulse {

struct MomentumTarget {
  Vec3 linear = Vec3::Zero();   ///< kg m/s
  Vec3 angular = Vec3::Zero();  ///< kg m^2/s, about the origin
};

/// P and L of vertices [begin, end) at positions x with velocities v.
MomentumTarget momentum_about_origin(const Eigen::VectorXd& masses, const Positions& x,
                                     const Positions& v, int begin, int end);

/// P and L of vertices [begin, end) at the end of the step x_start -> x_end of
/// length dt, with the step's velocities v = (x_end - x_start) / dt.
MomentumTarget step_momentum(const Eigen::VectorXd& masses, const Positions& x_start, const Positions& x_end,
                             double dt, int begin, int end);

}  // namespace impulse
