// The expected outcome of every paper scene (scenes/paper/*.json, each scene's
// description field says what it is), checked per stepper. Built twice: the
// short version (label "unit", in CI) runs the cheap scenes in full and the
// expensive ones for their first steps; with IMPULSE_PAPER_FULL (label
// "paper", `ctest -L paper`) every scene runs for its whole duration.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/momentum_drift.hpp"
#include "tests/scenes/paper_scene_rollout.hpp"

namespace impulse::testing {
namespace {

#ifdef IMPULSE_PAPER_FULL
constexpr bool kFull = true;
#else
constexpr bool kFull = false;
#endif

std::filesystem::path scene(const std::string& name) {
  return std::filesystem::path(IMPULSE_PAPER_SCENES_DIR) / (name + ".json");
}

// ---- cloth_release: no lateral drift --------------------------------------

void expect_no_lateral_drift(const std::string& stepper) {
  const SceneRollout r = roll_out(scene("cloth_release"), stepper);
  const double mass = r.scene.model.masses().segment(r.first_vertex, r.vertex_end).sum();
  double worst = 0.0;
  for (size_t k = 0; k < r.states.size(); ++k) {
    const Vec3 v = r.linear_momentum(k) / mass;
    worst = std::max(worst, std::hypot(v.x(), v.z()));
  }
  EXPECT_LT(worst, 1e-9) << stepper << ": horizontal centre-of-mass velocity (m/s)";
  // It falls: after 1 s the centre of mass is close to free fall (g t^2 / 2 = 4.9 m).
  EXPECT_NEAR(r.com(0).y() - r.com(r.states.size() - 1).y(), 4.905, 0.05) << stepper;
}

TEST(PaperScenes, ClothReleaseFallsWithoutLateralDrift_ie) { expect_no_lateral_drift("ie"); }
TEST(PaperScenes, ClothReleaseFallsWithoutLateralDrift_momentum_gnn) { expect_no_lateral_drift("momentum-gnn"); }
TEST(PaperScenes, ClothReleaseFallsWithoutLateralDrift_mgn_vp) { expect_no_lateral_drift("mgn-vp"); }

// ---- armadillo: momentum stays zero ---------------------------------------

void expect_momentum_stays_zero(const std::string& stepper, int short_steps) {
  const SceneRollout r = roll_out(scene("armadillo"), stepper, kFull ? 0 : short_steps);
  MomentumDriftTracker tracker(r.scene.model, r.states[0], false);
  double com_move = 0.0;
  for (size_t k = 1; k < r.states.size(); ++k) {
    tracker.add(r.states[k]);
    com_move = std::max(com_move, (r.com(k) - r.com(0)).norm());
  }
  const MomentumDrift& d = tracker.drift();
  const double radius = d.linear_scale * r.scene.model.dt() / r.scene.model.masses().sum();  // R
  EXPECT_LT(d.max_linear_rel(), 1e-9) << stepper;
  EXPECT_LT(d.max_angular_rel(), 1e-9) << stepper;
  EXPECT_LT(com_move, 1e-9 * radius) << stepper << ": centre of mass moved (m)";
  // Not at rest: the twist unwinds, so the arms and legs move.
  EXPECT_GT(r.kinetic(r.states.size() - 1), 1e-3) << stepper;
}

TEST(PaperScenes, ArmadilloKeepsZeroMomentumAndCentreOfMass_momentum_gnn) {
  expect_momentum_stays_zero("momentum-gnn", 4);
}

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
  EXPECT_LT(deepest, thickness) << stepper << ": deepest penetration into the torus (m)";
  const size_t last = r.states.size() - 1;
  const Vec3 c = r.com(last);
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
TEST(PaperScenes, ClothTorusStarDrapesAndRests_momentum_gnn) {
  expect_draped("cloth_torus_star", "momentum-gnn", 40);
}

// ---- cloth_swing: swings out, returns, pins hold ----------------------------

void expect_swing(const std::string& stepper) {
  const SceneRollout r = roll_out(scene("cloth_swing"), stepper);
  double largest = 0.0;
  for (size_t k = 0; k < r.states.size(); ++k) largest = std::max(largest, std::abs(r.com(k).z() - r.com(0).z()));
  const double final_offset = std::abs(r.com(r.states.size() - 1).z() - r.com(0).z());
  EXPECT_GT(largest, 0.03) << stepper << ": the ball did not swing the cloth out (m)";
  EXPECT_LT(final_offset, largest / 3) << stepper << ": the cloth has not returned towards hanging";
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
