#pragma once
// Rest meshes of the quality users bring: a generated box mesh (Gmsh,
// optimized) has no tet worse than a mean-ratio quality of about 0.17, while a
// scanned and tetrahedralized model has slivers (the Armadillo, from IPC's
// TetWild-style mesh: 1 % of its tets below 0.16, the worst 0.04), and those are
// the tets a network inverts first (docs/datasets.md, `rest_jitter`).
// Moving the rest vertices at random, with a floor on quality, gives the data
// such tets.
#include <functional>

#include "sim/types.hpp"

namespace impulse {

/// Mean-ratio quality of a tet, q = 6 sqrt(2) V / l_rms^3 (1 for the regular
/// tet, 0 for a flat one, negative for an inverted one); V is the signed
/// volume and l_rms the root mean square of its six edge lengths. (Liu and
/// Joe 1994, "Relationship between tetrahedron shape measures", BIT 34.)
double tet_mean_ratio_quality(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

/// Moves every vertex once, in index order, by `amplitude` times the mean
/// length of its incident edges times a uniform point in the unit ball
/// (`uniform` draws U(0, 1)); a move that would bring any incident tet below
/// `min_quality` is not made. Boundary vertices move too, so the body's faces
/// stop being flat. Returns how many vertices moved.
int jitter_rest_mesh(double amplitude, double min_quality, const TetList& tets,
                     const std::function<double()>& uniform, Positions* rest);

}  // namespace impulse
