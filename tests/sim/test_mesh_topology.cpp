// The mesh topology every caller builds on (sim/mesh_topology.hpp) and the
// grouped lists of the graphs (sim/grouped_lists.hpp).
#include <gtest/gtest.h>

#include "sim/grouped_lists.hpp"
#include "sim/mesh_topology.hpp"

namespace impulse {
namespace {

TriList tris(std::initializer_list<std::array<int, 3>> rows) {
  TriList T(rows.size(), 3);
  int r = 0;
  for (const auto& t : rows) T.row(r++) << t[0], t[1], t[2];
  return T;
}

/// The unit tetrahedron's vertices and its outward surface.
Positions tet_vertices() {
  Positions X(4, 3);
  X << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  return X;
}
TriList tet_surface() { return tris({{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}}); }

double volume6(const Positions& X, const TriList& F) {
  double v = 0.0;
  for (int t = 0; t < F.rows(); ++t) v += X.row(F(t, 0)).dot(X.row(F(t, 1)).cross(X.row(F(t, 2))));
  return v;
}

TEST(MeshTopology, AHingeListsItsEdgeThenTheOppositeVerticesInOrder) {
  const auto hinges = find_hinges(tris({{1, 0, 3}, {0, 1, 2}}));
  ASSERT_EQ(hinges.size(), 1u);
  // (0, 1), then 2 (the triangle that lists 0 before 1), then 3.
  EXPECT_EQ(hinges[0].vertices, (std::array<int, 4>{0, 1, 2, 3}));
  EXPECT_EQ(find_hinges(tet_surface()).size(), 6u);  // every edge of a closed surface
}

TEST(MeshTopology, HingesRefuseNonManifoldAndInconsistentMeshes) {
  try {
    find_hinges(tris({{0, 1, 2}, {1, 0, 3}, {0, 1, 4}}));
    FAIL() << "a non-manifold edge was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("non-manifold edge (0, 1) shared by 3 triangles"), std::string::npos) << e.what();
  }
  try {
    find_hinges(tris({{0, 1, 2}, {0, 1, 3}}));
    FAIL() << "an inconsistently oriented pair was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("inconsistently oriented triangles at edge (0, 1)"), std::string::npos)
        << e.what();
  }
}

TEST(MeshTopology, ClosedManifoldMeansTwoTrianglesAtEveryEdge) {
  EXPECT_TRUE(is_closed_manifold(tet_surface()));
  EXPECT_FALSE(is_closed_manifold(tet_surface().topRows(3)));
  EXPECT_FALSE(is_closed_manifold(TriList(0, 3)));
}

TEST(MeshTopology, OrientingMakesEveryComponentConsistentAndClosedOnesOutward) {
  const Positions X = tet_vertices();
  TriList F = tet_surface();
  std::swap(F(1, 1), F(1, 2));  // two faces flipped: inconsistent, and then all inward
  std::swap(F(3, 1), F(3, 2));
  ASSERT_THROW(find_hinges(F), std::invalid_argument);
  orient_consistently(X, &F);
  EXPECT_EQ(find_hinges(F).size(), 6u);
  EXPECT_GT(volume6(X, F), 0.0);

  TriList inward = tet_surface();
  for (int t = 0; t < 4; ++t) std::swap(inward(t, 1), inward(t, 2));
  orient_consistently(X, &inward);
  EXPECT_NEAR(volume6(X, inward), 1.0, 1e-12);  // six times the unit tet's 1/6

  TriList strip = tris({{0, 1, 2}, {1, 2, 3}});  // open: consistent, either side
  orient_consistently(X, &strip);
  EXPECT_EQ(find_hinges(strip).size(), 1u);
  EXPECT_THROW(orient_consistently(X, &(strip = tris({{0, 1, 2}, {1, 0, 3}, {0, 1, 3}}))), std::invalid_argument);
}

TEST(MeshTopology, TetBoundaryFacesAreTheUnsharedOnesOutward) {
  Positions X(5, 3);
  X << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1;
  TetList T(2, 4);
  T << 0, 1, 2, 3, 1, 2, 3, 4;  // share the face (1, 2, 3)
  for (int t = 0; t < 2; ++t) {  // both positively oriented
    const Vec3 a = X.row(T(t, 0));
    ASSERT_GT((Vec3(X.row(T(t, 1))) - a).cross(Vec3(X.row(T(t, 2))) - a).dot(Vec3(X.row(T(t, 3))) - a), 0.0);
  }
  const TriList B = tet_boundary_faces(T);
  ASSERT_EQ(B.rows(), 6);
  EXPECT_TRUE(is_closed_manifold(B));
  for (int f = 0; f < B.rows(); ++f) {
    std::array<int, 3> sorted{B(f, 0), B(f, 1), B(f, 2)};
    std::sort(sorted.begin(), sorted.end());
    EXPECT_NE(sorted, (std::array<int, 3>{1, 2, 3})) << "the shared face is not on the boundary";
  }
  EXPECT_GT(volume6(X, B), 0.0);
  EXPECT_NEAR(volume6(X, B), 6.0 * (1.0 / 6.0 + 1.0 / 3.0), 1e-12);  // the two tets' volumes, 1/6 and 1/3
}

TEST(MeshTopology, EdgeIndexNumbersTheEdgesOfTetsAndTrianglesInOrder) {
  Body solid, shell;
  solid.tets.resize(1, 4);
  solid.tets << 3, 1, 0, 2;
  shell.kind = BodyKind::Shell;
  shell.triangles = tris({{6, 5, 4}, {4, 7, 6}});
  const EdgeIndex index({solid, shell});
  const std::vector<std::array<int, 2>> expected{{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3},
                                                 {4, 5}, {4, 6}, {4, 7}, {5, 6}, {6, 7}};
  EXPECT_EQ(index.edges(), expected);
  for (size_t e = 0; e < expected.size(); ++e) {
    EXPECT_EQ(index.id(expected[e][0], expected[e][1]), int(e));
    EXPECT_EQ(index.id(expected[e][1], expected[e][0]), int(e));
  }
  EXPECT_THROW(index.id(0, 4), std::out_of_range);
  EXPECT_THROW(index.id(7, 9), std::out_of_range) << "a vertex beyond the last";
  EXPECT_THROW(index.id(-1, 2), std::out_of_range);
  EXPECT_THROW(index.id(3, 3), std::out_of_range);
}

TEST(GroupedLists, GroupByKeyKeepsEachListInItemOrder) {
  const std::vector<int> key{2, 0, 2, 2, 0};  // item i goes to list key[i]; list 1 stays empty
  const auto g = group_by_key<int>(3, int(key.size()), [&](int i) { return key[size_t(i)]; },
                                   [](int i) { return 10 * i; });
  ASSERT_EQ(g.lists(), 3);
  EXPECT_EQ(g.offset, (std::vector<int>{0, 2, 2, 5}));
  EXPECT_EQ(g.items, (std::vector<int>{10, 40, 0, 20, 30}));
  EXPECT_EQ(g.end(1) - g.begin(1), 0);
  EXPECT_EQ(*g.begin(2), 0);
}

}  // namespace
}  // namespace impulse
