// Pins are removed from the unknowns, follow their prescribed motion exactly,
// and free their vertices at the release time.
#include <gtest/gtest.h>

#include "sim/diagnostics.hpp"
#include "sim/implicit_euler_stepper.hpp"
#include "tests/support/test_meshes.hpp"

namespace impulse::testing {
namespace {

Model hanging_cloth(const PinMotion& motion) {
  const TriMesh sheet = grid_sheet(6, 6, 0.5, 0.5);
  ModelBuilder b;
  b.add_shell("cloth", sheet.vertices, sheet.triangles, {1e5, 0.3, 1e-3, 200.0, 1.0});
  b.add_pins(0, {0, 6}, motion);  // two corners (i = 0, k = 0 and k = 6)
  b.set_gravity(Vec3(0, -9.81, 0));
  b.set_time_step(1.0 / 60.0);
  return b.build();
}

TEST(Pins, PinnedVerticesStayWhileTheRestFalls) {
  const Model model = hanging_cloth({});
  ImplicitEulerStepper ie;
  State s = model.rest_state(), next;
  for (int n = 0; n < 30; ++n) {
    ie.step(model, s, &next);
    std::swap(s, next);
  }
  for (int v : {0, 6}) EXPECT_EQ((s.x.row(v) - model.rest_positions().row(v)).norm(), 0.0);
  EXPECT_LT(s.x(48, 1), -0.05);  // the far corner fell
}

TEST(Pins, MovingPinsFollowTheirMotion) {
  PinMotion motion;
  motion.linear_velocity = Vec3(0.2, 0.0, 0.0);
  motion.angular_velocity = Vec3(0.0, 1.0, 0.0);
  motion.pivot = Vec3(0.0, 0.0, 0.25);
  const Model model = hanging_cloth(motion);
  ImplicitEulerStepper ie;
  State s = model.rest_state(), next;
  for (int n = 0; n < 20; ++n) {
    ie.step(model, s, &next);
    std::swap(s, next);
  }
  Positions expected = s.x;
  model.apply_pin_targets(s.t, &expected);
  for (int v : {0, 6}) EXPECT_LT((s.x.row(v) - expected.row(v)).norm(), 1e-14);
  EXPECT_GT((s.x.row(6) - model.rest_positions().row(6)).norm(), 0.1);
}

TEST(Pins, ReleasedClothFallsFreely) {
  PinMotion motion;
  motion.release_time = 0.1;
  const Model model = hanging_cloth(motion);
  ImplicitEulerStepper ie;
  State s = model.rest_state(), next;
  for (int n = 0; n < 30; ++n) {
    ie.step(model, s, &next);
    std::swap(s, next);
  }
  EXPECT_LT(s.x(0, 1), -0.02) << "a released pin must fall";
  // After the release, linear momentum changes only by gravity's impulse.
  const Vec3 p0 = compute_diagnostics(model, s).linear_momentum;
  for (int n = 0; n < 10; ++n) {
    ie.step(model, s, &next);
    std::swap(s, next);
  }
  const Vec3 p1 = compute_diagnostics(model, s).linear_momentum;
  const Vec3 expected = p0 + 10 * model.dt() * model.total_mass() * model.gravity();
  EXPECT_LT((p1 - expected).norm(), 1e-10 * expected.norm());
}

}  // namespace
}  // namespace impulse::testing
