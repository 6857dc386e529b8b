#include "tests/support/test_meshes.hpp"

#include <random>

#include <Eigen/Geometry>

#include "sim/diagnostics.hpp"

namespace impulse::testing {

TetMesh box_tet_mesh(int nx, int ny, int nz, const Vec3& size) {
  TetMesh m;
  auto id = [&](int i, int j, int k) { return (i * (ny + 1) + j) * (nz + 1) + k; };
  m.vertices.resize((nx + 1) * (ny + 1) * (nz + 1), 3);
  for (int i = 0; i <= nx; ++i)
    for (int j = 0; j <= ny; ++j)
      for (int k = 0; k <= nz; ++k)
        m.vertices.row(id(i, j, k)) << size.x() * i / nx, size.y() * j / ny, size.z() * k / nz;
  // Freudenthal split: the 6 tets along paths from corner 000 to 111.
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  std::vector<std::array<int, 4>> tets;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < nz; ++k)
        for (const auto& p : perms) {
          int c[3] = {i, j, k};
          std::array<int, 4> t;
          t[0] = id(c[0], c[1], c[2]);
          for (int s = 0; s < 3; ++s) {
            c[p[s]]++;
            t[s + 1] = id(c[0], c[1], c[2]);
          }
          tets.push_back(t);
        }
  m.tets.resize(tets.size(), 4);
  for (size_t t = 0; t < tets.size(); ++t) {
    for (int c = 0; c < 4; ++c) m.tets(t, c) = tets[t][c];
    Mat3 D;
    for (int c = 0; c < 3; ++c)
      D.col(c) = (m.vertices.row(tets[t][c + 1]) - m.vertices.row(tets[t][0])).transpose();
    if (D.determinant() < 0) std::swap(m.tets(t, 2), m.tets(t, 3));
  }
  return m;
}

TriMesh grid_sheet(int nx, int nz, double sx, double sz) {
  TriMesh m;
  auto id = [&](int i, int k) { return i * (nz + 1) + k; };
  m.vertices.resize((nx + 1) * (nz + 1), 3);
  for (int i = 0; i <= nx; ++i)
    for (int k = 0; k <= nz; ++k) m.vertices.row(id(i, k)) << sx * i / nx, 0.0, sz * k / nz;
  m.triangles.resize(2 * nx * nz, 3);
  int t = 0;
  for (int i = 0; i < nx; ++i)
    for (int k = 0; k < nz; ++k) {
      const int a = id(i, k), b = id(i + 1, k), c = id(i + 1, k + 1), d = id(i, k + 1);
      if ((i + k) % 2 == 0) {
        m.triangles.row(t++) << a, d, c;
        m.triangles.row(t++) << a, c, b;
      } else {
        m.triangles.row(t++) << a, d, b;
        m.triangles.row(t++) << b, d, c;
      }
    }
  return m;
}

Eigen::VectorXd random_vector(int n, unsigned seed, double scale) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = scale * u(rng);
  return v;
}

Mat3 random_rotation(unsigned seed) {
  const Eigen::VectorXd r = random_vector(4, seed);
  return Eigen::Quaterniond(r[0], r[1], r[2], r[3]).normalized().toRotationMatrix();
}

Model cube_model(int n, double side, const SolidMaterial& mat, double dt, const Vec3& gravity) {
  const TetMesh mesh = box_tet_mesh(n, n, n, Vec3::Constant(side));
  ModelBuilder b;
  b.add_solid("cube", mesh.vertices, mesh.tets, mat);
  b.set_time_step(dt);
  b.set_gravity(gravity);
  return b.build();
}

Model sheet_model(int nx, int nz, double sx, double sz) {
  const TriMesh sheet = grid_sheet(nx, nz, sx, sz);
  ModelBuilder b;
  b.add_shell("sheet", sheet.vertices, sheet.triangles, {1e5, 0.3, 1e-3, 200.0, 1.0});
  b.set_time_step(0.01);
  return b.build();
}

State stretched_spinning(const Model& model, double stretch) {
  State s = model.rest_state();
  const Vec3 c = center_of_mass(model.masses(), s.x, 0, model.vertex_count());
  const Vec3 w(1.0, 4.0, 2.0), v(0.5, 0.2, -0.1);
  for (int i = 0; i < s.x.rows(); ++i) {
    s.x(i, 1) = c.y() + stretch * (s.x(i, 1) - c.y());
    s.v.row(i) = (v + w.cross(s.x.row(i).transpose() - c)).transpose();
  }
  return s;
}

}  // namespace impulse::testing
