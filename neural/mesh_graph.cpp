#include "neural/mesh_graph.hpp"

#include <cmath>

#include "sim/dihedral_angle.hpp"
#include "sim/grouped_lists.hpp"
#include "sim/mesh_topology.hpp"

namespace impulse {

namespace {

/// The tets of the solids, their signed rest volumes, and each edge's tets
/// (in increasing tet order).
void add_edge_tets(const std::vector<Body>& bodies, const Positions& X, const EdgeIndex& index, MeshGraph* g) {
  for (const Body& b : bodies)
    for (int t = 0; t < b.tets.rows(); ++t) {
      const std::array<int, 4> v{b.tets(t, 0), b.tets(t, 1), b.tets(t, 2), b.tets(t, 3)};
      g->tets.push_back(v);
      g->tet_rest_volume.push_back(signed_tet_volume(X, v));
    }
  static const int kPairs[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
  auto edge_of = [&](int i) {  // i = 6 t + k: edge k of tet t
    const auto& v = g->tets[size_t(i / 6)];
    return index.id(v[kPairs[i % 6][0]], v[kPairs[i % 6][1]]);
  };
  const GroupedLists<int> around =
      group_by_key<int>(int(g->edges.size()), 6 * int(g->tets.size()), edge_of, [](int i) { return i / 6; });
  g->edge_tet_offset = around.offset;
  g->edge_tet = around.items;
}

/// MeshGraph::edge_volume_factor from the edges' tets.
void add_edge_volume_factors(MeshGraph* g) {
  std::vector<double> lumped(size_t(g->nodes), 0.0);
  for (size_t t = 0; t < g->tets.size(); ++t)
    for (int v : g->tets[t]) lumped[size_t(v)] += std::abs(g->tet_rest_volume[t]) / 4.0;
  g->edge_volume_factor.assign(g->edges.size(), 1.0);
  for (size_t e = 0; e < g->edges.size(); ++e) {
    if (g->edge_tet_offset[e] == g->edge_tet_offset[e + 1]) continue;
    double around = 0.0;
    for (int k = g->edge_tet_offset[e]; k < g->edge_tet_offset[e + 1]; ++k)
      around += std::abs(g->tet_rest_volume[size_t(g->edge_tet[k])]);
    const auto& [a, b] = g->edges[e];
    g->edge_volume_factor[e] = around / (0.5 * (lumped[size_t(a)] + lumped[size_t(b)]));
  }
}

}  // namespace

double signed_tet_volume(const Positions& x, const std::array<int, 4>& t) {
  const Vec3 a = x.row(t[0]).transpose();
  return (x.row(t[1]).transpose() - a).cross(x.row(t[2]).transpose() - a).dot(x.row(t[3]).transpose() - a) / 6.0;
}

namespace {

/// The graph of these bodies (tets and triangles in the graph's vertex
/// numbers) with rest positions X and body_of_node in the same numbers.
MeshGraph build_graph(const std::vector<Body>& bodies, const Positions& X, std::vector<int> body_of_node) {
  MeshGraph g;
  g.nodes = int(X.rows());
  g.body_of_node = std::move(body_of_node);
  // Edges in lexicographic (a, b) order (EdgeIndex): the receivers of the
  // directed edges 2e then ascend with e, and so do the senders of 2e + 1, so
  // that the network's gathers of node rows onto edges, and its sums of
  // messages at the receivers, read memory mostly in order
  // (docs/performance.md, "libxsmm products, serial CHOLMOD teams, edges in vertex order").
  const EdgeIndex index(bodies);
  g.edges = index.edges();
  for (const auto& e : g.edges) g.rest_length.push_back((X.row(e[0]) - X.row(e[1])).norm());
  g.edge_hinge.assign(g.edges.size(), -1);
  for (const Body& b : bodies) {
    if (b.kind != BodyKind::Shell) continue;
    for (const Hinge& h : find_hinges(b.triangles)) {
      const auto& v = h.vertices;
      const int e = index.id(v[0], v[1]);
      g.edge_hinge[e] = int(g.hinges.size());
      g.hinges.push_back(v);
      g.hinge_edge.push_back(e);
      g.rest_angle.push_back(is_degenerate_hinge<double>(X.row(v[0]), X.row(v[1]), X.row(v[2]), X.row(v[3]))
                                 ? 0.0
                                 : dihedral_angle<double>(X.row(v[0]), X.row(v[1]), X.row(v[2]), X.row(v[3])));
    }
  }
  std::vector<int> count(g.nodes, 0);
  g.mean_rest_length.assign(g.nodes, 0.0);
  for (size_t e = 0; e < g.edges.size(); ++e)
    for (int v : g.edges[e]) {
      g.mean_rest_length[v] += g.rest_length[e];
      count[v]++;
    }
  for (int v = 0; v < g.nodes; ++v) g.mean_rest_length[v] /= std::max(count[v], 1);
  add_edge_tets(bodies, X, index, &g);
  add_edge_volume_factors(&g);
  return g;
}

}  // namespace

MeshGraph build_mesh_graph(const Model& model) {
  return build_graph(model.bodies(), model.rest_positions(), model.body_of_vertex());
}

MeshGraph build_mesh_graph(const Model& model, const VertexOrder& order) {
  Positions rest;
  order.to_network(model.rest_positions(), &rest);
  return build_graph(order.to_network(model.bodies()), rest, order.to_network(model.body_of_vertex()));
}

}  // namespace impulse
