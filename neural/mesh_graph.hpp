#pragma once
// The graph of a model (paper sec. 3): one node per vertex, two directed edges
// (i -> j and j -> i) per mesh edge, one hinge per interior edge of a shell
// (its two triangles), and for solids the tets around every edge (for the
// volume-ratio feature, neural/network_weights.hpp). Bodies are disjoint subgraphs. Directed edge 2e is
// (a, b) of undirected edge e and 2e + 1 is (b, a).
#include <array>
#include <vector>

#include "neural/vertex_order.hpp"
#include "sim/model.hpp"

namespace impulse {

struct MeshGraph {
  int nodes = 0;
  std::vector<std::array<int, 2>> edges;   ///< undirected (a, b), a < b
  std::vector<double> rest_length;         ///< per undirected edge (m)
  std::vector<std::array<int, 4>> hinges;  ///< (x0, x1, x2, x3) as in sim/dihedral_angle.hpp
  std::vector<int> hinge_edge;             ///< undirected edge of each hinge
  std::vector<int> edge_hinge;             ///< hinge of each edge, -1 if none
  std::vector<double> rest_angle;          ///< per hinge (rad)
  std::vector<int> body_of_node;
  std::vector<double> mean_rest_length;    ///< per node: mean rest length of incident edges
  std::vector<std::array<int, 4>> tets;    ///< every solid tet (global vertex ids)
  std::vector<double> tet_rest_volume;     ///< signed rest volume of each tet (m^3)
  std::vector<int> edge_tet_offset;        ///< tets of edge e: edge_tet[edge_tet_offset[e] .. [e + 1])
  std::vector<int> edge_tet;
  /// Per undirected edge, r_e = (sum of |V_rest| of its tets) / (the mean of
  /// its two vertices' lumped rest volumes, sum over a vertex's tets of
  /// |V_rest| / 4); 1 for edges without tets. An edge's stiffness-to-mass ratio
  /// is about E / (rho l_e^2) times r_e: the input kEdgeVolumeFactorFeature
  /// (neural/network_weights.hpp) and impulse.mesh_regularity.
  std::vector<double> edge_volume_factor;

  int directed_edge_count() const { return 2 * int(edges.size()); }
  /// Receiver and sender of directed edge d: receiver(2e) = a, sender(2e) = b.
  int receiver(int d) const { return edges[d / 2][d % 2]; }
  int sender(int d) const { return edges[d / 2][1 - d % 2]; }
};

MeshGraph build_mesh_graph(const Model& model);
/// The graph with its nodes numbered in `order` (node order.network_of(v) is
/// model vertex v; neural/vertex_order.hpp): edges, hinges and tets in those
/// numbers, edges again in lexicographic order.
MeshGraph build_mesh_graph(const Model& model, const VertexOrder& order);

/// ((x1 - x0) x (x2 - x0)) . (x3 - x0) / 6 of tet t (m^3).
double signed_tet_volume(const Positions& x, const std::array<int, 4>& t);

}  // namespace impulse
