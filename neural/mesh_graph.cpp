#include "neural/mesh_graph.hpp"

#include <map>

#include "sim/dihedral_angle.hpp"
#include "sim/materials/discrete_shell_bending.hpp"

namespace impulse {

namespace {

/// The tets of the solids, their signed rest volumes, and each edge's tets (CSR).
void add_edge_tets(const Model& model, const std::map<std::pair<int, int>, int>& index, MeshGraph* g) {
  const Positions& X = model.rest_positions();
  std::vector<std::vector<int>> around(g->edges.size());
  for (const Body& b : model.bodies())
    for (int t = 0; t < b.tets.rows(); ++t) {
      const std::array<int, 4> v{b.tets(t, 0), b.tets(t, 1), b.tets(t, 2), b.tets(t, 3)};
      const int id = int(g->tets.size());
      g->tets.push_back(v);
      g->tet_rest_volume.push_back(signed_tet_volume(X, v));
      for (int i = 0; i < 4; ++i)
        for (int j = i + 1; j < 4; ++j) around[index.at({std::min(v[i], v[j]), std::max(v[i], v[j])})].push_back(id);
    }
  g->edge_tet_offset.assign(1, 0);
  for (const auto& a : around) {
    g->edge_tet.insert(g->edge_tet.end(), a.begin(), a.end());
    g->edge_tet_offset.push_back(int(g->edge_tet.size()));
  }
}

}  // namespace

double signed_tet_volume(const Positions& x, const std::array<int, 4>& t) {
  const Vec3 a = x.row(t[0]).transpose();
  return (x.row(t[1]).transpose() - a).cross(x.row(t[2]).transpose() - a).dot(x.row(t[3]).transpose() - a) / 6.0;
}

MeshGraph build_mesh_graph(const Model& model) {
  MeshGraph g;
  g.nodes = model.vertex_count();
  g.body_of_node = model.body_of_vertex();
  std::map<std::pair<int, int>, int> index;  // (a, b), a < b -> undirected edge id
  auto add_edge = [&](int a, int b) { index.emplace(std::pair{std::min(a, b), std::max(a, b)}, 0); };
  for (const Body& b : model.bodies()) {
    for (int t = 0; t < b.tets.rows(); ++t)
      for (int i = 0; i < 4; ++i)
        for (int j = i + 1; j < 4; ++j) add_edge(b.tets(t, i), b.tets(t, j));
    for (int t = 0; t < b.triangles.rows(); ++t)
      for (int i = 0; i < 3; ++i) add_edge(b.triangles(t, i), b.triangles(t, (i + 1) % 3));
  }
  // Edges in lexicographic (a, b) order: the receivers of the directed edges 2e
  // then ascend with e, and so do the senders of 2e + 1, so that the network's
  // gathers of node rows onto edges, and its sums of messages at the receivers,
  // read memory mostly in order (docs/performance.md, "libxsmm products,
  // serial CHOLMOD teams, edges in vertex order").
  for (auto& [key, id] : index) {
    id = int(g.edges.size());
    g.edges.push_back({key.first, key.second});
  }
  const Positions& X = model.rest_positions();
  for (const auto& e : g.edges) g.rest_length.push_back((X.row(e[0]) - X.row(e[1])).norm());
  g.edge_hinge.assign(g.edges.size(), -1);
  for (const Body& b : model.bodies()) {
    if (b.kind != BodyKind::Shell) continue;
    for (const Hinge& h : find_hinges(b.triangles)) {
      const auto& v = h.vertices;
      const int e = index.at({std::min(v[0], v[1]), std::max(v[0], v[1])});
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
  add_edge_tets(model, index, &g);
  return g;
}

}  // namespace impulse
