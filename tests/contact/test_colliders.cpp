// Collider geometry and motion: analytic distances, the OpenVDB level set
// against the analytic torus, keyframed motion, and bad input.
#include <random>

#include <gtest/gtest.h>

#include "contact/collider.hpp"
#include "contact/mesh_level_set.hpp"
#include "io/json_reader.hpp"
#include "scenes/scene_builder.hpp"
#include "mesh/surface_mesh_io.hpp"
#include "tests/support/temp_files.hpp"

namespace impulse::testing {
namespace {

const std::string kAssets = IMPULSE_ASSETS_DIR;

TEST(Colliders, OpenVdbTorusAgreesWithTheAnalyticTorusWithinOneVoxel) {
  // assets/meshes/torus.obj: axis z, major radius 0.4, minor radius 0.1, a coarse
  // polygonization (200 vertices) whose flat faces lie up to ~0.01 m inside the
  // smooth torus; a 0.02 m voxel is the resolution that mesh supports.
  const TriMesh torus = read_surface_mesh(kAssets + "/meshes/torus.obj");
  LevelSetOptions o;
  o.voxel_size = 0.02;
  const auto vdb = make_mesh_level_set(torus.vertices, torus.triangles, o);
  // The analytic torus about y, rotated onto z.
  const auto analytic = make_torus(0.4, 0.1);
  const Mat3 to_y = Eigen::AngleAxisd(-M_PI / 2, Vec3::UnitX()).toRotationMatrix();  // z -> y
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  int checked = 0;
  double worst = 0;
  while (checked < 500) {
    const Vec3 p(0.55 * u(rng), 0.55 * u(rng), 0.15 * u(rng));
    const double d = analytic->sample(to_y * p).distance;
    if (std::abs(d) > 2 * o.voxel_size) continue;  // near the surface
    worst = std::max(worst, std::abs(vdb->sample(p).distance - d));
    ++checked;
  }
  std::cout << "  worst |d_vdb - d_analytic| near the surface: " << worst << " m (voxel " << o.voxel_size << " m)\n";
  EXPECT_LT(worst, o.voxel_size);
}

TEST(Colliders, AnalyticDistancesAreRight) {
  EXPECT_NEAR(make_sphere(0.5)->sample(Vec3(0, 0.8, 0)).distance, 0.3, 1e-12);
  EXPECT_NEAR(make_box(Vec3(1, 2, 3))->sample(Vec3(0, 0, 0)).distance, -1.0, 1e-12);
  EXPECT_NEAR(make_box(Vec3(1, 1, 1))->sample(Vec3(2, 2, 0)).distance, std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(make_capsule(1.0, 0.2)->sample(Vec3(0, 1.5, 0)).distance, 0.3, 1e-12);
  EXPECT_NEAR(make_capsule(1.0, 0.2)->sample(Vec3(0.5, 0.3, 0)).distance, 0.3, 1e-12);
  EXPECT_NEAR(make_torus(0.5, 0.1)->sample(Vec3(0, 0.3, 0.5)).distance, 0.2, 1e-12);
  EXPECT_NEAR(make_plane()->sample(Vec3(3, -0.25, 1)).distance, -0.25, 1e-12);
}

TEST(Colliders, KeyframedMotionInterpolatesAndRejectsDisorder) {
  Keyframe a, b;
  a.time = 0.0;
  b.time = 2.0;
  b.position = Vec3(2, 0, 0);
  b.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitY()));
  const ColliderMotion linear = ColliderMotion::keyframed({a, b}, false);
  EXPECT_NEAR((linear.pose(0.5).t - Vec3(0.5, 0, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((linear.pose(5.0).t - Vec3(2, 0, 0)).norm(), 0, 1e-12);  // held after the last key
  const ColliderMotion smooth = ColliderMotion::keyframed({a, b}, true);
  EXPECT_NEAR(smooth.pose(0.5).t.x(), 2 * (0.0625 * 3 - 2 * 0.015625), 1e-12);  // smoothstep(0.25)
  const Vec3 r = linear.pose(1.0).R * Vec3::UnitX();
  EXPECT_NEAR(std::atan2(-r.z(), r.x()), M_PI / 4, 1e-9);
  EXPECT_THROW(ColliderMotion::keyframed({b, a}, false), std::invalid_argument);
}

nlohmann::json scene_with(const nlohmann::json& collider) {
  return {{"time", {{"dt", 0.01}, {"steps", 1}}},
          {"bodies",
           {{{"type", "solid"},
             {"mesh", {{"primitive", "box"}, {"size", {0.2, 0.2, 0.2}}, {"resolution", 0.2}}}}}},
          {"colliders", {collider}}};
}

void expect_error(const nlohmann::json& scene, const std::vector<std::string>& fragments,
                  const std::filesystem::path& file) {
  try {
    build_scene(parse_scene(scene, file));
    FAIL() << fragments[0];
  } catch (const SceneError& e) {
    for (const auto& f : fragments)
      EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << "missing '" << f << "' in " << e.what();
  }
}

TEST(Colliders, BadInputNamesTheCollider) {
  const auto dir = fresh_directory();
  write_file(dir / "open.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\n");
  write_file(dir / "nonmanifold.obj",
             "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 0 0 -1\nv 0 -1 0\n"
             "f 1 2 3\nf 1 2 4\nf 1 2 5\nf 1 2 6\n");
  const auto file = dir / "scene.json";
  expect_error(scene_with({{"name", "hoop"}, {"type", "mesh"}, {"file", "open.obj"}}),
               {"colliders[0]", "mesh collider 'hoop'", "open or non-manifold"}, file);
  expect_error(scene_with({{"name", "fan"}, {"type", "mesh"}, {"file", "nonmanifold.obj"}}),
               {"colliders[0]", "'fan'", "open or non-manifold"}, file);
  expect_error(scene_with({{"name", "fine"}, {"type", "mesh"},
                           {"file", kAssets + "/meshes/torus.obj"}, {"voxel_size", 1e-6}}),
               {"colliders[0]", "'fine'", "would need about", "MiB", "budget"}, file);
  expect_error(
      scene_with({{"name", "hand"}, {"type", "sphere"},
                  {"motion", {{"type", "keyframes"},
                              {"keys", {{{"time", 1.0}, {"position", {0, 0, 0}}},
                                        {{"time", 0.5}, {"position", {1, 0, 0}}}}}}}}),
      {"colliders[0].motion.keys", "increasing time order"}, file);
  expect_error(scene_with({{"type", "mesh"}, {"file", "nothere.obj"}}),
               {"colliders[0].file", "nothere.obj"}, file);
}

}  // namespace
}  // namespace impulse::testing
