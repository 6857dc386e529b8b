// Mesh input: Gmsh MSH tet meshes (4.1 and 2.2), assimp surfaces, Gmsh
// primitives at a requested resolution or vertex count, tetrahedralization.
#include <gtest/gtest.h>

#include "mesh/mesh_generation.hpp"
#include "mesh/surface_mesh_io.hpp"
#include "mesh/tet_mesh_io.hpp"
#include "sim/mesh_topology.hpp"
#include "tests/support/temp_files.hpp"

namespace impulse::testing {
namespace {

const std::filesystem::path kAssets = IMPULSE_ASSETS_DIR;

double total_volume(const TetMesh& m) {
  double v = 0;
  for (int t = 0; t < m.tets.rows(); ++t) {
    Mat3 D;
    for (int k = 0; k < 3; ++k) D.col(k) = (m.vertices.row(m.tets(t, k + 1)) - m.vertices.row(m.tets(t, 0))).transpose();
    const double vt = D.determinant() / 6;
    EXPECT_GT(vt, 0.0) << "tet " << t << " is not positively oriented";
    v += vt;
  }
  return v;
}

TEST(Meshes, GmshTetMeshLoadsWithTheRightCounts) {
  const TetMesh m = read_msh_tet_mesh(kAssets / "meshes/sphere1k.msh");
  EXPECT_EQ(m.vertices.rows(), 1760);
  EXPECT_EQ(m.tets.rows(), 6851);
  EXPECT_NEAR(total_volume(m), M_PI / 6.0, 0.05 * M_PI / 6.0);  // unit-diameter ball
}

TEST(Meshes, Msh22IsReadToo) {
  const auto dir = fresh_directory();
  const auto file = write_file(dir / "tet.msh",
                               "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n4\n1 0 0 0\n2 1 0 0\n"
                               "3 0 1 0\n4 0 0 1\n$EndNodes\n$Elements\n1\n1 4 2 0 1 1 3 2 4\n$EndElements\n");
  const TetMesh m = read_msh_tet_mesh(file);
  EXPECT_EQ(m.vertices.rows(), 4);
  ASSERT_EQ(m.tets.rows(), 1);
  EXPECT_NEAR(total_volume(m), 1.0 / 6.0, 1e-12);  // reoriented
}

TEST(Meshes, AssimpSurfaceLoadsWithTheRightCounts) {
  const TriMesh m = read_surface_mesh(kAssets / "meshes/torus.obj");
  EXPECT_EQ(m.vertices.rows(), 200);
  EXPECT_EQ(m.triangles.rows(), 400);  // closed genus-1 surface: F = 2V
  EXPECT_TRUE(is_closed_manifold(m.triangles));
  const auto dir = fresh_directory();
  const auto ply = write_file(dir / "quad.ply",
                              "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                              "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                              "end_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n");
  const TriMesh q = read_surface_mesh(ply);
  EXPECT_EQ(q.vertices.rows(), 4);
  EXPECT_EQ(q.triangles.rows(), 2);  // the quad is triangulated
}

TEST(Meshes, ClosedSurfaceIsTetrahedralized) {
  const TriMesh torus = read_surface_mesh(kAssets / "meshes/torus.obj");
  const TetMesh m = tetrahedralize_surface(torus, 0.0, "torus.obj");
  EXPECT_GE(m.vertices.rows(), 200);
  EXPECT_GT(m.tets.rows(), 200);
  EXPECT_GT(total_volume(m), 0.0);
}

TEST(Meshes, PrimitivesHitTheRequestedVertexCount) {
  struct Case {
    std::string kind;
    bool volume;
    int target;
  } cases[] = {{"box", true, 400}, {"sphere", true, 396}, {"torus", true, 500},
               {"sheet", false, 514}, {"sphere", false, 300}, {"torus", false, 600}};
  for (const Case& c : cases) {
    PrimitiveSpec p;
    p.kind = c.kind;
    p.size = Vec3(1.0, 0.5, 0.8);
    p.radius = 0.3;
    p.vertex_count = c.target;
    const long n = c.volume ? generate_tet_primitive(p).vertices.rows()
                            : generate_surface_primitive(p).vertices.rows();
    EXPECT_NEAR(double(n), c.target, 0.1 * c.target) << c.kind << (c.volume ? " (tets)" : " (surface)");
  }
}

TEST(Meshes, PrimitiveResolutionSetsTheEdgeLength) {
  PrimitiveSpec p;
  p.kind = "sheet";
  p.size = Vec3(1.0, 0.0, 1.0);
  p.resolution = 0.05;
  const TriMesh m = generate_surface_primitive(p);
  double mean = 0;
  for (int t = 0; t < m.triangles.rows(); ++t)
    mean += (m.vertices.row(m.triangles(t, 0)) - m.vertices.row(m.triangles(t, 1))).norm();
  mean /= m.triangles.rows();
  EXPECT_NEAR(mean, 0.05, 0.1 * 0.05);
  EXPECT_NEAR(m.vertices.col(1).cwiseAbs().maxCoeff(), 0.0, 1e-12);  // in the x-z plane
  // Normals point along +y.
  const Vec3 n = (m.vertices.row(m.triangles(0, 1)) - m.vertices.row(m.triangles(0, 0)))
                     .cross(m.vertices.row(m.triangles(0, 2)) - m.vertices.row(m.triangles(0, 0)));
  EXPECT_GT(n.y(), 0.0);
}

TEST(Meshes, SheetWithStarHolesHasGenusFive) {
  PrimitiveSpec p;
  p.kind = "sheet";
  p.size = Vec3(1.0, 0.0, 1.0);
  p.resolution = 0.04;
  p.holes.count = 5;
  p.holes.radius = 0.1;
  const TriMesh m = generate_surface_primitive(p);
  // Euler characteristic of a disk with 5 holes: V - E + F = 1 - 5 = -4.
  std::set<std::pair<int, int>> edges;
  for (int t = 0; t < m.triangles.rows(); ++t)
    for (int k = 0; k < 3; ++k) {
      const int a = m.triangles(t, k), b = m.triangles(t, (k + 1) % 3);
      edges.insert({std::min(a, b), std::max(a, b)});
    }
  EXPECT_EQ(long(m.vertices.rows()) - long(edges.size()) + long(m.triangles.rows()), -4);
  // A star of outer radius 0.1 at the centre: no vertex inside its inner radius.
  const double r_in = 0.45 * 0.1 * 0.99;
  for (int i = 0; i < m.vertices.rows(); ++i) EXPECT_GT(m.vertices.row(i).norm(), r_in);
}

}  // namespace
}  // namespace impulse::testing
