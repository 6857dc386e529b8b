#include "contact/mesh_level_set.hpp"

#include <cmath>
#include <sstream>

#include "contact/level_set_module.hpp"
#include "sim/mesh_topology.hpp"

namespace impulse {
namespace {

double surface_area(const Positions& v, const TriList& f) {
  double a = 0;
  for (int t = 0; t < f.rows(); ++t)
    a += 0.5 * (v.row(f(t, 1)) - v.row(f(t, 0))).cross(v.row(f(t, 2)) - v.row(f(t, 0))).norm();
  return a;
}

}  // namespace

double estimate_level_set_bytes(double area, const LevelSetOptions& o) {
  // Active voxels ~ area / h^2 * (2 * half width); ~8 bytes per voxel with tree overhead.
  return area / (o.voxel_size * o.voxel_size) * 2.0 * o.half_width_voxels * 8.0;
}

std::unique_ptr<Shape> make_mesh_level_set(const Positions& vertices, const TriList& triangles,
                                           const LevelSetOptions& o) {
  if (!is_closed_manifold(triangles))
    throw std::invalid_argument("the surface is open or non-manifold; a mesh collider needs a "
                                "closed, manifold surface");
  if (!(o.voxel_size > 0) || !std::isfinite(o.voxel_size))
    throw std::invalid_argument("voxel_size must be positive");
  const double bytes = estimate_level_set_bytes(surface_area(vertices, triangles), o);
  if (bytes > o.memory_budget_bytes) {
    std::ostringstream os;
    os << "voxel_size " << o.voxel_size << " m would need about " << bytes / (1024.0 * 1024.0)
       << " MiB for the level set, more than the budget of "
       << o.memory_budget_bytes / (1024.0 * 1024.0) << " MiB; use a larger voxel_size";
    throw std::invalid_argument(os.str());
  }
  return level_set_module().build(vertices, triangles, o);
}

}  // namespace impulse
