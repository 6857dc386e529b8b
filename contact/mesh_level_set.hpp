#pragma once
// A collider shape from a closed triangle surface: an OpenVDB narrow-band level
// set [Museth 2013] built with openvdb::tools::meshToLevelSet, sampled with
// trilinear interpolation. The distance, its gradient and Hessian are those of
// the trilinear interpolant (exact derivatives of the sampled function; the
// Hessian has only mixed terms). Outside the band the distance is the band's
// background value (no contact there).
#include <memory>
#include <stdexcept>

#include "contact/shapes.hpp"

namespace impulse {

struct LevelSetOptions {
  double voxel_size = 0.01;                 ///< m
  double half_width_voxels = 3.0;           ///< narrow-band half width
  double memory_budget_bytes = 1024.0 * 1024 * 1024;
};

/// Estimated memory (bytes) of the narrow band for a surface of `area` (m^2).
double estimate_level_set_bytes(double area, const LevelSetOptions& options);

/// Builds the level set of a closed, manifold surface (local coordinates).
/// Throws std::invalid_argument for an open or non-manifold surface or a voxel
/// size whose estimated memory exceeds the budget (the message gives the estimate).
std::unique_ptr<Shape> make_mesh_level_set(const Positions& vertices, const TriList& triangles,
                                           const LevelSetOptions& options);

}  // namespace impulse
