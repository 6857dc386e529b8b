#pragma once
// The dihedral angles of hinges, and optionally their gradients, eight at a
// time: the formulas of sim/dihedral_angle.hpp (theta = atan2((n_A x n_B).e /
// |e|, n_A.n_B), the closed-form gradient, the same degenerate-hinge test),
// evaluated lane-wise over eight hinges so that the compiler vectorizes them,
// with glibc's vector atan2 (libmvec: _ZGVeN8vv_atan2 on AVX-512 builds,
// _ZGVbN2vv_atan2 otherwise; both within 4 ulp). The network steppers'
// per-layer geometry (neural/features.hpp hinge_geometry) runs through it: on
// cloth_swing's 1.4k hinges the scalar loop, one libm atan2 per hinge, took
// most of each layer's input preparation (docs/performance.md, "The hinges in
// batches of eight").
//
// A batch is a fixed group of hinges (first, first + 8), so the results do not
// depend on the thread count; they differ from the scalar functions' in the
// last bits (another atan2, another evaluation order).
#include <array>

#include "sim/dihedral_angle.hpp"
#include "sim/types.hpp"

namespace impulse {

constexpr int kHingeBatch = 8;

/// Hinges [0, count) of `hinges` (count <= kHingeBatch) at positions x:
/// theta[k] and, unless gradient is null, gradient[k] (d theta / d(x0, x1, x2,
/// x3)); valid[k] false for a degenerate hinge, whose angle is left unset and
/// whose gradient is zero.
void hinge_angles_batch(const Positions& x, const std::array<int, 4>* hinges, int count, double* theta,
                        bool* valid, HingeGradient* gradient);

}  // namespace impulse
