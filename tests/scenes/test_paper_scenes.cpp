// The expected outcome of every paper scene (scenes/paper/*.json, each scene's
// description field says what it is), checked per stepper. Built three times: the
// short version (label "unit", in CI) runs the cheap scenes in full and the
// expensive ones for their first steps; with IMPULSE_PAPER_FULL (label
// "paper", `ctest -L paper`) every scene runs for its whole duration; with
// IMPULSE_PAPER_BF16 as well (label "bf16") the network steppers run their
// products in bf16 (docs/performance.md, "bf16 products").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "neural/matrix_product.hpp"
#include "sim/momentum_drift.hpp"
#include "tests/scenes/paper_scene_rollout.hpp"

namespace impulse::testing {
namespace {

#ifdef IMPULSE_PAPER_FULL
constexpr bool kFull = true;
#else
constexpr bool kFull = false;
#endif

#ifdef IMPULSE_PAPER_BF16
// The stepper refuses bf16 on a CPU without AVX-512 BF16: every test skips there.
class Bf16Cpu : public ::testing::Environment {
  void SetUp() override {
    if (!bf16_products_supported()) GTEST_SKIP() << "this CPU has no AVX-512 BF16";
  }
};
const ::testing::Environment* const bf16_cpu = ::testing::AddGlobalTestEnvironment(new Bf16Cpu);
#endif

// Every outcome holds with the shipped weights since 2026-12-16 (tennis_ball
// with its contact options, docs/scenes.md). An outcome a change of weights
// misses stays here and fails: mark it missed in docs/scenes.md, not by
// disabling it.

std::filesystem::path scene(const std::string& name) {
  return std::filesystem::path(IMPULSE_PAPER_SCENES_DIR) / (name + ".json");
}

// ---- cloth_release: no lateral drift --------------------------------------

void expect_no_lateral_drift(const std::string& stepper) {
  const SceneRollout r = roll_out(scene("cloth_release"), stepper);
  const double mass = r.scene.model.masses().segment(r.first_vertex, r.vertex_end - r.first_vertex).sum();
  double worst = 0.0;
  for (size_t k = 0; k < r.states.size(); ++k) {
    const Vec3 v = r.linear_momentum(k) / mass;
    worst = std::max(worst, std::hypot(v.x(), v.z()));
  }
  std::printf("cloth_release %s: max horizontal COM velocity %.3g m/s, fall %.4f m\n", stepper.c_str(), worst,
              r.com(0).y() - r.com(r.states.size() - 1).y());
  EXPECT_LT(worst, 1e-9) << stepper << ": horizontal centre-of-mass velocity (m/s)";
  // It falls: for the steppers that keep momentum exactly (the centre of mass
  // then moves as IE's: g dt^2 n (n + 1) / 2 = 4.954 m in 100 steps).
  if (stepper != "mgn-vp") {
    EXPECT_NEAR(r.com(0).y() - r.com(r.states.size() - 1).y(), 4.954, 0.01) << stepper;
  }
}

TEST(PaperScenes, ClothReleaseFallsWithoutLateralDrift_ie) { expect_no_lateral_drift("ie"); }
TEST(PaperScenes, ClothReleaseFallsWithoutLateralDrift_momentum_gnn) { expect_no_lateral_drift("momentum-gnn"); }
TEST(PaperScenes, ClothReleaseFallsWithoutLateralDrift_mgn_vp) { expect_no_lateral_drift("mgn-vp"); }

// ---- armadillo: momentum stays zero ---------------------------------------

struct ArmadilloDrift {
  double linear = 0, angular = 0;  ///< relative (docs/design.md scales)
  double com_move = 0, radius = 0;  ///< m
  double final_kinetic = 0;         ///< J
};

ArmadilloDrift armadillo_drift(const std::string& stepper, int short_steps) {
  const SceneRollout r = roll_out(scene("armadillo"), stepper, kFull ? 0 : short_steps);
  MomentumDriftTracker tracker(r.scene.model, r.states[0], false);
  ArmadilloDrift a;
  for (size_t k = 1; k < r.states.size(); ++k) {
    EXPECT_TRUE(r.states[k].x.allFinite()) << stepper << ": not finite at step " << k;
    tracker.add(r.states[k]);
    a.com_move = std::max(a.com_move, (r.com(k) - r.com(0)).norm());
  }
  const MomentumDrift& d = tracker.drift();
  a.linear = d.max_linear_rel();
  a.angular = d.max_angular_rel();
  a.radius = d.linear_scale * r.scene.model.dt() / r.scene.model.masses().sum();  // R
  a.final_kinetic = r.kinetic(r.states.size() - 1);
  std::printf("armadillo %s (%zu steps): linear drift %.3g, angular drift %.3g (relative), COM moved %.3g m\n",
              stepper.c_str(), r.states.size() - 1, a.linear, a.angular, a.com_move);
  return a;
}

TEST(PaperScenes, ArmadilloKeepsZeroMomentumAndCentreOfMass_momentum_gnn) {
  const ArmadilloDrift a = armadillo_drift("momentum-gnn", 4);
  EXPECT_LT(a.linear, 1e-9);
  EXPECT_LT(a.angular, 1e-9);
  EXPECT_LT(a.com_move, 1e-9 * a.radius) << "centre of mass moved (m)";
  EXPECT_GT(a.final_kinetic, 1e-3) << "not moving: the twist should unwind";
}

// What MeshGraphNets does on the same scene (reported, issue 8): without the
// velocity projection it gains momentum; mgn-vp's projected velocities keep it.
TEST(PaperScenes, ArmadilloMomentumIsReported_mgn) {
  EXPECT_GT(armadillo_drift("mgn", 4).linear, 1e-9) << "mgn is expected to drift";
}
TEST(PaperScenes, ArmadilloMomentumIsReported_mgn_vp) { armadillo_drift("mgn-vp", 4); }

// ---- tennis_ball: decreasing bounces, stays on the table -------------------

void expect_decreasing_bounces(const std::string& stepper) {
  const SceneRollout r = roll_out(scene("tennis_ball"), stepper);
  const size_t last = r.states.size() - 1;
  const double rest = r.com(last).y();
  std::vector<double> bounces;  // apex heights above the final rest height
  for (size_t k = 1; k < last; ++k) {
    const double y = r.com(k).y();
    const bool apex = y > r.com(k - 1).y() && y >= r.com(k + 1).y();
    if (apex && y - rest > 0.005 && r.states[k].t > 0.2) bounces.push_back(y - rest);
  }
  std::printf("tennis_ball %s: rest height of the centre %.4f m; bounce apexes above it (m):", stepper.c_str(), rest);
  for (double b : bounces) std::printf(" %.4f", b);
  std::printf("\n");
  ASSERT_GE(bounces.size(), 2u) << stepper << ": fewer than two bounces above 5 mm";
  for (size_t b = 1; b < bounces.size(); ++b)
    EXPECT_LT(bounces[b], bounces[b - 1]) << stepper << ": bounce " << b << " is not lower than the one before";
  // On the table: its top is at y = 0.8 m and it spans |x|, |z| < 0.6 m.
  for (size_t k = 0; k <= last; ++k) {
    const Vec3 c = r.com(k);
    ASSERT_GT(c.y(), 0.8) << stepper << ": the ball's centre fell below the table top at step " << k;
    ASSERT_LT(std::max(std::abs(c.x()), std::abs(c.z())), 0.6) << stepper << ": off the table at step " << k;
  }
  EXPECT_LT(rest - 0.8, 0.16) << stepper << ": not resting on the table at the end";
  // A ball, not a crumpled one: no tet inside out at the end (a rollout can
  // bounce "correctly" with its elements inverted: python3 -m impulse.inversion).
  // (The elastic energies' own test, det F <= 0, as Newton's line search uses.)
  long inverted = 0;
  std::vector<char> marks;
  for (const auto& energy : r.scene.model.internal_energies()) {
    energy->mark_inverted(r.states[last].x, &marks);
    inverted += std::count(marks.begin(), marks.end(), char(1));
  }
  const long tets = r.scene.model.bodies()[0].tets.rows();
  std::printf("tennis_ball %s: %ld of %ld tets inverted at the end\n", stepper.c_str(), inverted, tets);
  EXPECT_EQ(inverted, 0) << stepper << ": the ball ends with tets inside out";
}

TEST(PaperScenes, TennisBallBouncesLowerEachTimeAndStaysOnTheTable_ie) { expect_decreasing_bounces("ie"); }
TEST(PaperScenes, TennisBallBouncesLowerEachTimeAndStaysOnTheTable_momentum_gnn) {
  expect_decreasing_bounces("momentum-gnn");
}

// ---- basket: the ball's centre passes down through the ring -----------------

void expect_basket(const std::string& stepper) {
  const SceneRollout r = roll_out(scene("basket"), stepper);
  const Vec3 hoop(3.0, 3.05, 0.0);
  const double inner_radius = 0.35 - 0.02;
  bool scored = false;
  double closest = 1e300;
  for (size_t k = 0; k + 1 < r.states.size(); ++k) {
    const Vec3 a = r.com(k), b = r.com(k + 1);
    if (!(a.y() >= hoop.y() && b.y() < hoop.y())) continue;  // crosses the ring's plane downwards
    const Vec3 at = a + (b - a) * ((a.y() - hoop.y()) / (a.y() - b.y()));
    const double off = std::hypot(at.x() - hoop.x(), at.z() - hoop.z());
    closest = std::min(closest, off);
    scored = scored || off < inner_radius;
  }
  std::printf("basket %s: the centre crosses the ring's plane downwards %.4f m from the ring's centre\n",
              stepper.c_str(), closest);
  EXPECT_TRUE(scored) << stepper << ": the ball's centre crossed the hoop's plane at best " << closest
                      << " m from the ring's centre (inner radius " << inner_radius << " m)";
}

TEST(PaperScenes, BasketBallPassesDownThroughTheHoop_ie) { expect_basket("ie"); }
TEST(PaperScenes, BasketBallPassesDownThroughTheHoop_momentum_gnn) { expect_basket("momentum-gnn"); }

// ---- cloth_torus, cloth_torus_star: drape and rest ---------------------------

void expect_draped(const std::string& name, const std::string& stepper, int short_steps) {
  const SceneRollout r = roll_out(scene(name), stepper, kFull ? 0 : short_steps);
  const double thickness = r.scene.spec.contact.thickness;
  double deepest = 0.0, peak_kinetic = 0.0;
  for (size_t k = 0; k < r.states.size(); ++k) {
    deepest = std::max(deepest, r.penetration(k));
    peak_kinetic = std::max(peak_kinetic, r.kinetic(k));
  }
  const size_t last = r.states.size() - 1;
  const Vec3 c = r.com(last);
  std::printf("%s %s (%zu steps): deepest penetration %.3g m (thickness %.3g), final/peak kinetic %.3g, "
              "final COM (%.3f, %.3f, %.3f)\n", name.c_str(), stepper.c_str(), last, deepest, thickness,
              r.kinetic(last) / peak_kinetic, c.x(), c.y(), c.z());
  EXPECT_LT(deepest, thickness) << stepper << ": deepest penetration into the torus (m)";
  if (kFull) {
    EXPECT_LT(r.kinetic(last), 0.01 * peak_kinetic) << stepper << ": still moving at the end";
    EXPECT_LT(std::hypot(c.x(), c.z()), 0.1) << stepper << ": slid off the torus";
    EXPECT_GT(c.y(), -0.3) << stepper << ": fell past the torus";
  } else {
    EXPECT_GT(peak_kinetic, 0.0);
    EXPECT_GT(c.y(), -0.1) << stepper << ": fell through the torus";
  }
}

TEST(PaperScenes, ClothTorusDrapesAndRests_ie) { expect_draped("cloth_torus", "ie", 40); }
TEST(PaperScenes, ClothTorusDrapesAndRests_momentum_gnn) { expect_draped("cloth_torus", "momentum-gnn", 40); }
TEST(PaperScenes, ClothTorusStarDrapesAndRests_ie) { expect_draped("cloth_torus_star", "ie", 40); }
TEST(PaperScenes, ClothTorusStarDrapesAndRests_momentum_gnn) { expect_draped("cloth_torus_star", "momentum-gnn", 40); }

// ---- cloth_swing: swings out, returns, pins hold ----------------------------

void expect_swing(const std::string& stepper) {
  const SceneRollout r = roll_out(scene("cloth_swing"), stepper);
  // Offset of the centre of mass from the hanging plane (m), and its swings:
  // the largest |offset| between two crossings of the plane.
  std::vector<double> swings{0.0};
  double previous = 0.0;
  for (size_t k = 1; k < r.states.size(); ++k) {
    const double offset = r.com(k).z() - r.com(0).z();
    if (std::abs(offset) < 1e-6) continue;  // still hanging (round-off)
    if (offset * previous < 0.0) swings.push_back(0.0);
    previous = offset;
    swings.back() = std::max(swings.back(), std::abs(offset));
  }
  const double largest = *std::max_element(swings.begin(), swings.end());
  std::printf("cloth_swing %s: swings (m):", stepper.c_str());
  for (double w : swings) std::printf(" %.4f", w);
  std::printf("\n");
  EXPECT_GT(largest, 0.03) << stepper << ": the ball did not swing the cloth out (m)";
  // It swings back through the hanging plane, and the swings die down.
  ASSERT_GE(swings.size(), 3u) << stepper << ": the cloth did not swing back through the hanging plane";
  EXPECT_LT(swings[swings.size() - 2], largest) << stepper << ": the swings do not die down";
  const auto pinned = r.scene.model.pinned_mask(r.states.back().t);
  int pins = 0;
  for (int i = r.first_vertex; i < r.vertex_end; ++i) {
    if (!pinned[i]) continue;
    ++pins;
    for (const State& s : r.states)
      ASSERT_EQ((s.x.row(i) - r.states[0].x.row(i)).norm(), 0.0) << stepper << ": pinned vertex " << i << " moved";
  }
  EXPECT_EQ(pins, 21);
}

TEST(PaperScenes, ClothSwingSwingsOutAndBackWithPinsHeld_ie) { expect_swing("ie"); }
TEST(PaperScenes, ClothSwingSwingsOutAndBackWithPinsHeld_momentum_gnn) { expect_swing("momentum-gnn"); }

}  // namespace
}  // namespace impulse::testing
