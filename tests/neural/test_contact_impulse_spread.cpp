// ContactImpulseSpread (neural/contact_impulse_spread.hpp): a contact vertex's
// impulse shared over its closed k-ring in proportion to mass keeps its sum,
// stays inside the ring and never moves a pin.
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "neural/contact_impulse_spread.hpp"
#include "tests/support/test_meshes.hpp"

namespace impulse::testing {
namespace {

Model small_cube() {
  SolidMaterial mat;
  return cube_model(3, 0.3, mat, 0.01, Vec3(0, -9.81, 0));
}

TEST(ContactImpulseSpread, RingsFollowTheMeshEdges) {
  const Model model = small_cube();
  const MeshGraph g = build_mesh_graph(model);
  const ContactImpulseSpread one(g, model.masses(), 1), two(g, model.masses(), 2);
  std::set<int> neighbours{0};
  for (const auto& [a, b] : g.edges) {
    if (a == 0) neighbours.insert(b);
    if (b == 0) neighbours.insert(a);
  }
  const auto& ring = one.ring(0);
  EXPECT_EQ(ring.front(), 0) << "the vertex itself first";
  EXPECT_EQ(std::set<int>(ring.begin(), ring.end()), neighbours);
  EXPECT_EQ(ring.size(), neighbours.size()) << "no vertex twice";
  EXPECT_GT(two.ring(0).size(), ring.size()) << "two rings reach further";
  EXPECT_THROW(ContactImpulseSpread(g, model.masses(), 0), std::invalid_argument);
}

TEST(ContactImpulseSpread, KeepsTheImpulseSumInsideTheRingAndOffThePins) {
  const Model model = small_cube();
  const MeshGraph g = build_mesh_graph(model);
  const Eigen::VectorXd& m = model.masses();
  const ContactImpulseSpread spread(g, m, 2);
  std::mt19937 rng(5);
  std::normal_distribution<double> n01;
  Positions d = Positions::Zero(g.nodes, 3);
  const int contact[] = {0, 3, 7};
  for (int b : contact) d.row(b) << n01(rng), n01(rng), n01(rng);
  std::vector<char> pinned(g.nodes, 0);
  const int pin = spread.ring(0).back();  // in vertex 0's ring, not a contact vertex
  pinned[pin] = 1;
  const Positions delta = spread.spread(d, pinned);
  const Eigen::RowVector3d given = (d.array().colwise() * m.array()).colwise().sum();
  const Eigen::RowVector3d spread_sum = (delta.array().colwise() * m.array()).colwise().sum();
  EXPECT_LT((given - spread_sum).norm(), 1e-12 * given.norm()) << "sum_j m_j delta_j = sum_b m_b d_b";
  EXPECT_TRUE(delta.row(pin).isZero()) << "a pin receives nothing";
  std::set<int> reached;
  for (int b : contact) reached.insert(spread.ring(b).begin(), spread.ring(b).end());
  int moved = 0;
  for (int j = 0; j < g.nodes; ++j) {
    if (!delta.row(j).isZero()) ++moved;
    if (!reached.count(j)) {
      EXPECT_TRUE(delta.row(j).isZero()) << "vertex " << j << " is in no ring";
    }
  }
  EXPECT_GT(moved, 3) << "the impulse must be shared, not left on the contact vertices";
  EXPECT_LT(delta.row(0).norm(), d.row(0).norm()) << "the contact vertex keeps only its share";
  EXPECT_TRUE(spread.spread(Positions::Zero(g.nodes, 3), pinned).isZero());
}

}  // namespace
}  // namespace impulse::testing
