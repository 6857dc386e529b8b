#pragma once
// Meshes generated or converted with Gmsh: primitives at a requested
// resolution (target edge length, m) or vertex count, sheets with holes, and
// tetrahedralization of closed surfaces.
#include <vector>

#include "mesh/tet_mesh_io.hpp"

namespace impulse {

/// Holes cut out of a sheet: `count` copies of `shape` ("star": five-pointed,
/// "circle", "square") of outer radius `radius` (m), on a grid centred on the
/// sheet (1 hole: the centre; 5: the centre and the four quadrant centres).
struct HoleSpec {
  std::string shape = "star";
  int count = 0;
  double radius = 0.1;
  double inner_ratio = 0.45;  ///< star: inner / outer radius
};

struct PrimitiveSpec {
  std::string kind;             ///< "box", "sphere", "torus", "sheet"
  Vec3 size = Vec3(1, 1, 1);    ///< box: edges (m); sheet: size.x() by size.z() in the x-z plane
  double radius = 0.5;          ///< sphere radius (m)
  double major_radius = 0.5;    ///< torus, about the y axis (m)
  double minor_radius = 0.15;   ///< torus tube radius (m)
  HoleSpec holes;               ///< sheet only
  double resolution = 0.0;      ///< target edge length (m); 0: use vertex_count
  int vertex_count = 0;         ///< target vertex count (within ~5%)
};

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
