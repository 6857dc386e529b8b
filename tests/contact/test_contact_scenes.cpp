// Contact in the implicit-Euler stepper on small scenes with known outcomes.
#include <gtest/gtest.h>

#include "scenes/scene_builder.hpp"
#include "sim/diagnostics.hpp"
#include "sim/implicit_euler_stepper.hpp"

namespace impulse::testing {
namespace {

struct Rollout {
  BuiltScene scene;
  std::vector<State> states;
  std::vector<ContactStats> contact;
};

Rollout simulate(const nlohmann::json& json, int steps) {
  Rollout r{build_scene(parse_scene(json, "test.json")), {}, {}};
  ImplicitEulerStepper ie;
  State s = r.scene.initial, next;
  r.states.push_back(s);
  for (int n = 0; n < steps; ++n) {
    ie.step(r.scene.model, s, &next);
    std::swap(s, next);
    r.states.push_back(s);
    r.contact.push_back(r.scene.model.contact()->statistics(s.x, s.t));
  }
  return r;
}

nlohmann::json cube(double size, double res, const Vec3& at, const Vec3& v, double E = 1e5) {
  return {{"name", "cube"},
          {"type", "solid"},
          {"mesh", {{"primitive", "box"}, {"size", {size, size, size}}, {"resolution", res}}},
          {"transform", {{"translation", {at.x(), at.y(), at.z()}}}},
          {"material", {{"youngs_modulus", E}, {"poisson_ratio", 0.3}, {"density", 1000}}},
          {"initial_velocity", {{"linear", {v.x(), v.y(), v.z()}}}}};
}

nlohmann::json ground(double friction) {
  return {{"name", "ground"}, {"type", "plane"}, {"point", {0, 0, 0}}, {"normal", {0, 1, 0}},
          {"friction", friction}};
}

Vec3 com(const Rollout& r, size_t k) {
  return center_of_mass(r.scene.model.masses(), r.states[k].x, 0, r.scene.model.vertex_count());
}
Vec3 momentum(const Rollout& r, size_t k) {
  return linear_momentum(r.scene.model.masses(), r.states[k].v, 0, r.scene.model.vertex_count());
}

TEST(ContactScenes, DroppedCubeBouncesComesToRestAndNeverSinks) {
  const double thickness = 0.005;
  nlohmann::json scene = {{"time", {{"dt", 0.005}, {"steps", 400}}},
                          {"contact", {{"stiffness", 1e5}, {"thickness", thickness}}},
                          {"bodies", {cube(0.2, 0.1, Vec3(0, 0.3, 0), Vec3::Zero(), 2e4)}},
                          {"colliders", {ground(0.0)}}};
  const Rollout r = simulate(scene, 400);
  bool bounced = false, hit = false;
  double deepest = 0.0;
  for (size_t k = 1; k < r.states.size(); ++k) {
    const double vy = momentum(r, k).y() / r.scene.model.total_mass();
    hit = hit || r.states[k].x.col(1).minCoeff() < thickness;
    if (hit && vy > 0.05) bounced = true;
    deepest = std::max(deepest, r.contact[k - 1].max_penetration);
  }
  const double tolerance = 2e-3;
  std::cout << "  deepest penetration below the ground: " << deepest << " m (thickness " << thickness
            << " m, tolerance " << tolerance << " m)\n";
  EXPECT_TRUE(bounced) << "the cube must leave the ground again after the impact";
  EXPECT_LT(deepest, tolerance);
  const double kinetic = compute_diagnostics(r.scene.model, r.states.back()).kinetic;
  EXPECT_LT(kinetic / r.scene.model.total_mass(), 1e-4) << "the cube must come to rest";
  EXPECT_NEAR(r.states.back().x.col(1).minCoeff(), thickness, 2e-3);
}

TEST(ContactScenes, FrictionlessBallKeepsHorizontalMomentumAndReversesVertical) {
  nlohmann::json ball = {{"name", "ball"},
                         {"type", "solid"},
                         {"mesh", {{"primitive", "sphere"}, {"radius", 0.1}, {"resolution", 0.05}}},
                         {"transform", {{"translation", {0, 0.12, 0}}}},
                         {"material", {{"youngs_modulus", 5e4}, {"poisson_ratio", 0.3}}},
                         {"initial_velocity", {{"linear", {1.0, -2.0, 0.5}}}}};
  nlohmann::json scene = {{"time", {{"dt", 0.005}, {"steps", 60}}},
                          {"gravity", {0, 0, 0}},
                          {"bodies", {ball}},
                          {"colliders", {ground(0.0)}}};
  const Rollout r = simulate(scene, 60);
  const Vec3 p0 = momentum(r, 0), p1 = momentum(r, r.states.size() - 1);
  const double horizontal0 = std::hypot(p0.x(), p0.z());
  EXPECT_LT(std::hypot(p1.x() - p0.x(), p1.z() - p0.z()), 1e-6 * horizontal0);
  EXPECT_LT(p0.y(), 0.0);
  EXPECT_GT(p1.y(), 0.2 * -p0.y()) << "vertical momentum must reverse";
}

TEST(ContactScenes, SlidingBlockStopsNearTheCoulombDistance) {
  const double mu = 0.4, v0 = 1.0, g = 9.81, thickness = 0.005, kappa = 1e5;
  // Start resting on the ground at the penalty equilibrium, sliding along x.
  const double rest_height = 0.05 + thickness - g / kappa;
  nlohmann::json scene = {{"time", {{"dt", 0.005}, {"steps", 140}}},
                          {"contact", {{"stiffness", kappa}, {"thickness", thickness}}},
                          {"bodies", {cube(0.1, 0.05, Vec3(0, rest_height, 0), Vec3(v0, 0, 0), 1e6)}},
                          {"colliders", {ground(mu)}}};
  const Rollout r = simulate(scene, 140);
  const double expected = v0 * v0 / (2 * mu * g);
  const double travelled = com(r, r.states.size() - 1).x() - com(r, 0).x();
  const double v_end = momentum(r, r.states.size() - 1).x() / r.scene.model.total_mass();
  std::cout << "  stopping distance " << travelled << " m, Coulomb " << expected << " m\n";
  EXPECT_LT(std::abs(v_end), 0.01);
  EXPECT_NEAR(travelled, expected, 0.1 * expected);
}

TEST(ContactScenes, ClothDropsOnASphereAndStaysDraped) {
  nlohmann::json cloth = {{"name", "cloth"},
                          {"type", "shell"},
                          {"mesh", {{"primitive", "sheet"}, {"size", {0.6, 0.6}}, {"resolution", 0.05}}},
                          {"transform", {{"translation", {0, 0.3, 0}}}},
                          {"material", {{"youngs_modulus", 1e5}, {"thickness", 0.001}, {"density", 200}}}};
  nlohmann::json sphere = {{"name", "ball"}, {"type", "sphere"}, {"radius", 0.2}, {"friction", 0.5}};
  nlohmann::json scene = {{"time", {{"dt", 0.01}, {"steps", 150}}},
                          {"bodies", {cloth}},
                          {"colliders", {sphere}}};
  const Rollout r = simulate(scene, 150);
  const State& end = r.states.back();
  // The vertex above the sphere's top rests on it; the cloth hangs around it.
  int centre = 0;
  (end.x.col(0).array().square() + end.x.col(2).array().square()).minCoeff(&centre);
  EXPECT_NEAR(end.x(centre, 1), 0.2, 0.01);
  EXPECT_LT(end.x.col(1).minCoeff(), 0.05) << "the edges drape down";
  EXPECT_GT(com(r, r.states.size() - 1).y(), -0.1) << "the cloth stays on the sphere";
  EXPECT_LT(compute_diagnostics(r.scene.model, end).kinetic, 1e-3);
  for (const ContactStats& c : r.contact) EXPECT_LT(c.max_penetration, 2e-3);
}

TEST(ContactScenes, MovingBoxPushesARestingCube) {
  const double thickness = 0.005, rest_height = 0.05 + thickness - 9.81 / 1e5;
  nlohmann::json pusher = {{"name", "pusher"},
                           {"type", "box"},
                           {"size", {0.1, 0.2, 0.3}},
                           {"transform", {{"translation", {-0.2, 0.1, 0}}}},
                           {"motion", {{"type", "velocity"}, {"linear", {0.5, 0, 0}}}}};
  nlohmann::json scene = {{"time", {{"dt", 0.01}, {"steps", 80}}},
                          {"bodies", {cube(0.1, 0.05, Vec3(0, rest_height, 0), Vec3::Zero(), 1e6)}},
                          {"colliders", {ground(0.3), pusher}}};
  const Rollout r = simulate(scene, 80);
  // The pusher's face reaches the cube at t = (0.2 - 0.05 - 0.05 - thickness)/0.5 ~ 0.19 s and
  // pushes it for the remaining ~0.6 s at 0.5 m/s.
  const double moved = com(r, r.states.size() - 1).x() - com(r, 0).x();
  EXPECT_GT(moved, 0.2);
  EXPECT_LT(moved, 0.35);
  EXPECT_NEAR(com(r, r.states.size() - 1).y(), com(r, 0).y(), 0.01) << "pushed, not lifted";
}

}  // namespace
}  // namespace impulse::testing
