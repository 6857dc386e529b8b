// The mesh level-set module (contact/level_set_module.hpp): a process binds
// OpenVDB only when it builds a mesh collider, and a module that is not
// impulse's is refused by name.
#include <cstdlib>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "contact/level_set_module.hpp"
#include "contact/mesh_level_set.hpp"
#include "mesh/surface_mesh_io.hpp"
#include "tests/support/process_maps.hpp"

namespace impulse::testing {
namespace {

const std::string kAssets = IMPULSE_ASSETS_DIR;

std::unique_ptr<Shape> torus_level_set() {
  const TriMesh torus = read_surface_mesh(kAssets + "/meshes/torus.obj");  // axis z, radii 0.4 and 0.1
  LevelSetOptions o;
  o.voxel_size = 0.02;
  return make_mesh_level_set(torus.vertices, torus.triangles, o);
}

TEST(LevelSetModule, OpenVdbIsLoadedOnlyWhenAMeshColliderIsBuilt) {
  if (level_set_module_loaded()) GTEST_SKIP() << "an earlier test of this process built a mesh collider";
  EXPECT_FALSE(mapped("libopenvdb")) << "OpenVDB is loaded before any mesh collider was built";
  EXPECT_FALSE(mapped("impulse_level_set.so"));
  const auto torus = torus_level_set();
  EXPECT_EQ(torus->kind(), "mesh");
  EXPECT_LT(torus->sample(Vec3(0.4, 0.0, 0.0)).distance, -0.05) << "the tube's centre is inside";
  EXPECT_GT(torus->sample(Vec3(0.4, 0.0, 0.13)).distance, 0.0) << "above the tube is outside";
  EXPECT_TRUE(level_set_module_loaded());
  EXPECT_TRUE(mapped("impulse_level_set.so"));
  EXPECT_TRUE(mapped("libopenvdb"));
}

TEST(LevelSetModule, AModuleFromElsewhereIsRefusedByName) {
  if (level_set_module_loaded()) GTEST_SKIP() << "an earlier test of this process loaded the module";
  const char* other = "/lib/x86_64-linux-gnu/libm.so.6";  // loads, but has no impulse_level_set_api
  ASSERT_EQ(::setenv("IMPULSE_LEVEL_SET", other, 1), 0);
  try {
    torus_level_set();
    ADD_FAILURE() << "built a level set through " << other;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(other), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("another build"), std::string::npos) << e.what();
  }
  ::unsetenv("IMPULSE_LEVEL_SET");
  EXPECT_FALSE(level_set_module_loaded());
  EXPECT_EQ(torus_level_set()->kind(), "mesh") << "the next call finds impulse's module";
}

}  // namespace
}  // namespace impulse::testing
