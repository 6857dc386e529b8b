#pragma once
// What a body's "initial_deformation" (docs/scene-format.md) does to its
// points; the dataset generator draws the same kinds at random
// (docs/datasets.md), so scenes and training data deform bodies one way.
#include "scene_format/scene_spec.hpp"

namespace impulse {

/// Deforms the points of one body about centre c: affine x -> A x; twist by
/// rate * (x . axis) radians about `axis`; bend of curvature k along
/// `direction` towards `normal`; fold mirrors the part beyond a plane.
void apply_deformation(const DeformationSpec& d, const Vec3& c, Positions* x);

}  // namespace impulse
