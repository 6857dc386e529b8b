#pragma once
// Topological queries on triangle lists.
#include "sim/types.hpp"

namespace impulse {

/// True when every edge is shared by exactly two triangles (a closed, manifold
/// surface; it may have several components).
bool is_closed_manifold(const TriList& triangles);

}  // namespace impulse
