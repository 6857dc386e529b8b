#pragma once
// Momentum-restoring velocity projection (paper eqs. 21-26). Given velocities
// v (e.g. finite differences) at positions x of the vertices of one body, finds
// the smallest M-weighted change dv such that
//   sum_i m_i (v_i + dv_i)        = P_target      (linear momentum)
//   sum_i m_i x_i x (v_i + dv_i)  = L_target      (angular momentum about the origin)
// Lagrange: dv = -M^-1 C^T lambda with (C M^-1 C^T) lambda = C v - target, a 6x6
// solve, where row block 1 of C is [m_i I] and row block 2 is [m_i [x_i]_x].
#include "sim/types.hpp"

namespace impulse {

struct MomentumTarget {
  Vec3 linear = Vec3::Zero();   ///< kg m/s
  Vec3 angular = Vec3::Zero();  ///< kg m^2/s, about the origin
};

/// Linear and angular momentum (about the origin) of vertices [begin, end).
MomentumTarget momentum_about_origin(const Eigen::VectorXd& masses, const Positions& x,
                                     const Positions& v, int begin, int end);

/// Projects v[begin, end) in place onto the target momenta.
void project_velocities(const Eigen::VectorXd& masses, const Positions& x, int begin, int end,
                        const MomentumTarget& target, Positions* v);

}  // namespace impulse
