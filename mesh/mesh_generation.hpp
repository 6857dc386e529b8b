#pragma once
// Meshes generated or converted with Gmsh: primitives at a requested
// resolution (target edge length, m) or vertex count, sheets with holes, and
// tetrahedralization of closed surfaces.
#include <vector>

#include "mesh/primitive_spec.hpp"
#include "mesh/tet_mesh_io.hpp"

namespace impulse {

/// Tetrahedral mesh of a volumetric primitive (box, sphere, torus).
TetMesh generate_tet_primitive(const PrimitiveSpec& spec);
/// Triangle mesh: a sheet (with holes) or the surface of a box, sphere or torus.
TriMesh generate_surface_primitive(const PrimitiveSpec& spec);

/// Tetrahedralizes the region bounded by a closed, manifold surface (its
/// triangulation is kept as the boundary); `tet_size` is the interior target
/// edge length (m, 0 = from the surface). Throws MeshError naming `label`.
TetMesh tetrahedralize_surface(const TriMesh& surface, double tet_size, const std::string& label);

/// Makes the triangle orientation consistent across each connected component
/// (and outward for closed components). Throws MeshError on non-manifold edges.
void orient_consistently(TriMesh* mesh, const std::string& label);

}  // namespace impulse
