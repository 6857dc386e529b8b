// MomentumGNN's impulse assembly in parallel (neural/impulse_assembly.hpp) is
// bitwise the serial sum over edges, then hinges, for any thread count; the
// fused dihedral angle and gradient (sim/dihedral_angle.hpp) equal the
// separate functions.
#include <gtest/gtest.h>

#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include "neural/features.hpp"
#include "neural/impulse_assembly.hpp"
#include "neural/mesh_graph.hpp"
#include "tests/support/test_meshes.hpp"

namespace impulse::testing {
namespace {

/// The serial loops the assembly replaces: every edge in order, then every hinge.
Positions serial_sum(const MeshGraph& g, const Positions& edge_impulse, const std::vector<double>& hinge_weight,
                     const std::vector<HingeGradient>& gradient) {
  Positions sum = Positions::Zero(g.nodes, 3);
  for (size_t e = 0; e < g.edges.size(); ++e) {
    sum.row(g.edges[e][0]) += edge_impulse.row(e);
    sum.row(g.edges[e][1]) -= edge_impulse.row(e);
  }
  for (size_t h = 0; h < g.hinges.size(); ++h)
    for (int k = 0; k < 4; ++k) sum.row(g.hinges[h][k]) += hinge_weight[h] * gradient[h].segment<3>(3 * k).transpose();
  return sum;
}

TEST(ImpulseAssembly, IsBitwiseTheSerialSumForAnyThreadCount) {
  const Model model = sheet_model(12, 9, 0.6, 0.45);
  const MeshGraph g = build_mesh_graph(model);
  ASSERT_GT(g.hinges.size(), 100u);
  Positions x = model.rest_positions();
  flat(x) += random_vector(int(x.size()), 3, 0.02);  // bent: nonzero hinge gradients
  std::vector<double> deviation;
  std::vector<HingeGradient> gradient;
  hinge_geometry(g, x, &deviation, &gradient);
  Positions edge_impulse(g.edges.size(), 3);
  flat(edge_impulse) = random_vector(int(edge_impulse.size()), 4, 1.0);
  const Eigen::VectorXd w = random_vector(int(g.hinges.size()), 5, 1.0);
  const std::vector<double> hinge_weight(w.data(), w.data() + w.size());
  const Positions expected = serial_sum(g, edge_impulse, hinge_weight, gradient);
  ASSERT_GT(expected.cwiseAbs().maxCoeff(), 0.1);
  const ImpulseAssembly assembly(g);
  for (int threads : {1, 2, 5}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    tbb::task_arena arena(threads);
    Positions impulse;
    arena.execute([&] { assembly.assemble(edge_impulse, hinge_weight, gradient, &impulse); });
    EXPECT_EQ(impulse, expected) << threads << " threads";
  }
  // Solids: no hinge terms.
  Positions stretch_only;
  assembly.assemble(edge_impulse, {}, {}, &stretch_only);
  EXPECT_EQ(stretch_only, serial_sum(g, edge_impulse, std::vector<double>(g.hinges.size(), 0.0), gradient));
}

TEST(DihedralAngle, AngleAndGradientTogetherEqualTheSeparateFunctions) {
  for (unsigned seed = 1; seed <= 10; ++seed) {
    const Eigen::VectorXd r = random_vector(12, seed, 1.0);
    Vec3 p[4] = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.3, 0.8, 0.1), Vec3(0.6, -0.7, 0.2)};
    for (int k = 0; k < 4; ++k) p[k] += 0.2 * r.segment<3>(3 * k);
    double theta = 0;
    HingeGradient g;
    ASSERT_TRUE(dihedral_angle_and_gradient<double>(p[0], p[1], p[2], p[3], &theta, &g));
    const HingeGradient expected = dihedral_angle_gradient<double>(p[0], p[1], p[2], p[3]);
    ASSERT_GT(expected.norm(), 0.1);
    EXPECT_NEAR(theta, dihedral_angle<double>(p[0], p[1], p[2], p[3]), 1e-14);
    EXPECT_LT((g - expected).norm(), 1e-14 * expected.norm());
  }
  // A degenerate hinge (x2 on the edge's line) reports itself and writes nothing.
  double theta = 7.0;
  HingeGradient g = HingeGradient::Constant(3.0);
  EXPECT_FALSE(dihedral_angle_and_gradient<double>(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.5, 0, 0), Vec3(0.2, 1, 0),
                                                   &theta, &g));
  EXPECT_EQ(theta, 7.0);
  EXPECT_EQ(g, HingeGradient::Constant(3.0));
}

}  // namespace
}  // namespace impulse::testing
