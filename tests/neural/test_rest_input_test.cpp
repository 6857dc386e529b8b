// RestInputTest (neural/rest_input_test.hpp): the skip_at_rest test from
// bounds on the raw geometry. It must never accept a state whose built inputs
// differ from the rest pass's in any bit, and it must accept a rigidly moved
// rest body (else it would be a test that never fires).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "io/weights_file.hpp"
#include "neural/features.hpp"
#include "neural/rest_input_test.hpp"
#include "sim/model_builder.hpp"
#include "tests/support/test_meshes.hpp"

namespace impulse::testing {
namespace {

/// MomentumGNN weights normalized like trained ones (the shipped cloth
/// weights: strain means 2.9e-3 and 2.3e-3, the dihedral's -5.6e-4; a volume
/// ratio's mean just below 1).
NetworkWeights trained_like_weights(NetworkBody body, bool volume_ratio) {
  NetworkWeights w = random_weights(NetworkKind::MomentumGnn, body, 8, 2, 3, 1.0, volume_ratio, false);
  w.edge_mean.setConstant(-1.4f);
  w.edge_std.setConstant(0.2f);
  w.edge_mean[1] = 2.9e-3f;
  w.edge_std[1] = 1.1e-2f;
  w.edge_mean[2] = 2.3e-3f;
  w.edge_std[2] = 9.7e-3f;
  if (body == NetworkBody::Shell) {
    w.edge_mean[3] = -5.6e-4f;
    w.edge_std[3] = 0.18f;
  }
  if (volume_ratio) {
    w.edge_mean[w.volume_ratio_column()] = 0.993f;
    w.edge_std[w.volume_ratio_column()] = 0.02f;
  }
  return w;
}

/// The exact test: the inputs built as the stepper builds them, compared with
/// the rest pass's bit for bit (the layer geometry normalizes the same values
/// with the same columns, so the edge features decide it).
bool built_inputs_are_rest(const MeshGraph& g, const NetworkWeights& w, const Positions& x_m,
                           const Positions& x_start) {
  const MomentumGnnEdgeFeatures features(g, w);
  std::vector<double> strain_m, strain_n, dihedral(g.edges.size(), 0.0), ratio(g.edges.size(), 1.0);
  edge_geometry(g, x_m, &strain_m, w.body == NetworkBody::Shell ? &dihedral : nullptr);
  edge_geometry(g, x_start, &strain_n, nullptr);
  if (w.reads_volume_ratio()) edge_min_volume_ratio(g, x_m, &ratio);
  MatrixF f;
  features.fill(strain_m, strain_n, dihedral, ratio, &f);
  return std::memcmp(f.data(), features.rest().data(), sizeof(float) * size_t(f.size())) == 0;
}

/// The rest shape rotated by `rotation` about its first vertex and moved by `shift`.
Positions moved_rigidly(const Positions& rest, const Mat3& rotation, const Vec3& shift) {
  Positions x = rest;
  const Vec3 o = rest.row(0).transpose();
  for (int i = 0; i < x.rows(); ++i) x.row(i) = (o + shift + rotation * (rest.row(i).transpose() - o)).transpose();
  return x;
}

/// A sheet whose rest shape is bent onto a cylinder of radius 0.4 m: nonzero
/// rest dihedral angles, so the hinge bound is tested about theta_rest != 0.
Model curved_sheet_model() {
  TriMesh sheet = grid_sheet(6, 6, 0.5, 0.5);
  for (int i = 0; i < sheet.vertices.rows(); ++i) {
    const double s = sheet.vertices(i, 0) / 0.4;
    sheet.vertices(i, 0) = 0.4 * std::sin(s);
    sheet.vertices(i, 1) = 0.4 * (1.0 - std::cos(s));
  }
  ModelBuilder b;
  b.add_shell("curved", sheet.vertices, sheet.triangles, {1e5, 0.3, 1e-3, 200.0, 1.0});
  b.set_time_step(0.01);
  return b.build();
}

struct Case {
  const char* name;
  Model model;
  NetworkWeights weights;
};

std::vector<Case> cases() {
  std::vector<Case> c;
  c.push_back({"flat sheet", sheet_model(6, 6, 0.5, 0.5), trained_like_weights(NetworkBody::Shell, false)});
  c.push_back({"curved sheet", curved_sheet_model(), trained_like_weights(NetworkBody::Shell, false)});
  c.push_back({"cube", cube_model(3, 0.3, {1e5, 0.3, 1000.0}, 0.01, Vec3::Zero()),
               trained_like_weights(NetworkBody::Solid, false)});
  c.push_back({"cube, volume ratio", cube_model(3, 0.3, {1e5, 0.3, 1000.0}, 0.01, Vec3::Zero()),
               trained_like_weights(NetworkBody::Solid, true)});
  return c;
}

float normalized(const NetworkWeights& w, double v, int column) { return normalized_edge_feature(w, v, column); }

TEST(RestPreimage, EndsAreTheLastDoublesThatNormalizeToTheRestValue) {
  const NetworkWeights w = trained_like_weights(NetworkBody::Solid, true);
  for (const auto& [column, rest] : std::vector<std::pair<int, double>>{{1, 0.0}, {2, 0.0}, {w.volume_ratio_column(), 1.0}}) {
    SCOPED_TRACE("column " + std::to_string(column));
    const RestPreimage p = rest_preimage(w, column, rest);
    ASSERT_TRUE(p.usable);
    EXPECT_LT(p.lo, rest);
    EXPECT_GT(p.hi, rest);
    EXPECT_GT(p.half_width(rest), 1e-12) << "a trained mean leaves an interval far wider than rounding";
    EXPECT_LT(p.half_width(rest), 1e-6);
    const float r = normalized(w, rest, column);
    EXPECT_EQ(normalized(w, p.lo, column), r);
    EXPECT_EQ(normalized(w, p.hi, column), r);
    EXPECT_NE(normalized(w, std::nextafter(p.lo, -1e300), column), r);
    EXPECT_NE(normalized(w, std::nextafter(p.hi, 1e300), column), r);
  }
}

TEST(RestPreimage, AColumnWhoseRestValueNormalizesToZeroIsNotUsed) {
  NetworkWeights w = trained_like_weights(NetworkBody::Solid, false);
  w.edge_mean[1] = 0.0f;  // strain 0 -> +0, -1e-300 -> -0: no interval has the rest value's bits
  EXPECT_FALSE(rest_preimage(w, 1, 0.0).usable);
  const Model cube = cube_model(3, 0.3, {1e5, 0.3, 1000.0}, 0.01, Vec3::Zero());
  const MeshGraph g = build_mesh_graph(cube);
  const Positions x = cube.rest_state().x;
  EXPECT_FALSE(RestInputTest(g, w).holds(x, x)) << "unusable columns leave every state to the exact test";
}

TEST(RestInputTest, HoldsForARigidlyMovedRestBodyWhereTheBuiltInputsAreTheRestInputs) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    const MeshGraph g = build_mesh_graph(c.model);
    const RestInputTest test(g, c.weights);
    const Positions rest = c.model.rest_state().x;
    const Positions start = moved_rigidly(rest, Mat3::Identity(), Vec3(0.3, -4.7, 1.1));
    const Positions x_m = moved_rigidly(rest, Mat3::Identity(), Vec3(0.3, -4.8, 1.1));
    ASSERT_TRUE(built_inputs_are_rest(g, c.weights, x_m, start));
    EXPECT_TRUE(test.holds(x_m, start)) << "a falling undeformed body";
    const Positions turned = moved_rigidly(rest, random_rotation(5), Vec3(-2.0, 3.0, 0.5));
    if (built_inputs_are_rest(g, c.weights, turned, turned)) EXPECT_TRUE(test.holds(turned, turned)) << "turned";
  }
}

// Vertex noise from far below to far above the intervals (relative 1e-16 to
// 1e-6 of the body's size): every state the bounds accept must have the rest
// inputs bit for bit, and both answers must occur.
TEST(RestInputTest, NeverHoldsWhereTheBuiltInputsDifferFromTheRestInputs) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    const MeshGraph g = build_mesh_graph(c.model);
    const RestInputTest test(g, c.weights);
    const Positions rest = moved_rigidly(c.model.rest_state().x, random_rotation(2), Vec3(0.2, -1.3, 0.7));
    std::mt19937 rng(17);
    std::normal_distribution<double> noise(0.0, 1.0);
    int held = 0, refused = 0, exact_only = 0;
    for (int trial = 0; trial < 400; ++trial) {
      const double scale = 0.5 * std::pow(10.0, -16.0 + 10.0 * trial / 399.0);
      Positions x_m = rest, start = rest;
      const int moved = trial % 3 == 0 ? -1 : int(rng() % unsigned(rest.rows()));  // all, or one vertex
      for (int i = 0; i < rest.rows(); ++i)
        for (int k = 0; k < 3; ++k) {
          if (moved < 0 || i == moved) x_m(i, k) += scale * noise(rng);
          if (trial % 2 && (moved < 0 || i == moved)) start(i, k) += scale * noise(rng);
        }
      const bool exact = built_inputs_are_rest(g, c.weights, x_m, start);
      const bool holds = test.holds(x_m, start);
      ASSERT_TRUE(!holds || exact) << "accepted a state whose inputs differ, trial " << trial << ", scale " << scale;
      held += holds;
      refused += !exact;
      exact_only += exact && !holds;
    }
    EXPECT_GT(held, 50);
    EXPECT_GT(refused, 50);
    EXPECT_LT(exact_only, 80) << "the bounds give away at most a factor 2 of each interval";
  }
}

TEST(RestInputTest, TheShippedMomentumGnnWeightsHaveUsableIntervals) {
  for (const char* file : {"momentum_gnn_cloth.h5", "momentum_gnn_solid.h5"}) {
    SCOPED_TRACE(file);
    const NetworkWeights w = read_weights(std::string(IMPULSE_ASSETS_DIR) + "/weights/" + file);
    const Model m = w.body == NetworkBody::Shell ? sheet_model(6, 6, 0.5, 0.5)
                                                 : cube_model(3, 0.3, {1e5, 0.3, 1000.0}, 0.01, Vec3::Zero());
    const MeshGraph g = build_mesh_graph(m);
    const Positions rest = m.rest_state().x;
    const Positions x_m = moved_rigidly(rest, Mat3::Identity(), Vec3(0.1, -4.9, 0.0));
    EXPECT_TRUE(RestInputTest(g, w).holds(x_m, rest));
    EXPECT_GT(rest_preimage(w, 1, 0.0).half_width(0.0), 1e-12);
  }
}

}  // namespace
}  // namespace impulse::testing
