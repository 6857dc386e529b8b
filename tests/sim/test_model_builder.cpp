// Bad input to the Model builder is rejected with a message naming the
// element or parameter.
#include <gtest/gtest.h>

#include "sim/model_builder.hpp"
#include "tests/support/test_meshes.hpp"

namespace impulse::testing {
namespace {

void expect_error(const ModelBuilder& b, const std::string& fragment) {
  try {
    b.build();
    FAIL() << "expected a ModelError containing '" << fragment << "'";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos)
        << "message was: " << e.what();
  }
}

TetMesh small_box() { return box_tet_mesh(1, 1, 1, Vec3::Constant(0.1)); }
TriMesh small_sheet() { return grid_sheet(2, 2, 0.2, 0.2); }

TEST(ModelBuilder, ValidModelBuilds) {
  ModelBuilder b;
  const TetMesh m = small_box();
  b.add_solid("box", m.vertices, m.tets, {});
  const TriMesh s = small_sheet();
  b.add_shell("cloth", s.vertices, s.triangles, {});
  b.add_pins(1, {0, 2});
  const Model model = b.build();
  EXPECT_EQ(model.vertex_count(), m.vertices.rows() + s.vertices.rows());
  EXPECT_EQ(model.bodies().size(), 2u);
  EXPECT_EQ(model.internal_energies().size(), 3u);  // NH, membrane, bending
  // Lumped masses: density x volume and area density x area.
  const double box_mass = model.masses().head(m.vertices.rows()).sum();
  EXPECT_NEAR(box_mass, 1000.0 * 1e-3, 1e-12);
  const double sheet_mass = model.masses().tail(s.vertices.rows()).sum();
  EXPECT_NEAR(sheet_mass, 200.0 * 1e-3 * 0.04, 1e-12);
  EXPECT_EQ(model.pin_groups()[0].vertices[0], m.vertices.rows());
}

TEST(ModelBuilder, RejectsNaNCoordinates) {
  TetMesh m = small_box();
  m.vertices(3, 1) = std::numeric_limits<double>::quiet_NaN();
  ModelBuilder b;
  b.add_solid("box", m.vertices, m.tets, {});
  expect_error(b, "body 'box' vertex 3 has a non-finite coordinate");
}

TEST(ModelBuilder, RejectsOutOfRangeIndices) {
  TetMesh m = small_box();
  m.tets(2, 3) = 99;
  ModelBuilder b;
  b.add_solid("box", m.vertices, m.tets, {});
  expect_error(b, "tet 2 refers to vertex 99");
  TriMesh s = small_sheet();
  s.triangles(1, 0) = -1;
  ModelBuilder c;
  c.add_shell("cloth", s.vertices, s.triangles, {});
  expect_error(c, "triangle 1 refers to vertex -1");
}

TEST(ModelBuilder, RejectsZeroOrNegativeVolume) {
  TetMesh m = small_box();
  std::swap(m.tets(4, 0), m.tets(4, 1));
  ModelBuilder b;
  b.add_solid("box", m.vertices, m.tets, {});
  expect_error(b, "tet 4 has non-positive rest volume");
  TetMesh flat_box = small_box();
  flat_box.vertices.col(2).setZero();
  ModelBuilder c;
  c.add_solid("box", flat_box.vertices, flat_box.tets, {});
  expect_error(c, "has non-positive rest volume");
}

TEST(ModelBuilder, RejectsZeroArea) {
  TriMesh s = small_sheet();
  s.vertices.row(s.triangles(0, 2)) = s.vertices.row(s.triangles(0, 0));
  ModelBuilder b;
  b.add_shell("cloth", s.vertices, s.triangles, {});
  expect_error(b, "triangle 0 has zero rest area");
}

TEST(ModelBuilder, RejectsBadMaterialParameters) {
  const TetMesh m = small_box();
  struct Case {
    SolidMaterial mat;
    const char* fragment;
  } cases[] = {
      {{1e5, 0.4, 0.0}, "body 'box' density must be positive"},
      {{1e5, 0.4, -5.0}, "density must be positive"},
      {{0.0, 0.4, 1000.0}, "body 'box' youngs_modulus must be positive"},
      {{-1e5, 0.4, 1000.0}, "youngs_modulus must be positive"},
      {{1e5, 0.5, 1000.0}, "body 'box' poisson_ratio must lie in (-1, 0.5)"},
      {{1e5, -1.0, 1000.0}, "poisson_ratio must lie in (-1, 0.5)"},
      {{1e5, std::nan(""), 1000.0}, "poisson_ratio"},
  };
  for (const Case& c : cases) {
    ModelBuilder b;
    b.add_solid("box", m.vertices, m.tets, c.mat);
    expect_error(b, c.fragment);
  }
  const TriMesh s = small_sheet();
  ModelBuilder b;
  b.add_shell("cloth", s.vertices, s.triangles, {1e6, 0.3, 0.0, 200.0, 1.0});
  expect_error(b, "body 'cloth' thickness must be positive");
}

TEST(ModelBuilder, RejectsBadTimeStepPinsAndOrphans) {
  const TetMesh m = small_box();
  {
    ModelBuilder b;
    b.add_solid("box", m.vertices, m.tets, {});
    b.set_time_step(0.0);
    expect_error(b, "time step dt must be positive");
  }
  {
    ModelBuilder b;
    b.add_solid("box", m.vertices, m.tets, {});
    b.add_pins(0, {100});
    expect_error(b, "pin group 0 vertex 100 is outside body 'box'");
  }
  {
    ModelBuilder b;
    b.add_solid("box", m.vertices, m.tets, {});
    b.add_pins(3, {0});
    expect_error(b, "pin group 0 refers to body 3");
  }
  {
    Positions v(m.vertices.rows() + 1, 3);
    v << m.vertices, Eigen::RowVector3d(1, 1, 1);
    ModelBuilder b;
    b.add_solid("box", v, m.tets, {});
    expect_error(b, "vertex 8 belongs to no element");
  }
  {
    ModelBuilder b;
    expect_error(b, "no bodies");
  }
}

}  // namespace
}  // namespace impulse::testing
