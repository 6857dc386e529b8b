// MomentumGNN conserves linear and angular momentum by construction; the
// MeshGraphNets baseline does not. Random weights scaled so that the network's
// corrections are large (a sizeable fraction of the rest edge length per step).
#include <gtest/gtest.h>

#include "neural/mesh_graph_net_stepper.hpp"
#include "neural/momentum_gnn_stepper.hpp"
#include "sim/diagnostics.hpp"
#include "tests/support/test_meshes.hpp"

namespace impulse::testing {
namespace {

Model free_cube() { return cube_model(2, 0.2, {1e5, 0.3, 1000.0}, 0.01, Vec3::Zero()); }

Model free_sheet() { return sheet_model(4, 4, 0.4, 0.4); }

State spinning(const Model& m) {
  State s = m.rest_state();
  const Vec3 c = center_of_mass(m.masses(), s.x, 0, m.vertex_count());
  const Vec3 v(0.3, -0.1, 0.2), w(1.0, 2.0, -1.5);
  for (int i = 0; i < s.x.rows(); ++i) s.v.row(i) = (v + w.cross(s.x.row(i).transpose() - c)).transpose();
  return s;
}

struct Momenta {
  Vec3 P, L_origin, L_com, com;
};
Momenta momenta(const Model& m, const State& s) {
  const int n = m.vertex_count();
  Momenta r;
  r.P = linear_momentum(m.masses(), s.v, 0, n);
  r.com = center_of_mass(m.masses(), s.x, 0, n);
  r.L_origin = angular_momentum(m.masses(), s.x, s.v, Vec3::Zero(), 0, n);
  r.L_com = angular_momentum(m.masses(), s.x, s.v, r.com, 0, n);
  return r;
}

// Decoder output scales. `large`: corrections of a good fraction of the rest
// edge length per step, for the per-step checks. Random decoders push the same
// way every step, so the mesh grows steadily; `bounded` (still far above
// rounding) keeps that growth to tens of sizes over 1000 steps, so that the
// accumulated drift measures conservation rather than the rounding of
// coordinates that have grown ten-thousandfold.
double large_scale(NetworkBody body) { return body == NetworkBody::Solid ? 0.3 : 0.02; }
double bounded_scale(NetworkBody body) { return body == NetworkBody::Solid ? 0.03 : 0.002; }

/// The network's own conservation: without the line search, which would cut
/// these random steps back towards the momentum step (and keep momentum too).
NeuralOptions network_only(bool projection) {
  NeuralOptions o;
  o.velocity_projection = projection;
  o.line_search = false;
  return o;
}

std::unique_ptr<NeuralStepper> gnn(NetworkBody body, bool projection, double scale, bool volume_ratio = false,
                                   bool rest_anchored = false) {
  NetworkWeights w = random_weights(NetworkKind::MomentumGnn, body, 16, 3, 7, scale, volume_ratio);
  w.rest_anchored = rest_anchored;
  return std::make_unique<MomentumGnnStepper>(std::make_shared<const NetworkWeights>(std::move(w)),
                                              network_only(projection));
}

struct Drift {
  double per_step_P = 0, per_step_L = 0, per_step_Lc = 0, per_step_com = 0;  // relative, worst step
  double total_P = 0, total_L = 0;                                          // relative, after all steps
  double largest_correction = 0;  // max |x_{n+1} - x_m| / rest length over the run
  double final_extent = 0;        // bounding-box diagonal at the end (m)
};

/// Relative drift uses docs/design.md's scales, M R / dt and M R^2 / dt, with R the
/// bounding radius of the current configuration about the origin: random
/// weights pump energy in, the mesh grows over 1000 steps, and rounding grows
/// with the coordinates, not with any failure to conserve.
double radius(const State& s) { return s.x.rowwise().norm().maxCoeff(); }

Drift run(const Model& m, Stepper* stepper, int steps) {
  State s = spinning(m), next;
  const Momenta m0 = momenta(m, s);
  const double M = m.total_mass(), dt = m.dt();
  Drift d;
  for (int n = 0; n < steps; ++n) {
    const Momenta before = momenta(m, s);
    const double R = std::max(radius(s), 0.1);
    const double P_scale = M * R / dt, L_scale = M * R * R / dt, Lc_scale = L_scale;
    stepper->step(m, s, &next);
    const Positions x_m = s.x + m.dt() * s.v;
    d.largest_correction = std::max(d.largest_correction, (next.x - x_m).rowwise().norm().maxCoeff() / 0.1);
    std::swap(s, next);
    const Momenta after = momenta(m, s);
    d.per_step_P = std::max(d.per_step_P, (after.P - before.P).norm() / P_scale);
    d.per_step_L = std::max(d.per_step_L, (after.L_origin - before.L_origin).norm() / L_scale);
    d.per_step_Lc = std::max(d.per_step_Lc, (after.L_com - before.L_com).norm() / Lc_scale);
    // The centre of mass moves uniformly: c_{n+1} - c_n = dt P / M.
    const Vec3 expected = before.com + m.dt() * before.P / m.total_mass();
    d.per_step_com = std::max(d.per_step_com, (after.com - expected).norm() / R);
  }
  // Totals against the initial scales M R_0 / dt and M R_0^2 / dt (docs/design.md).
  const double R0 = std::max(radius(spinning(m)), 0.1);
  const double P_scale = M * R0 / dt, Lc_scale = M * R0 * R0 / dt;
  const Momenta end = momenta(m, s);
  d.final_extent = (s.x.colwise().maxCoeff() - s.x.colwise().minCoeff()).norm();
  d.total_P = (end.P - m0.P).norm() / P_scale;
  d.total_L = (end.L_com - m0.L_com).norm() / Lc_scale;
  EXPECT_TRUE(s.x.allFinite());
  return d;
}

// "solid", "shell", "solid_volume_ratio" (a solid network that also reads
// the volume-ratio input: still impulses along edges, so still conserving), and
// "solid_anchored", "shell_anchored" (rest anchoring: the same impulses with
// other per-edge weights).
class MomentumGnnConservation : public ::testing::TestWithParam<std::string> {
 protected:
  NetworkBody body() const { return GetParam().rfind("shell", 0) == 0 ? NetworkBody::Shell : NetworkBody::Solid; }
  Model model() const { return body() == NetworkBody::Solid ? free_cube() : free_sheet(); }
  std::unique_ptr<NeuralStepper> stepper(bool projection, double scale) const {
    return gnn(body(), projection, scale, GetParam() == "solid_volume_ratio",
               GetParam().find("_anchored") != std::string::npos);
  }
};

TEST_P(MomentumGnnConservation, ConservesMomentumPerStepWithLargeCorrections) {
  const Model m = model();
  auto gnn = stepper(true, large_scale(body()));
  const Drift d = run(m, gnn.get(), 100);
  std::cout << "  largest correction " << d.largest_correction << " rest lengths; per-step drift P "
            << d.per_step_P << " L " << d.per_step_L << " L_com " << d.per_step_Lc << "\n";
  EXPECT_GT(d.largest_correction, 0.1) << "the corrections must be large for the test to mean anything";
  EXPECT_LT(d.per_step_P, 1e-12);
  EXPECT_LT(d.per_step_L, 1e-12);
  EXPECT_LT(d.per_step_Lc, 1e-12);
  EXPECT_LT(d.per_step_com, 1e-12);
}

TEST_P(MomentumGnnConservation, ConservesMomentumOver1000StepsWithProjection) {
  // A random network that reads the volume ratio feeds its own expansion back
  // (J grows as the cube of the size): the cube is 1 km across after 1000 steps
  // even with 1/30 of the decoder scale, and totals against the initial scale
  // then measure rounding at km coordinates. Its per-step conservation is
  // checked above and below.
  if (GetParam() == "solid_volume_ratio") GTEST_SKIP() << "a random volume-ratio network does not stay bounded";
  const Model m = model();
  auto gnn = stepper(true, bounded_scale(body()));
  const double extent0 = (m.rest_positions().colwise().maxCoeff() - m.rest_positions().colwise().minCoeff()).norm();
  const Drift d = run(m, gnn.get(), 1000);
  std::cout << "  largest correction " << d.largest_correction << " rest lengths, final extent "
            << d.final_extent << " m; per-step drift P "
            << d.per_step_P << " L " << d.per_step_L << " L_com " << d.per_step_Lc << "; after 1000 steps P "
            << d.total_P << " L " << d.total_L << "\n";
  EXPECT_GT(d.largest_correction, 1e-3) << "the corrections must be far above rounding";
  std::cout << "  (extent grew from " << extent0 << " m to " << d.final_extent
            << " m: random decoders push every step)\n";
  EXPECT_LT(d.per_step_P, 1e-12);
  EXPECT_LT(d.per_step_L, 1e-12);
  EXPECT_LT(d.total_P, 1e-10);
  EXPECT_LT(d.total_L, 1e-10);
}

TEST_P(MomentumGnnConservation, WithoutProjectionLinearMomentumHoldsAndAngularDriftsSlowly) {
  const Model m = model();
  auto gnn = stepper(false, bounded_scale(body()));
  const Drift d = run(m, gnn.get(), 1000);
  std::cout << "  without velocity projection: per-step P " << d.per_step_P << ", angular momentum "
            << "drift after 1000 steps " << d.total_L << " (relative; the paper's ablation, sec. 5.5)\n";
  RecordProperty("angular_drift_1000_steps_without_projection", std::to_string(d.total_L));
  EXPECT_LT(d.per_step_P, 1e-12);
  EXPECT_LT(d.per_step_com, 1e-12);
  EXPECT_GT(d.total_L, 1e-12) << "finite-difference velocities do not conserve angular momentum";
}

INSTANTIATE_TEST_SUITE_P(Bodies, MomentumGnnConservation,
                         ::testing::Values("solid", "shell", "solid_volume_ratio", "solid_anchored",
                                           "shell_anchored"),
                         [](const auto& info) { return info.param; });

TEST(MeshGraphNetConservation, DriftsWithoutProjection) {
  const Model m = free_cube();
  auto w = std::make_shared<const NetworkWeights>(
      random_weights(NetworkKind::MeshGraphNet, NetworkBody::Solid, 16, 3, 7, 1.0));
  MeshGraphNetStepper mgn(w, network_only(false));
  const Drift d = run(m, &mgn, 300);
  std::cout << "  mgn drift after 300 steps: P " << d.total_P << " L " << d.total_L << "\n";
  EXPECT_GT(d.total_P, 1e-3);
  EXPECT_GT(d.total_L, 1e-3);
  MeshGraphNetStepper mgn_vp(w, network_only(true));
  const Drift p = run(m, &mgn_vp, 300);
  EXPECT_LT(p.per_step_P, 1e-10) << "projection restores linear momentum";
  EXPECT_LT(p.per_step_L, 1e-10) << "and angular momentum about the origin";
}

}  // namespace
}  // namespace impulse::testing
