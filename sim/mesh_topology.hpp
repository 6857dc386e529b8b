#pragma once
// Mesh topology, built here for every caller (the bending energy, the
// network graph, the mesher, the frame export, the level-set collider):
// undirected edges and their ids, the triangles around each edge, hinges,
// the closed-manifold test, consistent triangle orientation, and the boundary
// faces of a tet mesh. Vertex indices are whatever the lists hold (global
// model indices or a mesh's own); errors are std::invalid_argument naming the
// edge, for the caller to prefix with its file or body name.
#include <array>
#include <map>
#include <utility>
#include <vector>

#include "sim/model.hpp"
#include "sim/types.hpp"

namespace impulse {

/// One triangle's use of an undirected edge (a, b), a < b.
struct EdgeUse {
  int triangle;
  int opposite;  ///< the triangle's third vertex
  bool forward;  ///< the triangle lists a before b (in its cyclic order)
};

/// The triangles around every undirected edge (a, b), a < b, in increasing
/// (a, b) order; each edge's uses in increasing triangle order.
using EdgeTriangles = std::map<std::pair<int, int>, std::vector<EdgeUse>>;
EdgeTriangles edge_triangles(const TriList& triangles);

/// One interior edge of a triangle mesh: edge (v0, v1), opposite vertices v2 (in
/// the triangle that lists v0 before v1) and v3 (in the other triangle), as
/// sim/dihedral_angle.hpp orders a hinge.
struct Hinge {
  std::array<int, 4> vertices;
};

/// All interior edges of a manifold, consistently oriented triangle mesh, as
/// hinges in increasing (v0, v1) order. An edge of more than two triangles
/// (non-manifold) or two triangles that list it in the same direction
/// (inconsistent orientation) is an error.
std::vector<Hinge> find_hinges(const TriList& triangles);

/// True when every edge is shared by exactly two triangles (a closed, manifold
/// surface; it may have several components).
bool is_closed_manifold(const TriList& triangles);

/// Makes the triangle orientation consistent across each connected component
/// (a breadth-first walk that flips each neighbour to use the shared edge the
/// other way), and outward (positive enclosed volume) on closed components.
/// An edge of more than two triangles is an error.
void orient_consistently(const Positions& vertices, TriList* triangles);

/// The faces of a tet mesh that belong to one tet only, oriented outward for
/// positively oriented tets ((x1 - x0) x (x2 - x0) . (x3 - x0) > 0), in
/// increasing order of their sorted vertex triples.
TriList tet_boundary_faces(const TetList& tets);

/// The undirected edges (a, b), a < b, of tets and triangles, in
/// lexicographic order, each with its id (its position in that order).
/// Built by a counting sort on a and a sort of each vertex's few b; the
/// edges of vertex a are ids first_[a] .. first_[a + 1]. (A std::map of the
/// pairs, used before, made a one-step momentum-gnn run of the Armadillo,
/// which builds two indices, 0.17 s longer: docs/performance.md.)
class EdgeIndex {
 public:
  /// The edges of every body's tets and triangles (global vertex indices).
  explicit EdgeIndex(const std::vector<Body>& bodies);

  const std::vector<std::array<int, 2>>& edges() const { return edges_; }
  /// The id of edge (a, b) or (b, a); throws std::out_of_range if it is none.
  int id(int a, int b) const;

 private:
  std::vector<int> first_;  ///< per vertex a: the id of its first edge (a, b); size vertices + 1
  std::vector<std::array<int, 2>> edges_;
};

}  // namespace impulse
