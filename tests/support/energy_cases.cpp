#include "tests/support/energy_cases.hpp"

#include "sim/gravity_energy.hpp"
#include "sim/inertia_energy.hpp"
#include "sim/materials/discrete_shell_bending.hpp"
#include "sim/materials/neo_hookean.hpp"
#include "sim/materials/stvk_membrane.hpp"
#include "tests/support/test_meshes.hpp"

namespace impulse::testing {

std::vector<EnergyCase> all_energy_cases() {
  std::vector<EnergyCase> cases;
  const TetMesh cube = box_tet_mesh(2, 2, 2, Vec3(0.3, 0.2, 0.25));
  SolidMaterial solid{2e5, 0.42, 1000.0};
  cases.push_back({"neo_hookean", cube.vertices,
                   std::make_shared<NeoHookeanEnergy>(cube.vertices, cube.tets, solid), true});

  const TriMesh sheet = grid_sheet(3, 3, 0.4, 0.3);
  ShellMaterial shell{1e6, 0.3, 1e-3, 300.0, 1.0};
  cases.push_back({"stvk_membrane", sheet.vertices,
                   std::make_shared<StvkMembraneEnergy>(sheet.vertices, sheet.triangles, shell),
                   true});
  // Bending from a curved rest shape, so rest angles are nonzero.
  Positions curved = sheet.vertices;
  for (int i = 0; i < curved.rows(); ++i)
    curved(i, 1) = 0.3 * curved(i, 0) * curved(i, 0) + 0.1 * curved(i, 2) * curved(i, 0);
  cases.push_back(
      {"discrete_shell_bending", curved,
       std::make_shared<DiscreteShellBendingEnergy>(curved, sheet.triangles, shell), true});

  Eigen::VectorXd masses = (random_vector(cube.vertices.rows(), 7).array() + 2.0).matrix();
  cases.push_back({"gravity", cube.vertices,
                   std::make_shared<GravityEnergy>(masses, Vec3(0.3, -9.81, 0.1)), false});
  auto inertia = std::make_shared<InertiaEnergy>(masses, 0.01);
  Positions target = cube.vertices;
  flat(target) += random_vector(target.size(), 11, 0.01);
  inertia->set_target(target);
  cases.push_back({"inertia", cube.vertices, inertia, false});
  return cases;
}

Positions deformed_state(const Positions& rest, unsigned seed, double scale, double noise) {
  const Mat3 R = random_rotation(seed);
  Mat3 A = Mat3::Identity() * scale;
  A += Eigen::Map<const Mat3>(random_vector(9, seed + 1, 0.1).data());
  const Vec3 shift = random_vector(3, seed + 2);
  Positions x(rest.rows(), 3);
  const double extent = (rest.colwise().maxCoeff() - rest.colwise().minCoeff()).norm();
  const Eigen::VectorXd jitter = random_vector(rest.size(), seed + 3, noise * extent);
  for (int i = 0; i < rest.rows(); ++i)
    x.row(i) = (R * A * rest.row(i).transpose() + shift).transpose() +
               jitter.segment<3>(3 * i).transpose();
  return x;
}

}  // namespace impulse::testing
