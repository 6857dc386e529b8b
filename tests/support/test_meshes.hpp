#pragma once
// Small structured meshes for unit tests (scenes use Gmsh-generated ones).
#include "mesh/tet_mesh_io.hpp"
#include "sim/model_builder.hpp"

namespace impulse::testing {

/// Box [0,size]^3 split into n^3 cubes of 6 positively oriented tets each.
TetMesh box_tet_mesh(int nx, int ny, int nz, const Vec3& size);
/// Sheet in the x-z plane (y = 0) of size sx by sz with nx by nz quads, each
/// split in two triangles with alternating diagonals.
TriMesh grid_sheet(int nx, int nz, double sx, double sz);

/// Deterministic random generator used by the tests.
Eigen::VectorXd random_vector(int n, unsigned seed, double scale = 1.0);
/// Random rotation matrix.
Mat3 random_rotation(unsigned seed);

/// A single-body model of a soft cube (side 'side' m, n cells per side).
Model cube_model(int n, double side, const SolidMaterial& mat, double dt, const Vec3& gravity);
/// A free grid_sheet of the paper cloth's material (E 1e5 Pa, nu 0.3, 1 mm
/// thick, 200 kg/m^3, bending 1), dt 0.01 s, no gravity.
Model sheet_model(int nx, int nz, double sx, double sz);
/// The model's rest state stretched along y by `stretch` (1.1: 10 %) about its
/// centre of mass and spinning: v = (0.5, 0.2, -0.1) + (1, 4, 2) x (x - c).
State stretched_spinning(const Model& model, double stretch);

}  // namespace impulse::testing
