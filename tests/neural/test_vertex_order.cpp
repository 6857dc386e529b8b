// The network steppers' bandwidth order (neural/vertex_order.hpp): a
// permutation within each body that narrows the Armadillo's edges, a graph
// that is the model's renumbered, and steps that do not depend on how the
// model numbers its vertices.
#include <algorithm>
#include <map>
#include <numeric>
#include <random>

#include <gtest/gtest.h>

#include "neural/mesh_graph.hpp"
#include "neural/mesh_graph_net_stepper.hpp"
#include "neural/momentum_gnn_stepper.hpp"
#include "neural/vertex_order.hpp"
#include "tests/support/test_meshes.hpp"

namespace impulse::testing {
namespace {

double median_edge_span(const MeshGraph& g) {
  std::vector<int> span;
  for (const auto& [a, b] : g.edges) span.push_back(b - a);
  std::nth_element(span.begin(), span.begin() + long(span.size() / 2), span.end());
  return span[span.size() / 2];
}

/// The Armadillo (13,230 vertices, numbered as in its file) and a cube after it.
Model armadillo_and_cube() {
  const TetMesh armadillo = read_msh_tet_mesh(IMPULSE_ASSETS_DIR "/meshes/armadillo13k.msh");
  const TetMesh cube = box_tet_mesh(3, 3, 3, Vec3::Constant(0.2));
  ModelBuilder b;
  b.add_solid("armadillo", armadillo.vertices * 0.0066, armadillo.tets, {1e5, 0.4, 1000.0});
  b.add_solid("cube", cube.vertices, cube.tets, {1e5, 0.3, 1000.0});
  b.set_time_step(0.01);
  return b.build();
}

TEST(VertexOrder, KeepsEveryBodysRangeAndNarrowsTheArmadillosEdges) {
  const Model m = armadillo_and_cube();
  const VertexOrder order = VertexOrder::bandwidth_reducing(m);
  ASSERT_EQ(order.size(), m.vertex_count());
  std::vector<int> hits(size_t(m.vertex_count()), 0);
  for (const Body& b : m.bodies())
    for (int v = b.first_vertex; v < b.first_vertex + b.vertex_count; ++v) {
      const int n = order.network_of(v);
      EXPECT_GE(n, b.first_vertex);
      EXPECT_LT(n, b.first_vertex + b.vertex_count);
      EXPECT_EQ(order.model_of(n), v);
      ++hits[size_t(n)];
    }
  EXPECT_EQ(std::count(hits.begin(), hits.end(), 1), m.vertex_count()) << "a permutation";
  const double before = median_edge_span(build_mesh_graph(m)), after = median_edge_span(build_mesh_graph(m, order));
  EXPECT_GT(before, 1000.0) << "the file's numbering";
  EXPECT_LT(after, 200.0) << "reverse Cuthill-McKee's (113 when written)";
}

TEST(VertexOrder, RefusesWhatIsNotAPermutation) {
  EXPECT_THROW(VertexOrder({0, 0, 1}), std::invalid_argument);
  EXPECT_THROW(VertexOrder({0, 3, 1}), std::invalid_argument);
  EXPECT_NO_THROW(VertexOrder({2, 0, 1}));
}

/// The graph in network order is the model's with every vertex renamed: the
/// same edges with the same rest lengths and volume factors, the same hinges
/// with the same rest angles, in lexicographic edge order.
void expect_renumbered(const Model& m) {
  const VertexOrder order = VertexOrder::bandwidth_reducing(m);
  const MeshGraph g = build_mesh_graph(m), h = build_mesh_graph(m, order);
  ASSERT_EQ(g.edges.size(), h.edges.size());
  ASSERT_EQ(g.hinges.size(), h.hinges.size());
  EXPECT_TRUE(std::is_sorted(h.edges.begin(), h.edges.end()));
  std::map<std::array<int, 2>, size_t> edge_of;
  for (size_t e = 0; e < h.edges.size(); ++e) edge_of[h.edges[e]] = e;
  size_t moved = 0;
  for (size_t e = 0; e < g.edges.size(); ++e) {
    const int a = order.network_of(g.edges[e][0]), b = order.network_of(g.edges[e][1]);
    const auto it = edge_of.find({std::min(a, b), std::max(a, b)});
    ASSERT_NE(it, edge_of.end()) << "edge " << e;
    EXPECT_EQ(h.rest_length[it->second], g.rest_length[e]);
    EXPECT_EQ(h.edge_volume_factor[it->second], g.edge_volume_factor[e]);
    EXPECT_EQ(h.edge_hinge[it->second] >= 0, g.edge_hinge[e] >= 0);
    moved += it->second != e;
  }
  EXPECT_GT(moved, 0u) << "the order changes the numbering of these meshes";
  std::vector<double> g_angles = g.rest_angle, h_angles = h.rest_angle;
  std::sort(g_angles.begin(), g_angles.end());
  std::sort(h_angles.begin(), h_angles.end());
  EXPECT_EQ(g_angles, h_angles);
  for (size_t k = 0; k < g.tets.size(); ++k)
    for (int c = 0; c < 4; ++c) EXPECT_EQ(h.tets[k][size_t(c)], order.network_of(g.tets[k][size_t(c)]));
  EXPECT_EQ(h.tet_rest_volume, g.tet_rest_volume);
}

TEST(VertexOrder, TheGraphInNetworkOrderIsTheModelsRenumbered) {
  expect_renumbered(cube_model(3, 0.2, {1e5, 0.3, 1000.0}, 0.01, Vec3::Zero()));
  expect_renumbered(sheet_model(6, 5, 0.4, 0.3));
}

/// The model of `solid` (a 3-cell cube) or a 6 x 5 sheet with its vertices
/// numbered by new_of_old (identity: as built).
Model numbered(bool solid, const std::vector<int>& new_of_old, Positions* rest) {
  ModelBuilder b;
  auto renumber = [&](const Positions& x) {
    Positions y(x.rows(), 3);
    for (int v = 0; v < x.rows(); ++v) y.row(new_of_old[size_t(v)]) = x.row(v);
    return y;
  };
  if (solid) {
    TetMesh mesh = box_tet_mesh(3, 3, 3, Vec3::Constant(0.2));
    for (Eigen::Index k = 0; k < mesh.tets.size(); ++k) mesh.tets.data()[k] = new_of_old[size_t(mesh.tets.data()[k])];
    *rest = renumber(mesh.vertices);
    b.add_solid("cube", *rest, mesh.tets, {1e5, 0.3, 1000.0});
  } else {
    TriMesh sheet = grid_sheet(6, 5, 0.4, 0.3);
    for (Eigen::Index k = 0; k < sheet.triangles.size(); ++k)
      sheet.triangles.data()[k] = new_of_old[size_t(sheet.triangles.data()[k])];
    *rest = renumber(sheet.vertices);
    b.add_shell("sheet", *rest, sheet.triangles, {1e5, 0.3, 1e-3, 200.0, 1.0});
  }
  b.set_time_step(0.01);
  return b.build();
}

/// One network step of `kind` from a twisted, moving state of the model
/// numbered by new_of_old; the result in the built model's numbering.
Positions step_numbered(bool solid, NetworkKind kind, const std::vector<int>& new_of_old) {
  Positions rest;
  const Model m = numbered(solid, new_of_old, &rest);
  const NetworkBody body = solid ? NetworkBody::Solid : NetworkBody::Shell;
  auto w = std::make_shared<const NetworkWeights>(random_weights(kind, body, 16, 3, 7, 0.3));
  NeuralOptions network_only;
  network_only.line_search = false;
  State s = m.rest_state(), out;
  for (int v = 0; v < m.vertex_count(); ++v) {  // the same state whatever the numbering: a function of position
    const Vec3 X = rest.row(v).transpose();
    s.x.row(v) += 0.02 * Vec3(std::sin(9 * X.y()), std::cos(7 * X.z()), std::sin(5 * X.x())).transpose();
    s.v.row(v) = Vec3(0.3 * X.y(), -0.2, 0.4 * X.x()).transpose();
  }
  if (kind == NetworkKind::MomentumGnn) {
    MomentumGnnStepper(w, network_only).step(m, s, &out);
  } else {
    MeshGraphNetStepper(w, network_only).step(m, s, &out);
  }
  Positions x(out.x.rows(), 3);
  for (int v = 0; v < x.rows(); ++v) x.row(v) = out.x.row(new_of_old[size_t(v)]);
  const Positions free_flight = s.x + m.dt() * s.v;
  Positions free_built(x.rows(), 3);
  for (int v = 0; v < x.rows(); ++v) free_built.row(v) = free_flight.row(new_of_old[size_t(v)]);
  EXPECT_GT((x - free_built).norm(), 1e-4) << "the network must move the vertices";
  return x;
}

TEST(VertexOrder, NetworkStepsDoNotDependOnTheModelsVertexNumbering) {
  for (const bool solid : {true, false})
    for (const NetworkKind kind : {NetworkKind::MomentumGnn, NetworkKind::MeshGraphNet}) {
      SCOPED_TRACE(std::string(solid ? "solid " : "shell ") + to_string(kind));
      const int n = solid ? 64 : 42;
      std::vector<int> identity(static_cast<size_t>(n));
      std::iota(identity.begin(), identity.end(), 0);
      std::vector<int> shuffled = identity;
      std::shuffle(shuffled.begin(), shuffled.end(), std::mt19937(3));
      const Positions a = step_numbered(solid, kind, identity), b = step_numbered(solid, kind, shuffled);
      EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-6) << "float32 rounding of sums in another order";
    }
}

}  // namespace
}  // namespace impulse::testing
