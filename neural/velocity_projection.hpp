#pragma once
// Momentum-restoring velocity projection (paper eqs. 21-26). Given velocities
// v (e.g. finite differences) at positions x of the vertices of one body, finds
// the smallest M-weighted change dv such that
//   sum_i m_i (v_i + dv_i)        = P_target      (linear momentum)
//   sum_i m_i x_i x (v_i + dv_i)  = L_target      (angular momentum about the origin)
// Lagrange: dv = -M^-1 C^T lambda with (C M^-1 C^T) lambda = C v - target, a 6x6
// solve, where row block 1 of C is [m_i I] and row block 2 is [m_i [x_i]_x].
#include "sim/body_momentum.hpp"

namespace impulse {

/// Projects v[begin, end) in place onto the target momenta.
void project_velocities(const Eigen::VectorXd& masses, const Positions& x, int begin, int end,
                        const MomentumTarget& target, Positions* v);

}  // namespace impulse
